//! The HTTP interface of a running daemon (real process, real loopback HTTP), then SIGTERM:
//! exit 0 with a consistent database and readable event recordings.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use crate::serve_common;
use metrovib::source::mcap_read::read_recording;
use nix::sys::signal::Signal;
use serve_common::*;
use std::time::Duration;

#[test]
fn http_endpoints_then_sigterm_exits_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("synth.mcap");
    write_recording(&rec, &Spec::default());
    let cfg = write_config(dir.path(), &rec, "");
    let mut child = spawn(&cfg, &[], &[]);
    let state = dir.path().join("state");
    let addr = http_addr(&state, Duration::from_secs(60));
    // The replay runs as fast as possible; without --exit-at-end the daemon keeps serving.
    let body = until(Duration::from_secs(120), "three events in /api/events", || {
        let (code, body) = get(addr, "/api/events");
        let v: serde_json::Value = serde_json::from_str(&body).ok()?;
        (code == 200 && v["events"].as_array()?.len() == 3).then_some(v)
    });
    assert_eq!(body["events"][0]["sensor"], "synth/acc1");
    until(Duration::from_secs(60), "sources_done", || {
        get(addr, "/metrics").1.contains("metrovib_sources_done 1").then_some(())
    });

    let (code, health) = get(addr, "/healthz");
    assert_eq!(code, 200, "{health}");
    assert!(health.contains("\"status\":\"ok\""));

    let (code, metrics) = get(addr, "/metrics");
    assert_eq!(code, 200);
    for needle in [
        "# TYPE metrovib_blocks_total counter",
        "metrovib_blocks_total 198",
        "metrovib_gaps_total 1",
        "metrovib_events_total 3",
        "metrovib_band_velocity_m_s{band=\"8\",sensor=\"synth/acc1\"}",
        "metrovib_margin_db{criterion=\"vc-d\",sensor=\"synth/acc1\"}",
        "metrovib_alert_active{band=\"8\",basis=\"event\",criterion=\"vc-d\",sensor=\"synth/acc1\",severity=\"alarm\"} 1",
        "metrovib_sink_delivered_total{sink=\"log\"}",
        "metrovib_pipeline_lag_seconds",
    ] {
        assert!(metrics.contains(needle), "{needle} missing in\n{metrics}");
    }
    // Every family has HELP and TYPE, and families are sorted.
    let names: Vec<&str> = metrics
        .lines()
        .filter_map(|l| l.strip_prefix("# TYPE "))
        .map(|l| l.split(' ').next().unwrap())
        .collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(names, sorted);
    assert_eq!(metrics.matches("# HELP ").count(), names.len());

    let (code, alerts) = get(addr, "/api/alerts?limit=1000");
    assert_eq!(code, 200);
    let v: serde_json::Value = serde_json::from_str(&alerts).unwrap();
    let active = v["active"].as_array().unwrap();
    assert!(active.iter().any(|a| a["key"] == format!("{KEY}/vc-d/8Hz/event/alarm")), "{alerts}");
    let history = v["history"].as_array().unwrap();
    let c = db(&state);
    assert_eq!(history.len() as i64, count(&c, "SELECT COUNT(*) FROM alerts"));

    let (code, sensors) = get(addr, "/api/sensors");
    assert_eq!(code, 200);
    let v: serde_json::Value = serde_json::from_str(&sensors).unwrap();
    assert_eq!(v["site"], "tianjin-line3");
    assert_eq!(v["sensors"][0]["sensor"], "synth/acc1");
    assert!(v["sensors"][0]["bands"].as_array().unwrap().len() > 10);

    let (code, page) = get(addr, "/");
    assert_eq!(code, 200);
    assert!(page.contains("<svg") && page.contains("synth/acc1"));

    signal(&child, Signal::SIGTERM);
    let status = wait(&mut child, Duration::from_secs(30));
    assert!(status.success(), "SIGTERM → {status:?}\n{}", log(&cfg));
    let c = db(&state);
    assert_eq!(integrity(&c), "ok");
    assert_eq!(count(&c, "SELECT COUNT(*) FROM outbox"), 0);
    let files: Vec<_> = std::fs::read_dir(state.join("events")).unwrap().flatten().collect();
    assert_eq!(files.len(), 3);
    for f in files {
        let (r, _) = read_recording(&f.path());
        assert!(!r.sensors.is_empty(), "{:?} unreadable", f.path());
    }
    assert!(log(&cfg).contains("shutting down"));
}
