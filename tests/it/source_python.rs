//! Interoperability with the reference Python libraries (`mcap`, `mcap-ros2-support`):
//! Python decodes a Rust-written recording, and Rust reads Python-written lz4/zstd recordings.
//!
//! Needs `python3` (or `$METROVIB_PYTHON`) with `pip install mcap mcap-ros2-support`. If they are
//! missing the tests FAIL with a message saying so; `METROVIB_WITHOUT_PYTHON=1` leaves them out
//! deliberately, except under `CI=true` (`tools::python`).

#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use metrovib::sample::SampleBlock;
use metrovib::source::accel_block::ACCEL_BLOCK_MSGDEF;
use metrovib::source::mcap_raw::ReadMode;
use metrovib::source::mcap_read::read_recording;
use metrovib::source::mcap_write::{RecordingWriter, SensorConstants, WriterOptions};
use metrovib::units::TimestampNs;
use std::path::{Path, PathBuf};
use std::process::Command;

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py").join(name)
}

fn blocks() -> Vec<SampleBlock> {
    (0..4u64)
        .map(|i| SampleBlock {
            sensor_id: String::new(),
            channel: String::new(),
            t0: TimestampNs(1_700_000_000_000_000_000 + i as i64 * 100_000_000),
            sample_rate_hz: 1000.0,
            first_sample_index: i * 100,
            x: (0..100).map(|k| (k as f32 * 0.1).sin()).collect(),
            y: (0..100).map(|k| -(k as f32) * 1e-3).collect(),
            z: (0..100).map(|k| 9.81 + k as f32 * 1e-4).collect(),
            flags: i as u32,
        })
        .collect()
}

#[test]
fn python_reads_rust_recording() {
    let Some(py) = crate::tools::python("mcap, mcap_ros2", "mcap mcap-ros2-support") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("rust.mcap");
    let mut w = RecordingWriter::create(&path, &WriterOptions::default()).unwrap();
    let consts = SensorConstants { serial: Some("SN7".into()), ..Default::default() };
    let ch = w.add_sensor("site1", "acc1", &consts).unwrap();
    for b in blocks() {
        w.write_sample_block(ch, &b).unwrap();
    }
    w.finish().unwrap();
    let out = Command::new(&py).arg(script("read_accel.py")).arg(&path).output().unwrap();
    assert!(out.status.success(), "read_accel.py failed: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["profile"], "ros2");
    let msgs = v["messages"].as_array().unwrap();
    assert_eq!(msgs.len(), 4);
    for (m, b) in msgs.iter().zip(blocks()) {
        assert_eq!(m["topic"], "/vib/site1/acc1/accel");
        assert_eq!(m["schema"], "metrovib_msgs/msg/AccelBlock");
        assert_eq!(m["schema_encoding"], "ros2msg");
        assert_eq!(m["message_encoding"], "cdr");
        assert_eq!(m["channel_metadata"]["offered_qos_profiles"], "");
        assert_eq!(m["channel_metadata"]["serial"], "SN7");
        assert_eq!(m["sensor_id"], "site1/acc1");
        assert_eq!(m["unit"], "m/s^2");
        assert_eq!(m["log_time"].as_u64().unwrap(), b.t0.0 as u64);
        assert_eq!(m["publish_time"].as_u64().unwrap(), b.t0.0 as u64);
        let stamp =
            m["stamp_sec"].as_i64().unwrap() * 1_000_000_000 + m["stamp_nanosec"].as_i64().unwrap();
        assert_eq!(stamp, b.t0.0);
        assert_eq!(m["sample_rate_hz"].as_f64().unwrap(), 1000.0);
        assert_eq!(m["first_sample_index"].as_u64().unwrap(), b.first_sample_index);
        assert_eq!(m["flags"].as_u64().unwrap(), u64::from(b.flags));
        assert_eq!(m["orientation"], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
        for (key, want) in [("x", &b.x), ("y", &b.y), ("z", &b.z)] {
            let got: Vec<f32> =
                m[key].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() as f32).collect();
            assert_eq!(&got, want, "axis {key}");
        }
    }
}

#[test]
fn rust_reads_python_lz4_and_zstd_recordings() {
    let Some(py) = crate::tools::python("mcap, mcap_ros2", "mcap mcap-ros2-support") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let msgdef = dir.path().join("AccelBlock.msgdef");
    std::fs::write(&msgdef, ACCEL_BLOCK_MSGDEF).unwrap();
    for comp in ["lz4", "zstd"] {
        let path = dir.path().join(format!("py-{comp}.mcap"));
        let out = Command::new(&py)
            .arg(script("write_accel.py"))
            .arg(&path)
            .arg(comp)
            .arg(&msgdef)
            .output()
            .unwrap();
        assert!(out.status.success(), "write_accel.py: {}", String::from_utf8_lossy(&out.stderr));
        let (rec, errors) = read_recording(&path);
        assert!(errors.is_empty(), "{comp}: {errors:?}");
        assert_eq!(rec.mode, ReadMode::Indexed, "{comp}");
        let s = rec.sensor("py/acc1").unwrap();
        assert_eq!(s.blocks.len(), 5);
        for (b, blk) in s.blocks.iter().enumerate() {
            assert_eq!(blk.first_sample_index, b as u64 * 50);
            assert_eq!(blk.flags, b as u32);
            assert_eq!(blk.t0.0, 1_700_000_000_000_000_000 + b as i64 * 500_000_000);
            assert!(blk.y.is_empty());
            for i in 0..50 {
                // Python wrote g as float32; we convert to m/s².
                let xg = (0.001 * (b * 50 + i) as f64) as f32;
                let zg = (1.0 + 0.5 * i as f64 / 50.0) as f32;
                assert_eq!(blk.x[i], (f64::from(xg) * 9.80665) as f32);
                assert_eq!(blk.z[i], (f64::from(zg) * 9.80665) as f32);
            }
        }
        let bytes = std::fs::read(&path).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert!(!summary.chunk_indexes.is_empty());
        assert!(summary.chunk_indexes.iter().all(|c| c.compression == comp), "{comp}");
    }
}
