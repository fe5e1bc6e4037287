//! Whole-daemon live load: the real `metrovib serve` binary with a live zenoh source on loopback,
//! 64 triaxial sensors at 1024 Hz published by this harness (128-sample blocks, stamped with the
//! wall clock), 1 s intervals, every interval assessed and alerted, alerts published by the
//! daemon's zenoh sink on `vib/<site>/alerts` and received here.
//!
//! Measured:
//! * **CPU share of the daemon process** (utime + stime of all its threads, from
//!   `/proc/<pid>/stat`, over the measurement window after a warm-up), i.e. analysis, alerting,
//!   SQLite, zenoh and HTTP together; the publisher (this process) is excluded.
//! * **Alert latency**: from the end of the analysis interval that raised (or cleared) an alert
//!   to the alert's arrival from the zenoh sink: arrival − `starts_at_ns` for a raise (with
//!   `hold_s = 0` that is the interval end), arrival − `ends_at_ns` for a clear. The interval end
//!   is the data time of its last block's end; blocks are published as soon as their last sample
//!   is "taken", so this includes transport, analysis, the alert engine and the sink.
//!
//! Each sensor alternates 3 s of a loud 8 Hz tone (above VC-D, VC-E and GB 10070) with 3 s of
//! near silence, staggered across sensors, so alerts are raised and cleared all the time.
//!
//! Run: `cargo bench --bench daemon_live` (40 s; `METROVIB_DAEMON_LIVE_S` overrides). Under
//! `cargo test --all-targets` it runs 8 s as a smoke test with loose checks. Port 18320.

#![allow(clippy::unwrap_used, clippy::expect_used)] // a bench harness: a panic is a failure

mod common;
use common::{cpu_s, now_ns};

use metrovib::alert::{AlertStatus, Notification};
use metrovib::sample::SampleBlock;
use metrovib::source::accel_block::{AccelBlock, ACCEL_BLOCK_SCHEMA_NAME};
use metrovib::units::TimestampNs;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const SENSORS: usize = 64;
const FS: f64 = 1024.0;
const BLOCK: usize = 128;
const PORT: u16 = 18320;
const SITE: &str = "tianjin-line3";
/// Loud/quiet half-period, s.
const HALF_S: f64 = 3.0;
const WARMUP_S: f64 = 5.0;

fn rss_mb(pid: u32) -> f64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmRSS:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap_or(0.0)
        / 1024.0
}

fn spawn_daemon(dir: &Path) -> Child {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cfg = format!(
        "site = {site:?}\nstate_dir = {state:?}\ninterval_s = 1.0\ngrace_s = 10.0\n\
         [http]\nlisten = \"127.0.0.1:0\"\n\
         [sources.zenoh]\nlisten = [\"tcp/127.0.0.1:{PORT}\"]\nring_capacity = 8192\n\
         [sinks.zenoh]\nenabled = true\n\
         [alerts]\nhold_s = 0.0\nhysteresis_db = 1.0\nper_band = false\non_events = false\n\
         [health]\noffline_s = 30.0\nclear_after_s = 30.0\ncheck_every_s = 1.0\n\
         [events]\nrecord_mcap = false\n",
        site = root.join("calibration/tianjin-line3").display().to_string(),
        state = dir.join("state").display().to_string(),
    );
    let path = dir.join("serve.toml");
    std::fs::write(&path, cfg).unwrap();
    let log = std::fs::File::create(dir.join("serve.log")).unwrap();
    Command::new(env!("CARGO_BIN_EXE_metrovib"))
        .arg("serve")
        .arg("--config")
        .arg(&path)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::null())
        .stderr(log)
        .spawn()
        .unwrap()
}

/// Sample `j` of block `k` of sensor `i`: loud (8 Hz, 0.02 m/s² amplitude) or quiet (1e-6).
fn sample(i: usize, k: u64, j: usize) -> f32 {
    let t = (k as f64 * BLOCK as f64 + j as f64) / FS;
    let phase = t + i as f64 * (2.0 * HALF_S / SENSORS as f64);
    let loud = (phase / HALF_S).floor() as i64 % 2 == 0;
    let a = if loud { 0.02 } else { 1e-6 };
    (a * (2.0 * std::f64::consts::PI * 8.0 * t).sin()) as f32
}

