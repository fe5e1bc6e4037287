//! The pipeline task in-process under tokio's paused clock: synthetic blocks in, alerts and
//! SQLite rows out (real SQLite writer thread), and the offline rule driven by virtual time.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use crate::serve_common;
use metrovib::alert::EngineState;
use metrovib::app::serve::config::ServeConfig;
use metrovib::app::serve::pipeline::{self, Pipeline};
use metrovib::app::serve::replay_source::SourceItem;
use metrovib::app::serve::settings::ServeSettings;
use metrovib::app::serve::status::DaemonStatus;
use metrovib::config::Site;
use metrovib::sample::SampleBlock;
use metrovib::sink::sqlite::writer::{self, WriterStats};
use metrovib::sink::sqlite::Store;
use metrovib::source::live::LiveEvent;
use metrovib::units::TimestampNs;
use serve_common::*;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{mpsc, watch};
use tokio_util::sync::CancellationToken;

fn blocks(spec: &Spec) -> Vec<SampleBlock> {
    let x = synth_signal(spec);
    (0..spec.duration_s)
        .filter(|k| !spec.missing_blocks.contains(k))
        .map(|k| SampleBlock {
            sensor_id: "synth/acc1".into(),
            channel: "/vib/synth/acc1/accel".into(),
            t0: TimestampNs(T0_NS + k as i64 * 1_000_000_000),
            sample_rate_hz: FS,
            first_sample_index: (k * 256) as u64,
            x: vec![],
            y: vec![],
            z: x[k * 256..(k + 1) * 256].to_vec(),
            flags: 0,
        })
        .collect()
}

/// `duration_s` one-second blocks of background only (no pass-bys, gaps or clipping).
fn quiet_blocks(duration_s: usize) -> Vec<SampleBlock> {
    blocks(&Spec {
        duration_s,
        passbys_s: vec![],
        missing_blocks: vec![],
        clipped_blocks: vec![],
        ..Spec::default()
    })
}

struct Rig {
    tx: mpsc::Sender<SourceItem>,
    task: tokio::task::JoinHandle<Pipeline>,
    writer: std::thread::JoinHandle<()>,
    shared: Arc<DaemonStatus>,
    db: std::path::PathBuf,
    _dir: tempfile::TempDir,
}

fn start(extra: &str) -> Rig {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "site = {:?}\nstate_dir = {:?}\n[events]\nrecord_mcap = false\n[health]\noffline_s = 20.0\nclear_after_s = 5.0\n{extra}",
        root().join("calibration/tianjin-line3").display().to_string(),
        dir.path().display().to_string()
    );
    let name = std::path::Path::new("t.toml");
    let cfg = ServeSettings::resolve(
        ServeConfig::parse(&text, name).unwrap(),
        std::path::Path::new(""),
        name,
    )
    .unwrap();
    let site = Arc::new(Site::load(&cfg.site).unwrap());
    let db = dir.path().join("m.sqlite");
    let store = Store::open(&db).unwrap();
    let (wtx, wrx) = mpsc::channel(64);
    let stats = Arc::new(WriterStats::default());
    let writer = writer::spawn(store, vec![], wrx, Box::new(|| {}), stats.clone()).unwrap();
    let shared = Arc::new(DaemonStatus::new(db.clone(), site.id.clone(), stats));
    let p =
        Pipeline::new(site, &cfg, EngineState::default(), Default::default(), shared.clone(), wtx)
            .unwrap();
    let (tx, rx) = mpsc::channel(16);
    let (_rtx, rrx) = watch::channel(Arc::new(cfg));
    let task = tokio::spawn(pipeline::run(p, rx, rrx, CancellationToken::new()));
    Rig { tx, task, writer, shared, db, _dir: dir }
}

async fn send(tx: &mpsc::Sender<SourceItem>, ev: LiveEvent) {
    tx.send(SourceItem { event: ev, sent: tokio::time::Instant::now() }).await.unwrap();
}

#[tokio::test(start_paused = true)]
async fn pipeline_alerts_on_pass_bys_and_gaps() {
    let rig = start("");
    let spec = Spec::default();
    for b in blocks(&spec) {
        send(&rig.tx, LiveEvent::Block(b)).await;
    }
    drop(rig.tx);
    let p = rig.task.await.unwrap();
    drop(p);
    rig.writer.join().unwrap();
    let c = rusqlite::Connection::open(&rig.db).unwrap();
    let rows = alert_rows(&c);
    assert_alternating(&rows);
    assert_eq!(
        statuses(&rows, &format!("{KEY}/vc-d/8Hz/interval/alarm")),
        ["raised", "cleared", "raised", "cleared", "raised", "cleared"]
    );
    assert_eq!(statuses(&rows, &format!("{KEY}/health/gap")), ["raised", "cleared"]);
    assert_eq!(count(&c, "SELECT COUNT(*) FROM events"), 3);
    let st = rig.shared.lock();
    assert_eq!(st.counters.blocks, 198);
    assert_eq!(st.counters.gaps, 1);
}

