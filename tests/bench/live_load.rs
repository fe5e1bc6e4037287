//! Live load harness: 64 triaxial sensors at 1024 Hz published over zenoh on loopback into a
//! [`ZenohSource`], each sensor's three axes fed to streaming Welch 1/3-octave analysers
//! (`dsp::WelchBandAnalyzer`, 8 s windows, 50 % overlap, bands n = 0..=24) with an interval
//! value (band mean squares) taken every second of data.
//!
//! The publisher is this same binary re-executed as a child process
//! (`METROVIB_LIVE_LOAD_PUBLISHER=1`), so the CPU share measured from `/proc/self/stat`
//! (utime + stime of every thread of this process, zenoh's included, over wall time) is the
//! receiving side only. Blocks are 128 samples (125 ms), stamped with the publisher's wall clock,
//! so the receive latency (arrival − stamp of the block's last sample) is reported too.
//!
//! Run: `cargo bench --bench live_load` (30 s of load; `METROVIB_LIVE_LOAD_S` overrides). Under
//! `cargo test --all-targets` it runs 3 s as a smoke test. Port 18300.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a bench harness: a panic is a failure

mod common;
use common::{cpu_s, now_ns};

use metrovib::dsp::octave::bands;
use metrovib::dsp::WelchBandAnalyzer;
use metrovib::sample::SampleBlock;
use metrovib::source::accel_block::{AccelBlock, ACCEL_BLOCK_SCHEMA_NAME};
use metrovib::source::live::LiveEvent;
use metrovib::source::zenoh::{ZenohSource, ZenohSourceConfig};
use metrovib::units::TimestampNs;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

const SENSORS: usize = 64;
const FS: f64 = 1024.0;
const BLOCK: usize = 128;
const PORT: u16 = 18300;
const SITE: &str = "load";

async fn publisher(seconds: f64) {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", "\"peer\"").unwrap();
    c.insert_json5("connect/endpoints", &format!("[\"tcp/127.0.0.1:{PORT}\"]")).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    let s = zenoh::open(c).await.unwrap();
    let mut pubs = Vec::new();
    for i in 0..SENSORS {
        let p = s
            .declare_publisher(format!("vib/{SITE}/s{i:02}/accel"))
            .encoding(zenoh::bytes::Encoding::APPLICATION_CDR.with_schema(ACCEL_BLOCK_SCHEMA_NAME))
            .congestion_control(zenoh::qos::CongestionControl::Block)
            .await
            .unwrap();
        pubs.push(p);
    }
    let t0 = Instant::now();
    while !pubs[SENSORS - 1].matching_status().await.unwrap().matching() {
        assert!(t0.elapsed() < Duration::from_secs(20), "no subscriber");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let blocks = (seconds * FS / BLOCK as f64).round() as u64;
    let period = Duration::from_secs_f64(BLOCK as f64 / FS);
    let mut tick = tokio::time::interval(period);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Burst);
    for k in 0..blocks {
        tick.tick().await;
        // The block's last sample is "now": t0 = now − (BLOCK − 1)/fs.
        let t_first = now_ns() - ((BLOCK - 1) as f64 / FS * 1e9) as i64;
        for (i, p) in pubs.iter().enumerate() {
            let x: Vec<f32> = (0..BLOCK)
                .map(|j| {
                    (((k as usize * BLOCK + j) as f32) * 0.05 * (1 + i % 7) as f32).sin() * 0.01
                })
                .collect();
            let b = SampleBlock {
                sensor_id: format!("{SITE}/s{i:02}"),
                channel: String::new(),
                t0: TimestampNs(t_first),
                sample_rate_hz: FS,
                first_sample_index: k * BLOCK as u64,
                y: x.iter().map(|v| v * 0.5).collect(),
                z: x.iter().map(|v| v + 9.81).collect(),
                x,
                flags: 0,
            };
            p.put(AccelBlock::from_sample_block(&b, "f").encode().unwrap()).await.unwrap();
        }
    }
    tokio::time::sleep(Duration::from_millis(500)).await;
    drop(pubs);
    let _ = tokio::time::timeout(Duration::from_secs(5), s.close()).await;
}

struct Sensor {
    an: [WelchBandAnalyzer; 3],
    since_interval: usize,
    intervals: u64,
}

