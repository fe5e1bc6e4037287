//! The Alertmanager sink against the real `prometheus-alertmanager` binary, started by each test
//! on a loopback port with clustering disabled: an alarm is raised and found through
//! `GET /api/v2/alerts` with its labels and annotations, then cleared and no longer listed; an
//! Alertmanager that is down gives a transient error and the same delivery succeeds once it is
//! up; a payload Alertmanager rejects is a permanent error.
//!
//! Ports 18250–18252. Skipped (with a message) only when `/usr/bin/prometheus-alertmanager` (or
//! `$METROVIB_ALERTMANAGER`) does not exist.

#![allow(clippy::unwrap_used)] // test code: a panic is a test failure

use crate::alertmanager_common;
use metrovib::alert::{AlertStatus, Notification, Severity};
use metrovib::sink::alertmanager::{AlertmanagerConfig, AlertmanagerSink, ALERTNAME_CRITERION};
use metrovib::sink::{AlertSink, SinkError};

use alertmanager_common::{binary_path, Am};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::{Duration, Instant};

const WAIT: Duration = Duration::from_secs(30);

fn binary() -> Option<PathBuf> {
    crate::tools::binary_at(
        "prometheus-alertmanager",
        &binary_path(),
        "Debian package prometheus-alertmanager",
    )
}

/// The listed alert of `sensor`, if any.
fn find(am: &Am, sensor: &str) -> Option<Value> {
    am.alerts().into_iter().find(|a| a["labels"]["sensor"] == sensor)
}

fn now_ns() -> i64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap().as_nanos() as i64
}

fn notification(sensor: &str, status: AlertStatus, starts: i64, ends: Option<i64>) -> Notification {
    Notification {
        seq: 1,
        key: format!("amsite/{sensor}/vc-d/8/alarm"),
        site: "amsite".into(),
        sensor: sensor.into(),
        criterion: metrovib::alert::AlertSubject::Criterion("vc-d".into()),
        band: Some("8".into()),
        severity: Severity::Alarm,
        status,
        value: 9.5,
        limit: 6.25,
        unit: "µm/s".into(),
        summary: format!("{sensor} above VC-D at 8 Hz"),
        description: "band velocity above the VC-D curve".into(),
        starts_at_ns: starts,
        ends_at_ns: ends,
        labels: BTreeMap::from([("line".to_string(), "3".to_string())]),
    }
}

fn poll<T>(what: &str, mut f: impl FnMut() -> Option<T>) -> T {
    let t0 = Instant::now();
    loop {
        if let Some(v) = f() {
            return v;
        }
        assert!(t0.elapsed() < WAIT, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(200));
    }
}

#[test]
fn raised_alarm_is_listed_with_labels_and_cleared_resolves_it() {
    let Some(bin) = binary() else { return };
    let am = Am::start(&bin, 18250);
    let cfg = AlertmanagerConfig {
        generator_url: Some("http://127.0.0.1:8080/".into()),
        ..AlertmanagerConfig::new(&am.base())
    };
    let mut sink = AlertmanagerSink::new(&cfg).unwrap();
    let starts = now_ns() - 60_000_000_000;
    sink.deliver(&notification("p36", AlertStatus::Raised, starts, None)).unwrap();
    let a = poll("the raised alert to be active", || {
        find(&am, "p36").filter(|a| a["status"]["state"] == "active")
    });
    let labels: BTreeMap<String, String> = serde_json::from_value(a["labels"].clone()).unwrap();
    let want: BTreeMap<String, String> = [
        ("alertname", ALERTNAME_CRITERION),
        ("band", "8"),
        ("criterion", "vc-d"),
        ("line", "3"),
        ("sensor", "p36"),
        ("severity", "alarm"),
        ("site", "amsite"),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.to_string()))
    .collect();
    assert_eq!(labels, want);
    assert_eq!(a["annotations"]["summary"], "p36 above VC-D at 8 Hz");
    assert_eq!(a["annotations"]["value"], "9.5");
    assert_eq!(a["annotations"]["limit"], "6.25");
    assert_eq!(a["annotations"]["unit"], "µm/s");
    assert_eq!(a["generatorURL"], "http://127.0.0.1:8080/");
    let sent_start = metrovib::units::TimestampNs(starts).to_utc_string();
    assert_eq!(a["startsAt"].as_str().unwrap().get(..19), sent_start.get(..19), "{a}");
    // The sink remembers it for re-sending (Alertmanager's resolve_timeout).
    assert_eq!(sink.active_keys(), ["amsite/p36/vc-d/8/alarm"]);
    assert_eq!(sink.resend_active().unwrap(), 1);

    sink.deliver(&notification(
        "p36",
        AlertStatus::Cleared,
        starts,
        Some(now_ns() - 1_000_000_000),
    ))
    .unwrap();
    poll("the cleared alert to be resolved", || find(&am, "p36").is_none().then_some(()));
    assert!(sink.active_keys().is_empty());
    assert_eq!(sink.resend_active().unwrap(), 0);
}

#[test]
fn alertmanager_down_is_transient_and_delivery_succeeds_once_it_is_up() {
    let Some(bin) = binary() else { return };
    let cfg = AlertmanagerConfig {
        timeout_ms: 2000,
        ..AlertmanagerConfig::new("http://127.0.0.1:18251")
    };
    let mut sink = AlertmanagerSink::new(&cfg).unwrap();
    let n = notification("p40", AlertStatus::Raised, now_ns() - 5_000_000_000, None);
    match sink.deliver(&n) {
        Err(SinkError::Transient { sink, reason }) => {
            assert_eq!(sink, "alertmanager");
            assert!(reason.contains("18251"), "{reason}");
        }
        other => panic!("expected a transient error, got {other:?}"),
    }
    assert!(sink.active_keys().is_empty(), "a failed delivery is not recorded as active");
    let am = Am::start(&bin, 18251);
    sink.deliver(&n).unwrap();
    poll("the retried alert", || find(&am, "p40"));
}

#[test]
fn rejected_payload_is_permanent() {
    let Some(bin) = binary() else { return };
    let am = Am::start(&bin, 18252);
    let mut sink = AlertmanagerSink::new(&AlertmanagerConfig::new(&am.base())).unwrap();
    // Ends before it starts: Alertmanager answers 400.
    let starts = now_ns();
    let n = notification("p41", AlertStatus::Cleared, starts, Some(starts - 3_600_000_000_000));
    match sink.deliver(&n) {
        Err(SinkError::Permanent { reason, .. }) => assert!(reason.contains("400"), "{reason}"),
        other => panic!("expected a permanent error, got {other:?}"),
    }
}
