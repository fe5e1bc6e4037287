//! The event-recording stage (`app::serve::recorder`) against real files: a batch reaches the
//! SQLite writer's channel only after its event files are in place; a file that cannot be
//! written is counted and its row loses the file name; commands keep their order; `finish`
//! drains what is queued.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use metrovib::app::serve::recorder::{PendingFile, Recorder, StageCmd};
use metrovib::app::serve::status::DaemonStatus;
use metrovib::sample::SampleBlock;
use metrovib::sink::mcap_events::{EventRecording, EventStats};
use metrovib::sink::sqlite::writer::{WriterCmd, WriterStats};
use metrovib::sink::sqlite::{Batch, EventRow, Retention};
use metrovib::source::mcap_read::read_recording;
use metrovib::units::TimestampNs;
use std::path::Path;
use std::sync::Arc;
use tokio::sync::mpsc;

fn file(sensor: &str, start_s: i64) -> EventRecording {
    let blocks = (0..5u64)
        .map(|k| SampleBlock {
            sensor_id: format!("s/{sensor}"),
            channel: format!("/vib/s/{sensor}/accel"),
            t0: TimestampNs(1_000_000_000 * (start_s + k as i64)),
            sample_rate_hz: 100.0,
            first_sample_index: k * 100,
            x: vec![],
            y: vec![],
            z: (0..100).map(|i| (i as f32 * 0.3).sin()).collect(),
            flags: 0,
        })
        .collect();
    EventRecording {
        site: "s".into(),
        sensor: sensor.into(),
        start_ns: start_s * 1_000_000_000,
        blocks,
        bands: vec![],
        stats: EventStats {
            rms: 0.7,
            peak: 1.0,
            vlz_db: None,
            max_level_db: 80.0,
            worst_margin_db: None,
            class: "train".into(),
        },
        alerts: vec![],
    }
}

fn row(f: &EventRecording) -> EventRow {
    EventRow {
        sensor: format!("s/{}", f.sensor),
        start_ns: f.start_ns,
        end_ns: f.start_ns + 5_000_000_000,
        trigger_ns: f.start_ns,
        class: "train".into(),
        max_level_db: 80.0,
        worst_status: None,
        worst_margin_db: None,
        mcap_file: Some(f.file_name()),
        doc_json: "{}".into(),
    }
}

fn pending(dir: &Path, row: usize, f: EventRecording) -> PendingFile {
    PendingFile { dir: dir.to_path_buf(), row, file: f }
}

#[tokio::test]
async fn a_batch_is_forwarded_after_its_files_and_a_failed_file_loses_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let events = dir.path().join("events");
    // a directory that cannot be created: its parent is a regular file
    let blocker = dir.path().join("not-a-dir");
    std::fs::write(&blocker, b"x").unwrap();
    let bad = blocker.join("events");
    let shared = Arc::new(DaemonStatus::new(
        dir.path().join("m.sqlite"),
        "s".into(),
        Arc::new(WriterStats::default()),
    ));
    let (wtx, mut wrx) = mpsc::channel::<WriterCmd>(4);
    let mut stage = Recorder::spawn(wtx, shared.clone()).unwrap();

    let (a, b, c) = (file("a", 100), file("b", 100), file("c", 200));
    let names = [a.file_name(), b.file_name(), c.file_name()];
    let batch = Batch { events: vec![row(&a), row(&b)], ..Batch::default() };
    let files = vec![pending(&events, 0, a), pending(&bad, 1, b)];
    stage.send(StageCmd { files, then: WriterCmd::Batch(Box::new(batch)) }).await.unwrap();
    let retention = Retention { intervals_ns: 1, events_ns: 1, alerts_ns: 1, health_ns: 1 };
    stage
        .send(StageCmd { files: vec![], then: WriterCmd::Retention { now_ns: 7, retention } })
        .await
        .unwrap();
    let batch = Batch { events: vec![row(&c)], ..Batch::default() };
    let files = vec![pending(&events, 0, c)];
    stage.send(StageCmd { files, then: WriterCmd::Batch(Box::new(batch)) }).await.unwrap();

    // first command: the batch, with file a finished and readable at the moment it arrives
    let Some(WriterCmd::Batch(first)) = wrx.recv().await else { panic!("expected a batch") };
    let a_path = events.join(&names[0]);
    assert!(a_path.exists(), "the batch arrived before its file");
    assert!(!events.join(format!("{}.part", names[0])).exists());
    let (rec, errors) = read_recording(&a_path);
    assert!(errors.is_empty(), "{errors:?}");
    assert_eq!(rec.sensors.len(), 1);
    assert_eq!(rec.sensors[0].blocks.len(), 5);
    assert_eq!(first.events[0].mcap_file.as_deref(), Some(names[0].as_str()));
    assert_eq!(first.events[1].mcap_file, None, "a failed file keeps its name in the row");
    assert!(!bad.exists());
    // the order of commands is kept
    let Some(WriterCmd::Retention { now_ns: 7, .. }) = wrx.recv().await else {
        panic!("expected the retention run second")
    };
    // finish drains the queue: the third command is forwarded, then the channel closes
    stage.finish().await;
    let Some(WriterCmd::Batch(third)) = wrx.recv().await else { panic!("expected a batch") };
    assert_eq!(third.events[0].mcap_file.as_deref(), Some(names[2].as_str()));
    assert!(events.join(&names[2]).exists());
    assert!(wrx.recv().await.is_none(), "the stage holds no sender after finish");
    let counts = {
        let st = shared.lock();
        (st.counters.event_recordings, st.counters.event_recording_errors)
    };
    assert_eq!(counts, (2, 1));
    assert!(stage
        .send(StageCmd { files: vec![], then: WriterCmd::Retention { now_ns: 8, retention } })
        .await
        .is_err());
}
