//! Replay throughput and memory of the real binary (ignored by default; run with
//! `cargo test --release --test it serve_perf -- --ignored --nocapture`): 16 sensors at 1024 Hz,
//! `SECONDS` of data (default 600) with a pass-by every 120 s, replayed as fast as possible.
//! Prints the real-time factor and the peak RSS (`/usr/bin/time`-free: the daemon's own
//! `metrovib_resident_memory_bytes` at the end, sampled over HTTP, and `VmHWM`).
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use crate::serve_common;
use metrovib::sample::SampleBlock;
use metrovib::source::mcap_write::{RecordingWriter, SensorConstants, WriterOptions};
use metrovib::units::TimestampNs;
use serve_common::*;
use std::time::{Duration, Instant};

#[test]
#[ignore = "benchmark: run explicitly"]
fn replay_16_sensors_as_fast_as_possible() {
    let secs: usize = std::env::var("SECONDS").ok().and_then(|s| s.parse().ok()).unwrap_or(600);
    let dir = tempfile::tempdir().unwrap();
    if std::env::var_os("METROVIB_PERF_KEEP").is_some() {
        eprintln!("keeping {}", dir.path().display());
    }
    let rec = dir.path().join("16.mcap");
    let fs = 1024usize;
    let spec = Spec {
        duration_s: secs,
        passbys_s: (0..secs / 120).map(|k| 60.0 + 120.0 * k as f64).collect(),
        missing_blocks: vec![],
        clipped_blocks: vec![],
        ..Spec::default()
    };
    // The synthetic signal is generated at 256 Hz; repeat each sample 4× for 1024 Hz.
    let x: Vec<f32> = synth_signal(&spec).iter().flat_map(|v| [*v; 4]).collect();
    let mut w = RecordingWriter::create(&rec, &WriterOptions::default()).unwrap();
    let chans: Vec<_> = (0..16)
        .map(|i| w.add_sensor("perf", &format!("s{i:02}"), &SensorConstants::default()).unwrap())
        .collect();
    for k in 0..secs {
        for (i, ch) in chans.iter().enumerate() {
            let b = SampleBlock {
                sensor_id: format!("perf/s{i:02}"),
                channel: format!("/vib/perf/s{i:02}/accel"),
                t0: TimestampNs(T0_NS + k as i64 * 1_000_000_000),
                sample_rate_hz: fs as f64,
                first_sample_index: (k * fs) as u64,
                x: vec![],
                y: vec![],
                z: x[k * fs..(k + 1) * fs].to_vec(),
                flags: 0,
            };
            w.write_sample_block(*ch, &b).unwrap();
        }
    }
    w.finish().unwrap();
    let cfg = write_config(dir.path(), &rec, "[events]\nrecord_mcap = true\n");
    let t = Instant::now();
    let mut child = spawn(&cfg, &["--exit-at-end"], &[]);
    let pid = child.id();
    let mut rss_samples = Vec::new();
    // (VmRSS, RssAnon, RssFile + RssShmem) in kB, and utime + stime in clock ticks
    let mut split = Vec::new();
    let mut cpu_ticks = 0u64;
    while child.try_wait().unwrap().is_none() {
        if let Ok(s) = std::fs::read_to_string(format!("/proc/{pid}/status")) {
            let kb = |key: &str| -> u64 {
                s.lines()
                    .find(|l| l.starts_with(key))
                    .and_then(|l| l.split_whitespace().nth(1))
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(0)
            };
            if kb("VmRSS:") > 0 {
                rss_samples.push(kb("VmRSS:"));
                split.push((kb("RssAnon:"), kb("RssFile:") + kb("RssShmem:")));
            }
        }
        if let Ok(s) = std::fs::read_to_string(format!("/proc/{pid}/stat")) {
            // fields after the ")" of the command name: utime and stime are fields 14 and 15
            if let Some(rest) = s.rsplit(')').next() {
                let f: Vec<&str> = rest.split_whitespace().collect();
                let t = |i: usize| f.get(i).and_then(|v| v.parse::<u64>().ok()).unwrap_or(0);
                cpu_ticks = cpu_ticks.max(t(11) + t(12));
            }
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let took = t.elapsed().as_secs_f64();
    let status = child.wait().unwrap();
    assert!(status.success(), "{}", log(&cfg));
    let c = db(&dir.path().join("state"));
    let intervals = count(&c, "SELECT COUNT(*) FROM intervals");
    let events = count(&c, "SELECT COUNT(*) FROM events");
    let n = rss_samples.len();
    let q = |f: f64| rss_samples.get(((n as f64 - 1.0) * f) as usize).copied().unwrap_or(0) / 1024;
    println!(
        "16 sensors × {secs} s at 1024 Hz: {took:.1} s wall = {:.0}× real time; {intervals} intervals, \
         {events} events; RSS MB at 10 % / 50 % / 90 % / max of the run: {} / {} / {} / {}",
        secs as f64 / took,
        q(0.1),
        q(0.5),
        q(0.9),
        rss_samples.iter().max().copied().unwrap_or(0) / 1024
    );
    let at =
        |f: f64| split.get(((split.len() as f64 - 1.0) * f) as usize).copied().unwrap_or((0, 0));
    let (a0, f0) = at(0.1);
    let (am, fm) = at(0.5);
    let (a1, f1) = at(0.9);
    println!(
        "anonymous RSS {} / {} / {} MB, file-backed + shared {} / {} / {} MB (10 / 50 / 90 %); \
         CPU (user + system, to the last sample) {:.1} s = {:.0} % of one core over the run",
        a0 / 1024,
        am / 1024,
        a1 / 1024,
        f0 / 1024,
        fm / 1024,
        f1 / 1024,
        cpu_ticks as f64 / 100.0,
        100.0 * cpu_ticks as f64 / 100.0 / took
    );
    assert_eq!(events as usize, 16 * spec.passbys_s.len());
    if std::env::var_os("METROVIB_PERF_KEEP").is_some() {
        let _ = dir.keep();
    }
    assert!(intervals >= 16 * (secs as i64 / 10 - 1));
}