fn main() {
    let bench_mode = std::env::args().any(|a| a == "--bench");
    let seconds: f64 = std::env::var("METROVIB_DAEMON_LIVE_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(if bench_mode { 40.0 } else { 8.0 });
    let dir = tempfile::tempdir().unwrap();
    let mut daemon = spawn_daemon(dir.path());
    let pid = daemon.id();
    let rt =
        tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build().unwrap();
    let latencies: Arc<Mutex<Vec<(AlertStatus, f64)>>> = Arc::new(Mutex::new(Vec::new()));
    let measured = rt.block_on(run(seconds, pid, latencies.clone()));
    let _ = nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(pid as i32),
        nix::sys::signal::Signal::SIGTERM,
    );
    let status = daemon.wait().unwrap();
    let log = std::fs::read_to_string(dir.path().join("serve.log")).unwrap_or_default();
    assert!(status.success(), "daemon exit {status}; log:\n{log}");
    let (cpu, wall, rss0, rss1, blocks) = measured;
    let mut lat = latencies.lock().unwrap().clone();
    let raised = lat.iter().filter(|l| l.0 == AlertStatus::Raised).count();
    let cleared = lat.len() - raised;
    let mut ms: Vec<f64> = lat.drain(..).map(|l| l.1).collect();
    ms.sort_by(f64::total_cmp);
    assert!(!ms.is_empty(), "no alerts arrived; log:\n{log}");
    let pct = |p: f64| ms[((ms.len() - 1) as f64 * p) as usize];
    println!(
        "daemon_live: {SENSORS} sensors × 3 axes × {FS} Hz, {BLOCK}-sample blocks, {seconds} s, \
         1 s intervals"
    );
    println!(
        "  blocks published {blocks}; alerts received {} ({raised} raised, {cleared} cleared)",
        ms.len()
    );
    println!(
        "  daemon CPU {cpu:.2} s over {wall:.2} s = {:.1} % of one core; RSS {rss0:.0} → {rss1:.0} MB",
        100.0 * cpu / wall
    );
    println!(
        "  alert latency (interval end → zenoh sink → here) p50 {:.1} ms, p99 {:.1} ms, max {:.1} ms",
        pct(0.5),
        pct(0.99),
        pct(1.0)
    );
    assert!(pct(0.0) > -5.0, "an alert before its interval ended: clocks or stamps are wrong");
    assert!(cpu / wall < 1.0, "the daemon needs more than one core");
    if bench_mode {
        assert!(raised > 0 && cleared > 0);
    }
}

/// Publishes for `seconds`, collecting alert latencies; returns (daemon CPU s, window s, RSS at
/// the start and end of the window, blocks published).
async fn run(
    seconds: f64,
    pid: u32,
    latencies: Arc<Mutex<Vec<(AlertStatus, f64)>>>,
) -> (f64, f64, f64, f64, u64) {
    let mut c = zenoh::Config::default();
    c.insert_json5("mode", "\"peer\"").unwrap();
    c.insert_json5("connect/endpoints", &format!("[\"tcp/127.0.0.1:{PORT}\"]")).unwrap();
    c.insert_json5("scouting/multicast/enabled", "false").unwrap();
    let s = zenoh::open(c).await.unwrap();
    let lat = latencies.clone();
    let _sub = s
        .declare_subscriber(format!("vib/{SITE}/alerts"))
        .callback(move |sample| {
            let arrival = now_ns();
            let Ok(n) = serde_json::from_slice::<Notification>(&sample.payload().to_bytes()) else {
                return;
            };
            let reference = match n.status {
                AlertStatus::Raised => n.starts_at_ns,
                AlertStatus::Cleared => n.ends_at_ns.unwrap_or(n.starts_at_ns),
            };
            if n.severity != metrovib::alert::Severity::Health {
                lat.lock().unwrap().push((n.status, (arrival - reference) as f64 * 1e-6));
            }
        })
        .await
        .unwrap();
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
        assert!(t0.elapsed() < Duration::from_secs(30), "the daemon never subscribed");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let total = ((seconds + WARMUP_S) * FS / BLOCK as f64).round() as u64;
    let warm = (WARMUP_S * FS / BLOCK as f64).round() as u64;
    let period = Duration::from_secs_f64(BLOCK as f64 / FS);
    let mut tick = tokio::time::interval(period);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Burst);
    let mut window: Option<(Instant, f64, f64)> = None;
    for k in 0..total {
        tick.tick().await;
        if k == warm {
            latencies.lock().unwrap().clear();
            window = Some((Instant::now(), cpu_s(&pid.to_string()), rss_mb(pid)));
        }
        let t_first = now_ns() - ((BLOCK - 1) as f64 / FS * 1e9) as i64;
        for (i, p) in pubs.iter().enumerate() {
            let z: Vec<f32> = (0..BLOCK).map(|j| sample(i, k, j)).collect();
            let b = SampleBlock {
                sensor_id: format!("{SITE}/s{i:02}"),
                channel: String::new(),
                t0: TimestampNs(t_first),
                sample_rate_hz: FS,
                first_sample_index: k * BLOCK as u64,
                x: z.iter().map(|v| v * 0.3).collect(),
                y: z.iter().map(|v| v * 0.5).collect(),
                z,
                flags: 0,
            };
            p.put(AccelBlock::from_sample_block(&b, "f").encode().unwrap()).await.unwrap();
        }
    }
    let (w0, c0, r0) = window.expect("window started");
    let wall = w0.elapsed().as_secs_f64();
    let cpu = cpu_s(&pid.to_string()) - c0;
    let r1 = rss_mb(pid);
    // let the last intervals' alerts arrive
    tokio::time::sleep(Duration::from_millis(1500)).await;
    drop(pubs);
    let _ = tokio::time::timeout(Duration::from_secs(5), s.close()).await;
    (cpu, wall, r0, r1, total * SENSORS as u64)
}
