//! The rolling MCAP recorder: live blocks of two sensors written with size and age rotation;
//! every file is read back with `source::mcap_read` AND with the Python `mcap` +
//! `mcap-ros2-support` libraries (`tests/py/read_accel.py`), and together they hold every block
//! exactly once, in order. Also: file names carry the UTC start time, and an unfinished file
//! (crash) is readable up to its last flush, and `retain_bytes` deletes the oldest files.
//!
//! The Python part needs `python3` with `mcap mcap-ros2-support` (or `$METROVIB_PYTHON`); without
//! it the test FAILS saying so, unless `METROVIB_WITHOUT_PYTHON=1` leaves that part out on
//! purpose (never under `CI=true`).

#![allow(clippy::unwrap_used)] // test code: a panic is a test failure

use metrovib::sample::SampleBlock;
use metrovib::source::mcap_read::read_recording;
use metrovib::source::rolling::{RollingCompression, RollingConfig, RollingRecorder};
use metrovib::units::TimestampNs;
use std::path::{Path, PathBuf};
use std::process::Command;

const T0: i64 = 1_765_654_200_000_000_000; // 2025-12-13T19:30:00Z

fn block(sensor: &str, k: u64) -> SampleBlock {
    SampleBlock {
        sensor_id: format!("roll/{sensor}"),
        channel: format!("/vib/roll/{sensor}/accel"),
        t0: TimestampNs(T0 + k as i64 * 100_000_000),
        sample_rate_hz: 1000.0,
        first_sample_index: k * 100,
        x: (0..100).map(|i| ((k * 100 + i) as f32 * 0.01).sin()).collect(),
        y: (0..100).map(|i| i as f32 * -1e-3).collect(),
        z: (0..100).map(|i| 9.81 + (k + i) as f32 * 1e-4).collect(),
        flags: (k % 2) as u32,
    }
}

/// (sensor_id, first_sample_index, x) of every message, read by Python.
fn python_read(py: &str, path: &Path) -> Vec<(String, u64, Vec<f32>)> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py/read_accel.py");
    let out = Command::new(py).arg(script).arg(path).output().unwrap();
    assert!(
        out.status.success(),
        "read_accel.py {}: {}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["profile"], "ros2");
    v["messages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let x = m["x"].as_array().unwrap().iter().map(|f| f.as_f64().unwrap() as f32).collect();
            (
                m["sensor_id"].as_str().unwrap().to_string(),
                m["first_sample_index"].as_u64().unwrap(),
                x,
            )
        })
        .collect()
}

#[test]
fn size_and_age_rotation_and_every_file_reads_back_in_rust_and_python() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = RollingConfig {
        max_bytes: 16 * 1024,
        max_age_s: 30,
        compression: RollingCompression::Lz4,
        chunk_size_bytes: 4096,
        flush_every_s: 5,
        ..RollingConfig::new(&dir.path().join("live"))
    };
    let mut rec = RollingRecorder::new(&cfg, "roll").unwrap();
    let mut written: Vec<SampleBlock> = Vec::new();
    // Phase 1: 60 blocks per sensor within 6 s of wall time → size rotation (≈1.2 KB per block).
    for k in 0..60 {
        let now = T0 + k as i64 * 100_000_000;
        for s in ["a1", "b2"] {
            let b = block(s, k);
            rec.write(&b, now).unwrap();
            written.push(b);
        }
    }
    let files_size = rec.finish().unwrap();
    assert!(files_size.len() >= 3, "size rotation: {} files", files_size.len());
    for f in &files_size {
        let len = std::fs::metadata(f).unwrap().len();
        assert!(len < cfg.max_bytes + 8 * 1024, "{}: {len} B", f.display());
    }

    // Phase 2 (another recorder, no size limit in reach): the wall clock jumps by 40 s
    // (> max_age_s) → age rotation; the new file is named after the time it was opened.
    let age_cfg = RollingConfig { max_bytes: 1 << 30, ..cfg.clone() };
    let mut rec = RollingRecorder::new(&age_cfg, "roll").unwrap();
    for (k, now) in [(60, T0), (61, T0 + 1_000_000_000), (62, T0 + 40_000_000_000)] {
        let b = block("a1", k);
        rec.write(&b, now).unwrap();
        written.push(b);
    }
    let files_age = rec.finish().unwrap();
    let names: Vec<&str> =
        files_age.iter().map(|p| p.file_name().unwrap().to_str().unwrap()).collect();
    // The first name exists already (phase 1 opened a file at T0 too): suffix _1.
    assert_eq!(
        names,
        ["live_roll_20251213T193000.000Z_1.mcap", "live_roll_20251213T193040.000Z.mcap"]
    );
    let first_names: Vec<&str> =
        files_size.iter().map(|p| p.file_name().unwrap().to_str().unwrap()).collect();
    assert_eq!(first_names[0], "live_roll_20251213T193000.000Z.mcap");
    let mut sorted = first_names.clone();
    sorted.sort();
    assert_eq!(first_names, sorted, "file names sort in rotation order");
    let files: Vec<PathBuf> = files_size.iter().chain(&files_age).cloned().collect();

    // Rust read-back: every file is complete (indexed read, no errors) and together they hold
    // every block once, in order per sensor.
    let mut rust_seen: Vec<SampleBlock> = Vec::new();
    for f in &files {
        let (r, errors) = read_recording(f);
        assert!(errors.is_empty(), "{}: {errors:?}", f.display());
        assert_eq!(
            r.statistics_message_count,
            Some(r.messages_read),
            "{} has a summary",
            f.display()
        );
        for s in &r.sensors {
            rust_seen.extend(s.blocks.iter().cloned());
        }
    }
    for s in ["roll/a1", "roll/b2"] {
        let want: Vec<&SampleBlock> = written.iter().filter(|b| b.sensor_id == s).collect();
        let got: Vec<&SampleBlock> = rust_seen.iter().filter(|b| b.sensor_id == s).collect();
        assert_eq!(got.len(), want.len(), "{s}");
        for (g, w) in got.iter().zip(&want) {
            assert_eq!(
                (g.t0, g.first_sample_index, &g.x, &g.y, &g.z, g.flags),
                (w.t0, w.first_sample_index, &w.x, &w.y, &w.z, w.flags)
            );
            assert_eq!(g.channel, w.channel);
        }
    }

    // Python read-back of the same files.
    let Some(py) = crate::tools::python("mcap, mcap_ros2", "mcap mcap-ros2-support") else {
        return;
    };
    let mut py_seen: Vec<(String, u64, Vec<f32>)> = Vec::new();
    for f in &files {
        py_seen.extend(python_read(&py, f));
    }
    let mut want: Vec<(String, u64, Vec<f32>)> =
        written.iter().map(|b| (b.sensor_id.clone(), b.first_sample_index, b.x.clone())).collect();
    py_seen.sort_by(|a, b| (&a.0, a.1).cmp(&(&b.0, b.1)));
    want.sort_by(|a, b| (&a.0, a.1).cmp(&(&b.0, b.1)));
    assert_eq!(py_seen, want);
}

