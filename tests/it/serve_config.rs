//! `check-config`, the bundled default, SIGHUP reload (valid and invalid) and the disk-space
//! health alert with a tiny state-size cap.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use crate::serve_common;
use metrovib::app::serve::config::ServeConfig;
use metrovib::app::serve::settings::{Pacing, ServeSettings};
use nix::sys::signal::Signal;
use serve_common::*;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

fn check_config(path: &Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .arg("check-config")
        .arg(path)
        .current_dir(root())
        .output()
        .unwrap()
}

#[test]
fn example_config_passes_check_config_and_prints_the_effective_config() {
    let out = check_config(&root().join("systemd/metrovib.toml.example"));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}\n{stdout}", String::from_utf8_lossy(&out.stderr));
    for key in [
        "interval_s = ",
        "[http]",
        "[alerts]",
        "hysteresis_db",
        "[health]",
        "[retention]",
        "[sinks.log]",
        "[[sources.replay]]",
    ] {
        assert!(stdout.contains(key), "{key} missing in\n{stdout}");
    }
    // The effective config parses again to the same value.
    let body: String = stdout.lines().skip(1).collect::<Vec<_>>().join("\n");
    let again = ServeConfig::parse(&body, Path::new("effective")).unwrap();
    let first = ServeSettings::load(&root().join("systemd/metrovib.toml.example")).unwrap();
    assert_eq!(again, first.file);
}

#[test]
fn the_bundled_default_is_valid() {
    let c = ServeSettings::bundled().unwrap();
    assert_eq!(c.replay.len(), 1);
    assert!(c.replay[0].path.ends_with("recordings/tianjin-line3-synthetic.mcap"));
    assert_eq!(c.replay[0].pacing, Pacing::Realtime { speed: 1.0 });
    assert!(c.calibration.enabled);
    assert_eq!(c.calibration.variant, "ordinary");
    assert_eq!(c.listen.ip().to_string(), "127.0.0.1");
    assert_eq!(c.grace, std::time::Duration::from_secs(10));
    assert_eq!(c.check_every, std::time::Duration::from_secs(1));
    assert_eq!(c.events_dir, Some(c.state_dir.join("events")));
}

#[test]
fn every_problem_is_reported_with_its_key_path() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(
        &p,
        "interval_s = -1\ncolour = 3\n[http]\nlisten = \"nowhere\"\n\
         [[sources.replay]]\npath = \"x.mcap\"\npacing = \"warp\"\n[alerts]\nhold = 3\n",
    )
    .unwrap();
    let out = check_config(&p);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    for path in ["interval_s", "colour", "http.listen", "sources.replay[0].pacing", "alerts.hold"] {
        assert!(err.contains(&format!("{path}:")), "{path} missing in\n{err}");
    }
}

#[test]
fn sighup_swaps_a_valid_config_and_rejects_an_invalid_one() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("synth.mcap");
    write_recording(&rec, &Spec::default());
    let cfg = write_config(dir.path(), &rec, "");
    let mut child = spawn(&cfg, &["--speed", "2"], &[]);
    let addr = http_addr(&dir.path().join("state"), Duration::from_secs(60));
    let text = std::fs::read_to_string(&cfg).unwrap();
    std::fs::write(&cfg, format!("{text}\n[alerts]\nhysteresis_db = 2.0\n")).unwrap();
    signal(&child, Signal::SIGHUP);
    until(Duration::from_secs(30), "reload counted", || {
        get(addr, "/metrics").1.contains("metrovib_config_reloads_total 1").then_some(())
    });
    std::fs::write(&cfg, format!("{text}\n[alerts]\nhysteresis_db = -5\n")).unwrap();
    signal(&child, Signal::SIGHUP);
    until(Duration::from_secs(30), "rejection logged", || {
        log(&cfg).contains("reload rejected").then_some(())
    });
    assert!(log(&cfg).contains("alerts.hysteresis_db"), "the rejection names the key");
    assert!(get(addr, "/metrics").1.contains("metrovib_config_reloads_total 1"));
    assert_eq!(get(addr, "/healthz").0, 200, "still serving");
    signal(&child, Signal::SIGTERM);
    assert!(wait(&mut child, Duration::from_secs(30)).success(), "{}", log(&cfg));
}

#[test]
fn a_tiny_state_cap_raises_the_disk_alert_without_crashing() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("synth.mcap");
    write_recording(&rec, &Spec { duration_s: 60, passbys_s: vec![], ..Spec::default() });
    let cfg = write_config(dir.path(), &rec, "state_cap_mb = 0.01\ndisk_min_free_mb = 1.0\n");
    let mut child = spawn(&cfg, &["--speed", "10"], &[]);
    let state = dir.path().join("state");
    until(Duration::from_secs(60), "disk alert", || {
        let c = rusqlite::Connection::open(state.join("metrovib.sqlite")).ok()?;
        let n: i64 = c
            .query_row(
                "SELECT COUNT(*) FROM alerts WHERE key = 'tianjin-line3/daemon/health/disk'",
                [],
                |r| r.get(0),
            )
            .ok()?;
        (n >= 1).then_some(())
    });
    let addr = http_addr(&state, Duration::from_secs(5));
    assert!(get(addr, "/metrics").1.contains("criterion=\"disk\""));
    signal(&child, Signal::SIGTERM);
    assert!(wait(&mut child, Duration::from_secs(30)).success(), "{}", log(&cfg));
}
