//! The zenoh alert sink against a real subscriber on loopback: a notification delivered by the
//! sink arrives on `vib/<site>/alerts` as the JSON of the `Notification`, for Raised and Cleared.
//! Port 18230.

#![allow(clippy::unwrap_used)] // test code: a panic is a test failure

use metrovib::alert::{AlertStatus, Notification, Severity};
use metrovib::sink::zenoh_pub::ZenohAlertSink;
use metrovib::sink::AlertSink;
use metrovib::source::zenoh::{ZenohSource, ZenohSourceConfig};
use std::collections::BTreeMap;
use std::time::Duration;

const WAIT: Duration = Duration::from_secs(20);

fn notification(seq: u64, status: AlertStatus) -> Notification {
    Notification {
        seq,
        key: "zsite/p36/vc-d/8/alarm".into(),
        site: "zsite".into(),
        sensor: "p36".into(),
        criterion: metrovib::alert::AlertSubject::Criterion("vc-d".into()),
        band: Some("8".into()),
        severity: Severity::Alarm,
        status,
        value: 9.5,
        limit: 6.25,
        unit: "µm/s".into(),
        summary: "p36 above VC-D at 8 Hz".into(),
        description: "one-third-octave velocity 9.5 µm/s > 6.25 µm/s".into(),
        starts_at_ns: 1_700_000_000_000_000_000,
        ends_at_ns: (status == AlertStatus::Cleared).then_some(1_700_000_100_000_000_000),
        labels: BTreeMap::from([("line".to_string(), "3".to_string())]),
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn alerts_are_published_as_json_on_the_site_key() {
    // The sink shares the live source's session, as in the daemon.
    let cfg =
        ZenohSourceConfig { listen: vec!["tcp/127.0.0.1:18230".into()], ..Default::default() };
    let src = ZenohSource::open(&cfg, "zsite").await.unwrap();
    let session = src.session();
    let sink = tokio::task::spawn_blocking(move || ZenohAlertSink::new(session, "zsite").unwrap())
        .await
        .unwrap();
    assert_eq!(sink.key(), "vib/zsite/alerts");
    assert_eq!(sink.name(), "zenoh");

    let mut c = zenoh::Config::default();
    c.insert_json5("mode", "\"peer\"").unwrap();
    c.insert_json5("connect/endpoints", "[\"tcp/127.0.0.1:18230\"]").unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    let sub_session = tokio::time::timeout(WAIT, zenoh::open(c)).await.unwrap().unwrap();
    let sub = sub_session.declare_subscriber("vib/zsite/alerts").await.unwrap();

    let (sink, matched) = tokio::task::spawn_blocking(move || {
        let t0 = std::time::Instant::now();
        while !sink.has_subscribers() && t0.elapsed() < WAIT {
            std::thread::sleep(Duration::from_millis(50));
        }
        let m = sink.has_subscribers();
        (sink, m)
    })
    .await
    .unwrap();
    assert!(matched, "the subscriber never matched the sink's publisher");
    let sent = [notification(41, AlertStatus::Raised), notification(42, AlertStatus::Cleared)];
    let to_send = sent.clone();
    let mut sink = tokio::task::spawn_blocking(move || {
        let mut sink = sink;
        for n in &to_send {
            sink.deliver(n).unwrap();
        }
        sink
    })
    .await
    .unwrap();
    for want in &sent {
        let s = tokio::time::timeout(WAIT, sub.recv_async()).await.unwrap().unwrap();
        assert_eq!(s.key_expr().as_str(), "vib/zsite/alerts");
        assert_eq!(s.encoding().to_string(), "application/json");
        let got: Notification = serde_json::from_slice(&s.payload().to_bytes()).unwrap();
        assert_eq!(&got, want);
        let v: serde_json::Value = serde_json::from_slice(&s.payload().to_bytes()).unwrap();
        assert_eq!(
            v["status"],
            if want.status == AlertStatus::Raised { "raised" } else { "cleared" }
        );
    }
    drop(sub);
    tokio::time::timeout(WAIT, sub_session.close()).await.unwrap().unwrap();
    src.close().await;
    // After the shared session is closed, delivery is a permanent failure, not a hang.
    let e =
        tokio::task::spawn_blocking(move || sink.deliver(&notification(43, AlertStatus::Raised)))
            .await
            .unwrap()
            .unwrap_err();
    assert!(matches!(e, metrovib::sink::SinkError::Permanent { .. }), "{e}");
}
