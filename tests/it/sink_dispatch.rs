//! The durable outbox and the dispatcher against a real SQLite file: a sink that is down for a
//! while gets every notification later, in order, without stalling a healthy sink; permanent
//! failures are counted and dropped; notifications left in the outbox by a previous process
//! are delivered on the next start; retention deletes by age.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use metrovib::alert::{AlertStatus, Notification, Severity};
use metrovib::sink::dispatch::{DispatchOptions, Dispatcher, OnDelivered};
use metrovib::sink::sqlite::writer::{self, WriterCmd, WriterStats};
use metrovib::sink::sqlite::{open_reader, query, Batch, IntervalRow, Retention, Store};
use metrovib::sink::{AlertSink, SinkError};
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::mpsc;

fn note(seq: u64) -> Notification {
    Notification {
        seq,
        key: format!("s/p1/vc-d/8Hz/interval/alarm/{seq}"),
        site: "s".into(),
        sensor: "p1".into(),
        criterion: metrovib::alert::AlertSubject::Criterion("vc-d".into()),
        band: Some("8".into()),
        severity: Severity::Alarm,
        status: AlertStatus::Raised,
        value: 1e-5,
        limit: 6.25e-6,
        unit: "m/s".into(),
        summary: "x".into(),
        description: "y".into(),
        starts_at_ns: seq as i64 * 1_000_000_000,
        ends_at_ns: None,
        labels: BTreeMap::new(),
    }
}

/// Records what it got; fails transiently while `down`, permanently on seq 13.
struct Recorder {
    name: &'static str,
    got: Arc<Mutex<Vec<u64>>>,
    down: Arc<AtomicBool>,
}

impl AlertSink for Recorder {
    fn name(&self) -> &str {
        self.name
    }
    fn deliver(&mut self, n: &Notification) -> Result<(), SinkError> {
        if self.down.load(Ordering::SeqCst) {
            return Err(SinkError::Transient { sink: self.name.into(), reason: "down".into() });
        }
        if n.seq == 13 {
            return Err(SinkError::Permanent { sink: self.name.into(), reason: "rejected".into() });
        }
        self.got.lock().unwrap().push(n.seq);
        Ok(())
    }
}

struct Rig {
    tx: mpsc::Sender<WriterCmd>,
    writer: std::thread::JoinHandle<()>,
    dispatcher: Dispatcher,
}

fn start(db: &std::path::Path, sinks: Vec<Box<dyn AlertSink>>) -> Rig {
    let names: Vec<String> = sinks.iter().map(|s| s.name().to_string()).collect();
    let store = Store::open(db).unwrap();
    let (tx, rx) = mpsc::channel(64);
    let txd = tx.clone();
    let on: OnDelivered = Arc::new(move |sink: &str, seq: u64| {
        let _ = txd.blocking_send(WriterCmd::Delivered { sink: sink.into(), seq });
    });
    let mut opts = DispatchOptions::new(db.to_path_buf());
    opts.backoff_initial = Duration::from_millis(20);
    opts.backoff_max = Duration::from_millis(100);
    opts.poll = Duration::from_millis(50);
    let dispatcher = Dispatcher::start(sinks, opts, on).unwrap();
    let writer =
        writer::spawn(store, names, rx, dispatcher.doorbell(), Arc::new(WriterStats::default()))
            .unwrap();
    dispatcher.notify();
    Rig { tx, writer, dispatcher }
}

