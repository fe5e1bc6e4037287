//! `kill -9` in the middle of a paced replay, then a restart: the database is consistent, no
//! alert is duplicated (every key alternates raised/cleared, `seq` is contiguous), the replay
//! resumes after the last committed interval, and the event recordings written so far read back.
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use crate::serve_common;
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

/// (trigger_ns, start_ns, end_ns, class, max_level_db) of every stored event, by trigger.
fn event_rows(c: &rusqlite::Connection) -> Vec<(i64, i64, i64, String, f64)> {
    let mut st = c
        .prepare("SELECT trigger_ns, start_ns, end_ns, class, max_level_db FROM events ORDER BY 1")
        .unwrap();
    st.query_map([], |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?)))
        .unwrap()
        .collect::<Result<Vec<_>, _>>()
        .unwrap()
}

/// A config in `dir` with 2 s intervals (progress is committed several times per pass-by).
fn config_2s(dir: &std::path::Path, rec: &std::path::Path) -> std::path::PathBuf {
    let cfg = write_config(dir, rec, "");
    let text =
        std::fs::read_to_string(&cfg).unwrap().replace("interval_s = 10.0", "interval_s = 2.0");
    std::fs::write(&cfg, text).unwrap();
    cfg
}

/// `kill -9` while a pass-by is being tracked (its first intervals are committed, the event is
/// not), then a restart: the replay re-analyses from an interval boundary a detector warm-up
/// before the pass-by, so the event is stored once and whole, as an uninterrupted run stores
/// it; no interval or alert is stored twice.
#[test]
fn kill_9_during_a_pass_by_then_restart_finds_it_whole() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("synth.mcap");
    let spec = Spec {
        duration_s: 100,
        passbys_s: vec![50.0, 80.0],
        missing_blocks: vec![],
        clipped_blocks: vec![],
        ..Spec::default()
    };
    write_recording(&rec, &spec);
    // the uninterrupted reference
    let ref_dir = dir.path().join("reference");
    std::fs::create_dir_all(&ref_dir).unwrap();
    let ref_cfg = config_2s(&ref_dir, &rec);
    let mut child = spawn(&ref_cfg, &["--as-fast-as-possible", "--exit-at-end"], &[]);
    assert!(wait(&mut child, Duration::from_secs(120)).success(), "{}", log(&ref_cfg));
    let c = db(&ref_dir.join("state"));
    let want = event_rows(&c);
    let want_alerts = alert_rows(&c);
    let want_intervals = count(&c, "SELECT COUNT(*) FROM intervals");
    drop(c);
    assert_eq!(want.len(), 2, "{want:?}");
    let s = |ns: i64| (ns - T0_NS) as f64 / 1e9;
    // the 10 s envelope centred on 50 s: triggered after 45 s, window inside 43–60 s
    assert!(s(want[0].0) > 45.0 && s(want[0].0) < 49.0, "{want:?}");

    // the crash run, paced at 5× (1 s of data = 0.2 s): killed once the progress is past the
    // trigger of the first pass-by, which is emitted only ≈ 2 s after the level falls
    let crash_dir = dir.path().join("crash");
    std::fs::create_dir_all(&crash_dir).unwrap();
    let cfg = config_2s(&crash_dir, &rec);
    let state = crash_dir.join("state");
    let kill_at = want[0].0 + 1_000_000_000;
    let mut child = spawn(&cfg, &["--speed", "5"], &[]);
    until(Duration::from_secs(120), "progress past the trigger", || {
        let c = rusqlite::Connection::open(state.join("metrovib.sqlite")).ok()?;
        let t: i64 = c.query_row("SELECT MAX(t_ns) FROM progress", [], |r| r.get(0)).ok()?;
        (t >= kill_at).then_some(())
    });
    signal(&child, Signal::SIGKILL);
    let _ = wait(&mut child, Duration::from_secs(10));
    let c = db(&state);
    assert_eq!(integrity(&c), "ok");
    let stored: i64 = count(&c, "SELECT COUNT(*) FROM events");
    let resume = count(&c, "SELECT t_ns FROM progress");
    let restart = count(&c, "SELECT t_ns FROM restart");
    let before = alert_rows(&c);
    drop(c);
    assert_eq!(stored, 0, "the pass-by was already stored at the kill (resume {})", s(resume));
    assert!(s(resume) < s(want[0].2), "killed after the pass-by ended ({})", s(resume));
    // the restart point is an interval boundary at least warm-up (5 s) + pre-roll (2 s) before
    // the pending pass-by's trigger
    assert!(restart < resume, "restart {} resume {}", s(restart), s(resume));
    assert!(s(want[0].0) - s(restart) >= 7.0, "restart {}", s(restart));
    assert_eq!((restart - T0_NS) % 2_000_000_000, 0, "restart {} on the 2 s grid", s(restart));

    let mut child = spawn(&cfg, &["--as-fast-as-possible", "--exit-at-end"], &[]);
    assert!(wait(&mut child, Duration::from_secs(120)).success(), "{}", log(&cfg));
    let c = db(&state);
    assert_eq!(integrity(&c), "ok");
    let got = event_rows(&c);
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    for (g, w) in got.iter().zip(&want) {
        assert!((g.0 - w.0).abs() <= 20_000_000, "trigger {} vs {}", s(g.0), s(w.0));
        assert!((g.1 - w.1).abs() <= 20_000_000, "start {} vs {}", s(g.1), s(w.1));
        assert!((g.2 - w.2).abs() <= 250_000_000, "end {} vs {}", s(g.2), s(w.2));
        assert_eq!(g.3, w.3);
        assert!((g.4 - w.4).abs() < 0.1, "max level {} vs {}", g.4, w.4);
    }
    assert_eq!(
        count(&c, "SELECT COUNT(*) FROM (SELECT sensor, start_ns FROM intervals GROUP BY 1, 2 HAVING COUNT(*) > 1)"),
        0
    );
    assert_eq!(count(&c, "SELECT COUNT(*) FROM intervals"), want_intervals);
    let after = alert_rows(&c);
    assert_alternating(&after);
    assert_eq!(&after[..before.len()], &before[..], "history before the crash is unchanged");
    let keys = |r: &[(i64, String, String)]| -> Vec<(String, String)> {
        r.iter().map(|x| (x.1.clone(), x.2.clone())).collect()
    };
    assert_eq!(keys(&after), keys(&want_alerts), "the same alerts as the uninterrupted run");
    let l = log(&cfg);
    assert!(l.contains("rewound") && l.contains("acc1"), "{l}");
    assert!(count(&c, "SELECT t_ns FROM restart") == count(&c, "SELECT t_ns FROM progress"));
}