#[test]
fn retention_deletes_the_oldest_files_beyond_retain_bytes() {
    let dir = tempfile::tempdir().unwrap();
    // a file left by an earlier run counts too (oldest by name)
    let old = dir.path().join("live_roll_20000101T000000.000Z.mcap");
    std::fs::write(&old, vec![0u8; 8192]).unwrap();
    let other_site = dir.path().join("live_other_20000101T000000.000Z.mcap");
    std::fs::write(&other_site, vec![0u8; 8192]).unwrap();
    let cfg = RollingConfig {
        max_bytes: 16 * 1024,
        chunk_size_bytes: 4096,
        compression: RollingCompression::Lz4,
        retain_bytes: 40 * 1024,
        ..RollingConfig::new(dir.path())
    };
    let mut rec = RollingRecorder::new(&cfg, "roll").unwrap();
    for k in 0..200 {
        for s in ["a1", "b2"] {
            // 1 ms apart on the wall clock, so every file gets its own name
            rec.write(&block(s, k), T0 + k as i64 * 1_000_000).unwrap();
        }
    }
    let deleted = rec.deleted_files().to_vec();
    let kept = rec.finished_files().to_vec();
    let current = rec.current_path().map(Path::to_path_buf);
    assert!(deleted.len() >= 2, "deleted {deleted:?}");
    assert_eq!(deleted[0], old, "the oldest goes first");
    assert!(!old.exists() && other_site.exists(), "only this site's files are managed");
    let total: u64 = kept.iter().map(|f| std::fs::metadata(f).unwrap().len()).sum();
    assert!(total <= cfg.retain_bytes, "{total} B kept");
    assert!(!kept.is_empty() && current.as_ref().is_some_and(|c| c.exists()));
    // the kept files are the newest finished ones, each still a valid recording
    let newest_deleted = deleted.iter().max().unwrap();
    for f in &kept {
        assert!(f > newest_deleted, "{} kept but older than a deleted file", f.display());
        let (r, errors) = read_recording(f);
        assert!(errors.is_empty() && r.sensor("roll/a1").is_some(), "{}", f.display());
    }
}

#[test]
fn unfinished_file_is_readable_up_to_the_last_flush() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = RollingConfig {
        flush_every_s: 1,
        compression: RollingCompression::Zstd,
        ..RollingConfig::new(dir.path())
    };
    let mut rec = RollingRecorder::new(&cfg, "roll").unwrap();
    for k in 0..30 {
        rec.write(&block("a1", k), T0 + k as i64 * 100_000_000).unwrap();
    }
    let path: PathBuf = rec.current_path().unwrap().to_path_buf();
    // A crash: the recorder is forgotten without finish (no summary, no footer).
    std::mem::forget(rec);
    let (r, _errors) = read_recording(&path);
    let s = r.sensor("roll/a1").expect("blocks before the last flush are readable");
    // Flushes happened at 1 s and 2 s of wall time: at least the first 20 blocks are on disk.
    assert!(s.blocks.len() >= 20, "{} blocks readable", s.blocks.len());
    for (k, b) in s.blocks.iter().enumerate() {
        assert_eq!(b.first_sample_index, k as u64 * 100);
    }
}

#[test]
fn invalid_config_and_site_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = RollingConfig { max_bytes: 10, max_age_s: 0, ..RollingConfig::new(dir.path()) };
    let e = RollingRecorder::new(&cfg, "a/b").err().unwrap().to_string();
    assert!(e.contains("max_bytes") && e.contains("max_age_s") && e.contains("site"), "{e}");
    let e = toml::from_str::<RollingConfig>("dir = \"/x\"\nmax_byte = 5").unwrap_err().to_string();
    assert!(e.contains("max_byte"), "{e}");
}