#[tokio::test(start_paused = true)]
async fn silent_sensor_goes_offline_and_comes_back() {
    let rig = start("check_every_s = 1.0\n");
    let all = quiet_blocks(60);
    for b in &all[..20] {
        send(&rig.tx, LiveEvent::Block(b.clone())).await;
    }
    // 30 s of virtual silence: more than offline_s = 20 s.
    tokio::time::sleep(Duration::from_secs(30)).await;
    let offline = format!("{KEY}/health/offline");
    assert!(rig.shared.lock().active_alerts.iter().any(|a| a.key == offline), "offline not raised");
    // Data resumes (continuing the index: the recorder buffered it) and the alert clears after
    // clear_after_s of presence.
    for b in &all[20..] {
        let mut b = b.clone();
        b.t0 = TimestampNs(b.t0.0 + 30_000_000_000);
        send(&rig.tx, LiveEvent::Block(b)).await;
        tokio::time::sleep(Duration::from_millis(1000)).await;
    }
    assert!(
        !rig.shared.lock().active_alerts.iter().any(|a| a.key == offline),
        "offline not cleared"
    );
    drop(rig.tx);
    drop(rig.task.await.unwrap());
    rig.writer.join().unwrap();
    let c = rusqlite::Connection::open(&rig.db).unwrap();
    assert_eq!(statuses(&alert_rows(&c), &offline), ["raised", "cleared"]);
}

/// Offline is silence at the daemon, not a data-time difference between sensors: a sensor
/// whose clock runs 40 s behind the others but delivers a block every second stays online,
/// and it goes offline once it really stops.
#[tokio::test(start_paused = true)]
async fn a_sensor_with_a_lagging_clock_is_not_offline_while_it_delivers() {
    let rig = start("check_every_s = 1.0\n");
    let all = quiet_blocks(75);
    let lagging = |b: &SampleBlock| SampleBlock {
        sensor_id: "synth/acc2".into(),
        channel: "/vib/synth/acc2/accel".into(),
        t0: TimestampNs(b.t0.0 - 40_000_000_000),
        ..b.clone()
    };
    let offline_b = "tianjin-line3/synth/acc2/health/offline";
    let any_offline = |rig: &Rig| {
        rig.shared
            .lock()
            .active_alerts
            .iter()
            .filter(|a| a.key.ends_with("/health/offline"))
            .map(|a| a.key.clone())
            .collect::<Vec<_>>()
    };
    for b in &all[..40] {
        send(&rig.tx, LiveEvent::Block(b.clone())).await;
        send(&rig.tx, LiveEvent::Block(lagging(b))).await;
        tokio::time::sleep(Duration::from_millis(1000)).await;
        assert!(any_offline(&rig).is_empty(), "offline while delivering: {:?}", any_offline(&rig));
    }
    // the lagging sensor stops; the other goes on
    for b in &all[40..] {
        send(&rig.tx, LiveEvent::Block(b.clone())).await;
        tokio::time::sleep(Duration::from_millis(1000)).await;
    }
    assert_eq!(any_offline(&rig), [offline_b.to_string()]);
    drop(rig.tx);
    drop(rig.task.await.unwrap());
    rig.writer.join().unwrap();
}

#[tokio::test(start_paused = true)]
async fn malformed_and_dropped_input_is_counted_alerted_and_the_pipeline_continues() {
    let rig = start("check_every_s = 1.0\n");
    let spec = Spec {
        duration_s: 40,
        passbys_s: vec![],
        missing_blocks: vec![],
        clipped_blocks: vec![],
        ..Spec::default()
    };
    let all = blocks(&spec);
    for b in &all[..10] {
        send(&rig.tx, LiveEvent::Block(b.clone())).await;
    }
    let at = all[9].t0;
    send(
        &rig.tx,
        LiveEvent::Malformed {
            key: "vib/synth/acc1/accel".into(),
            reason: "truncated CDR".into(),
            at,
        },
    )
    .await;
    send(&rig.tx, LiveEvent::Dropped { count: 512, at }).await;
    for b in &all[10..] {
        send(&rig.tx, LiveEvent::Block(b.clone())).await;
        tokio::time::sleep(Duration::from_millis(1000)).await;
    }
    {
        let st = rig.shared.lock();
        assert_eq!(st.counters.malformed, 1);
        assert_eq!(st.counters.dropped, 512);
        assert_eq!(st.counters.blocks, 40, "the pipeline kept going");
        assert!(st.counters.intervals >= 3);
    }
    drop(rig.tx);
    drop(rig.task.await.unwrap());
    rig.writer.join().unwrap();
    let c = rusqlite::Connection::open(&rig.db).unwrap();
    let rows = alert_rows(&c);
    assert_eq!(statuses(&rows, "tianjin-line3/daemon/health/malformed"), ["raised", "cleared"]);
    assert_eq!(statuses(&rows, "tianjin-line3/daemon/health/dropped"), ["raised", "cleared"]);
    assert_eq!(
        count(&c, "SELECT COUNT(*) FROM health WHERE condition IN ('malformed', 'dropped')"),
        2
    );
}
