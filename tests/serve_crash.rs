//! `kill -9` in the middle of a paced replay, then a restart: the database is consistent, no
//! alert is duplicated (every key alternates raised/cleared, `seq` is contiguous), the replay
//! resumes after the last committed interval, and the event recordings written so far read back.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

mod serve_common;
use metrovib::source::mcap_read::read_recording;
use nix::sys::signal::Signal;
use serve_common::*;
use std::time::Duration;

#[test]
fn kill_9_then_restart_has_no_duplicate_alerts() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("synth.mcap");
    write_recording(&rec, &Spec::default());
    let cfg = write_config(dir.path(), &rec, "");
    let state = dir.path().join("state");
    // 200 s of data at 20× real time: 10 s of wall time. Kill it after the second pass-by
    // (t ≈ 115 s of data) has been alerted.
    let mut child = spawn(&cfg, &["--speed", "20"], &[]);
    until(Duration::from_secs(120), "two events committed", || {
        let c = rusqlite::Connection::open(state.join("metrovib.sqlite")).ok()?;
        let n: i64 = c.query_row("SELECT COUNT(*) FROM events", [], |r| r.get(0)).ok()?;
        (n >= 2).then_some(())
    });
    signal(&child, Signal::SIGKILL);
    let _ = wait(&mut child, Duration::from_secs(10));
    let c = db(&state);
    assert_eq!(integrity(&c), "ok");
    let before = alert_rows(&c);
    assert!(!before.is_empty());
    assert_alternating(&before);
    let resume: i64 = c.query_row("SELECT t_ns FROM progress", [], |r| r.get(0)).unwrap();
    drop(c);

    let mut child = spawn(&cfg, &["--as-fast-as-possible", "--exit-at-end"], &[]);
    let status = wait(&mut child, Duration::from_secs(240));
    assert!(status.success(), "{}", log(&cfg));
    let c = db(&state);
    assert_eq!(integrity(&c), "ok");
    let after = alert_rows(&c);
    assert_alternating(&after);
    assert_eq!(&after[..before.len()], &before[..], "history before the crash is unchanged");
    assert!(after.len() > before.len(), "the rest of the recording was alerted");
    // The restart skipped what was already committed.
    assert!(log(&cfg).contains("resumed_sensors=1"), "{}", log(&cfg));
    assert!(resume > T0_NS);
    assert!(count(&c, "SELECT MAX(t_ns) FROM progress") > resume, "progress moved on");
    // No interval was stored twice and the last pass-by was still found.
    assert_eq!(
        count(&c, "SELECT COUNT(*) FROM (SELECT sensor, start_ns FROM intervals GROUP BY 1, 2 HAVING COUNT(*) > 1)"),
        0
    );
    assert!(count(&c, "SELECT COUNT(*) FROM events") >= 3);
    // Every event recording that was finished reads back; a `.part` left by the kill reads up
    // to its last flushed chunk without panicking.
    for f in std::fs::read_dir(state.join("events")).unwrap().flatten() {
        let (r, _) = read_recording(&f.path());
        if f.path().extension().is_some_and(|e| e == "mcap") {
            assert!(!r.sensors.is_empty(), "{:?}", f.path());
        }
    }
}
