//! Replay end to end through the real binary: a synthetic recording with three known pass-bys
//! (8 Hz, 30 dB over VC-D), a 2 s gap and a clipped block, served as fast as possible with
//! `--exit-at-end`. Checks the events, alerts, health rows, intervals and MCAP event files.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use crate::serve_common;
use metrovib::source::mcap_read::read_recording;
use serve_common::*;
use std::time::Duration;

/// start_ns, end_ns, class, worst_status, mcap_file
type EventRow = (i64, i64, String, Option<String>, Option<String>);

#[test]
fn synthetic_replay_produces_the_expected_events_alerts_and_rows() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("synth.mcap");
    let spec = Spec::default();
    write_recording(&rec, &spec);
    let cfg = write_config(dir.path(), &rec, "");
    let mut child = spawn(&cfg, &["--exit-at-end"], &[]);
    let status = wait(&mut child, Duration::from_secs(240));
    let log = log(&cfg);
    assert!(status.success(), "exit {status:?}\n{log}");
    let state = dir.path().join("state");
    let c = db(&state);
    assert_eq!(integrity(&c), "ok");

    // Three pass-bys, each containing its known centre, all failing VC-D.
    let mut st = c
        .prepare(
            "SELECT start_ns, end_ns, class, worst_status, mcap_file FROM events ORDER BY start_ns",
        )
        .unwrap();
    let events: Vec<EventRow> = st
        .query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?)))
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(events.len(), 3, "{events:?}\n{log}");
    for (e, centre) in events.iter().zip(&spec.passbys_s) {
        let c_ns = T0_NS + (centre * 1e9) as i64;
        assert!(e.0 < c_ns && c_ns < e.1, "event {e:?} does not contain {centre} s");
        assert_eq!(e.2, "normal");
        assert_eq!(e.3.as_deref(), Some("fail"));
        // The event recording exists, reads back with the raw blocks over the window, and
        // carries the derived topics.
        let name = e.4.as_ref().expect("mcap_file recorded in the events row");
        let path = state.join("events").join(name);
        let (r, errs) = read_recording(&path);
        let s = r.sensors.first().expect("raw blocks in the event recording");
        let first = s.blocks.first().unwrap().t0.0;
        let last = s.blocks.last().unwrap();
        assert!(first <= e.0 && last.t0.add_seconds(last.duration_s()).0 >= e.1 - 1_000_000_000);
        let topics: Vec<&str> = r.channels.iter().map(|c| c.topic.as_str()).collect();
        for t in ["/vib/synth/acc1/bands", "/vib/synth/acc1/stats", "/vib/synth/alerts"] {
            assert!(topics.contains(&t), "{t} missing in {topics:?}");
        }
        // Only the JSON topics are not AccelBlock: the reader lists them as unsupported.
        assert!(errs.iter().all(|e| e.to_string().contains("metrovib.")), "{errs:?}");
    }

    // Alerts: one row per state change, alternating per key, seq contiguous from 1.
    let rows = alert_rows(&c);
    assert_alternating(&rows);
    // The 8 Hz interval alarm rises and clears with each pass-by.
    assert_eq!(
        statuses(&rows, &format!("{KEY}/vc-d/8Hz/interval/alarm")),
        ["raised", "cleared", "raised", "cleared", "raised", "cleared"]
    );
    // Every event fails: the event alarm is raised once and stays raised.
    assert_eq!(statuses(&rows, &format!("{KEY}/vc-d/8Hz/event/alarm")), ["raised"]);
    // The gap and the clipped block each raise a health alert that clears 5 s later.
    assert_eq!(statuses(&rows, &format!("{KEY}/health/gap")), ["raised", "cleared"]);
    assert_eq!(statuses(&rows, &format!("{KEY}/health/clipping")), ["raised", "cleared"]);
    assert_eq!(count(&c, "SELECT COUNT(*) FROM health WHERE condition = 'gap'"), 1);
    assert_eq!(count(&c, "SELECT COUNT(*) FROM health WHERE condition = 'clipping'"), 1);

    // Interval values: 198 s of data in 10 s intervals, split by the gap and the clipped block.
    let n_int = count(&c, "SELECT COUNT(*) FROM intervals");
    assert!((16..=19).contains(&n_int), "{n_int} intervals");
    assert_eq!(count(&c, "SELECT COUNT(*) FROM progress"), 1);
    // Everything was delivered to the log sink before exit: the outbox is empty.
    assert_eq!(count(&c, "SELECT COUNT(*) FROM outbox"), 0, "{log}");
    let logged = log.matches("metrovib::alert").count();
    assert_eq!(logged, rows.len(), "one log line per notification");
}

#[test]
fn bundled_munich_recording_finds_the_seven_load_steps() {
    let dir = tempfile::tempdir().unwrap();
    let rec = root().join("recordings/munich-bridge.mcap");
    let cfg = write_config(dir.path(), &rec, "[events]\nrecord_mcap = false\n");
    let mut child = spawn(&cfg, &["--exit-at-end"], &[]);
    let status = wait(&mut child, Duration::from_secs(300));
    assert!(status.success(), "{}", log(&cfg));
    let c = db(&dir.path().join("state"));
    assert_eq!(count(&c, "SELECT COUNT(*) FROM events"), 7, "{}", log(&cfg));
    assert_alternating(&alert_rows(&c));
    assert_eq!(integrity(&c), "ok");
}