fn until(what: &str, f: impl Fn() -> bool) {
    let t = Instant::now();
    while !f() {
        assert!(t.elapsed() < Duration::from_secs(30), "timed out: {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn outbox(db: &std::path::Path, sink: &str) -> u64 {
    query::outbox_len(&open_reader(db).unwrap(), db, sink).unwrap()
}

#[test]
fn a_sink_down_for_a_while_gets_everything_later_without_stalling_the_other() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("m.sqlite");
    let good = Arc::new(Mutex::new(Vec::new()));
    let flaky = Arc::new(Mutex::new(Vec::new()));
    let down = Arc::new(AtomicBool::new(true));
    let rig = start(
        &db,
        vec![
            Box::new(Recorder {
                name: "good",
                got: good.clone(),
                down: Arc::new(AtomicBool::new(false)),
            }),
            Box::new(Recorder { name: "flaky", got: flaky.clone(), down: down.clone() }),
        ],
    );
    for seq in 1..=20 {
        let b = Batch { notifications: vec![note(seq)], ..Batch::default() };
        rig.tx.blocking_send(WriterCmd::Batch(Box::new(b))).unwrap();
    }
    until("good sink delivered 19", || good.lock().unwrap().len() == 19);
    assert_eq!(*good.lock().unwrap(), (1..=20).filter(|s| *s != 13).collect::<Vec<_>>());
    assert!(flaky.lock().unwrap().is_empty());
    until("good outbox empty", || outbox(&db, "good") == 0);
    assert_eq!(outbox(&db, "flaky"), 20, "kept for the sink that is down");
    down.store(false, Ordering::SeqCst);
    until("flaky delivered", || flaky.lock().unwrap().len() == 19);
    assert_eq!(
        *flaky.lock().unwrap(),
        (1..=20).filter(|s| *s != 13).collect::<Vec<_>>(),
        "in order"
    );
    until("flaky outbox empty", || outbox(&db, "flaky") == 0);
    let stats = rig.dispatcher.stats();
    let flaky_stats = stats.iter().find(|s| s.name == "flaky").unwrap();
    assert!(flaky_stats.retries.load(Ordering::Relaxed) >= 1);
    assert_eq!(flaky_stats.delivered.load(Ordering::Relaxed), 19);
    assert_eq!(flaky_stats.failures.load(Ordering::Relaxed), 1, "seq 13 rejected");
    rig.dispatcher.shutdown(Duration::from_secs(2));
    drop(rig.tx);
    rig.writer.join().unwrap();
    let c = rusqlite::Connection::open(&db).unwrap();
    let n: i64 = c.query_row("SELECT COUNT(*) FROM alerts", [], |r| r.get(0)).unwrap();
    assert_eq!(n, 20, "the alert history keeps every notification");
}

#[test]
fn notifications_left_by_a_previous_process_are_delivered_on_start() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("m.sqlite");
    {
        // A process that committed notifications and died before delivering them.
        let mut s = Store::open(&db).unwrap();
        let b = Batch {
            notifications: vec![note(1), note(2), note(3)],
            engine_state_json: Some("{\"next_seq\":4,\"keys\":{}}".into()),
            ..Batch::default()
        };
        s.commit(&b, &["rec".to_string()]).unwrap();
    }
    let got = Arc::new(Mutex::new(Vec::new()));
    let rig = start(
        &db,
        vec![Box::new(Recorder {
            name: "rec",
            got: got.clone(),
            down: Arc::new(AtomicBool::new(false)),
        })],
    );
    until("delivered after restart", || got.lock().unwrap().len() == 3);
    until("outbox empty", || outbox(&db, "rec") == 0);
    rig.dispatcher.shutdown(Duration::from_secs(1));
    drop(rig.tx);
    rig.writer.join().unwrap();
    let s = Store::open(&db).unwrap();
    assert_eq!(s.engine_state_json().unwrap().as_deref(), Some("{\"next_seq\":4,\"keys\":{}}"));
}

#[test]
fn store_is_wal_and_retention_deletes_by_age() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("m.sqlite");
    let mut s = Store::open(&db).unwrap();
    let row = |start: i64| IntervalRow {
        sensor: "p1".into(),
        start_ns: start,
        end_ns: start + 10,
        rms: 1.0,
        peak: 2.0,
        vlz_db: None,
        worst_margin_db: Some(3.0),
        worst_criterion: Some("vc-d".into()),
        bands_json: "[]".into(),
    };
    let b = Batch {
        intervals: vec![row(0), row(1000), row(2000)],
        progress: vec![("p1".into(), 2010)],
        ..Batch::default()
    };
    s.commit(&b, &[]).unwrap();
    assert_eq!(s.progress().unwrap().get("p1"), Some(&2010));
    let r = Retention { intervals_ns: 1400, events_ns: 1, alerts_ns: 1, health_ns: 1 };
    assert_eq!(s.apply_retention(2500, &r).unwrap(), 2);
    let c = rusqlite::Connection::open(&db).unwrap();
    let mode: String = c.query_row("PRAGMA journal_mode", [], |r| r.get(0)).unwrap();
    assert_eq!(mode, "wal");
    let left: i64 = c.query_row("SELECT COUNT(*) FROM intervals", [], |r| r.get(0)).unwrap();
    assert_eq!(left, 1);
    let v: i64 = c.query_row("SELECT version FROM schema_version", [], |r| r.get(0)).unwrap();
    assert_eq!(v, 1);
}