async fn receiver(seconds: f64) {
    let cfg =
        ZenohSourceConfig { listen: vec![format!("tcp/127.0.0.1:{PORT}")], ..Default::default() };
    let src = ZenohSource::open(&cfg, SITE).await.unwrap();
    let exe = std::env::current_exe().unwrap();
    let mut child = std::process::Command::new(exe)
        .env("METROVIB_LIVE_LOAD_PUBLISHER", "1")
        .env("METROVIB_LIVE_LOAD_S", seconds.to_string())
        .spawn()
        .unwrap();
    let bl = bands(0, 24);
    let nb = bl.len();
    let mut sensors: BTreeMap<String, Sensor> = BTreeMap::new();
    let (mut acc, mut vel) = (vec![0.0; nb], vec![0.0; nb]);
    let expected = SENSORS as u64 * (seconds * FS / BLOCK as f64).round() as u64;
    let mut latencies_ms: Vec<f64> = Vec::with_capacity(expected as usize);
    let (mut blocks, mut samples, mut drops) = (0u64, 0u64, 0u64);
    let mut started: Option<(Instant, f64)> = None;
    loop {
        let ev = match tokio::time::timeout(Duration::from_secs(5), src.recv()).await {
            Ok(Some(ev)) => ev,
            Ok(None) | Err(_) => break,
        };
        let LiveEvent::Block(b) = ev else {
            if let LiveEvent::Dropped { count, .. } = ev {
                drops += count;
            }
            continue;
        };
        let arrival = now_ns();
        if started.is_none() {
            started = Some((Instant::now(), cpu_s("self")));
        }
        let last = b.t0.0 + ((b.len() - 1) as f64 / FS * 1e9) as i64;
        latencies_ms.push((arrival - last) as f64 * 1e-6);
        let s = sensors.entry(b.sensor_id.clone()).or_insert_with(|| Sensor {
            an: [(); 3].map(|_| WelchBandAnalyzer::new(FS, 8.0, 0.5, &bl).unwrap()),
            since_interval: 0,
            intervals: 0,
        });
        for (a, x) in s.an.iter_mut().zip([&b.x, &b.y, &b.z]) {
            a.push(x).unwrap();
        }
        s.since_interval += b.len();
        if s.since_interval >= FS as usize {
            s.since_interval -= FS as usize;
            for a in s.an.iter_mut() {
                a.take_mean_square_into(&mut acc, &mut vel);
            }
            s.intervals += 1;
        }
        blocks += 1;
        samples += b.len() as u64;
        if blocks == expected {
            break;
        }
    }
    let (t_start, cpu_start) = started.expect("no block received");
    let wall = t_start.elapsed().as_secs_f64();
    let cpu = cpu_s("self") - cpu_start;
    let status = child.wait().unwrap();
    let st = src.stats();
    src.close().await;
    latencies_ms.sort_by(f64::total_cmp);
    let pct = |p: f64| latencies_ms[((latencies_ms.len() - 1) as f64 * p) as usize];
    let intervals: u64 = sensors.values().map(|s| s.intervals).sum();
    println!("live_load: {SENSORS} sensors × 3 axes × {FS} Hz, {BLOCK}-sample blocks, {seconds} s");
    println!("  blocks {blocks}/{expected}, samples/axis {samples}, intervals {intervals}");
    println!(
        "  ring drops {} (events {drops}), malformed {}, publisher exit {status}",
        st.dropped, st.malformed
    );
    println!(
        "  throughput {:.0} samples/s (3 axes: {:.0}/s), {:.0} blocks/s",
        samples as f64 / wall,
        3.0 * samples as f64 / wall,
        blocks as f64 / wall
    );
    println!("  CPU {cpu:.2} s over {wall:.2} s wall = {:.1} % of one core", 100.0 * cpu / wall);
    println!(
        "  receive latency p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms",
        pct(0.5),
        pct(0.99),
        pct(1.0)
    );
    assert!(status.success(), "publisher failed");
    assert_eq!(st.malformed, 0);
    assert_eq!(blocks + st.dropped, expected, "every block received or counted as dropped");
}

fn main() {
    let bench_mode = std::env::args().any(|a| a == "--bench");
    let seconds: f64 = std::env::var("METROVIB_LIVE_LOAD_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if bench_mode { 30.0 } else { 3.0 });
    let rt =
        tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
    if std::env::var("METROVIB_LIVE_LOAD_PUBLISHER").as_deref() == Ok("1") {
        rt.block_on(publisher(seconds));
    } else {
        rt.block_on(receiver(seconds));
    }
}
