//! What the benches share: the signal length rule and the seeded test signal (criterion
//! benches), wall-clock stamps and process CPU time from `/proc` (the live-load harnesses),
//! and bench mode against test mode: `cargo bench` passes `--bench` to a criterion binary;
//! under `cargo test --all-targets` it runs without it, once and unoptimised, so the model
//! benches there use reduced cases that check the code path without measuring anything.
#![allow(dead_code)] // each bench uses a subset
#![allow(clippy::unwrap_used)] // bench helpers: a panic is a failure

use metrovib::model::passage::PassageOptions;
use rand::{Rng, SeedableRng};

/// Signal length in hours: `METROVIB_BENCH_HOURS`, else 1 h under `cargo bench`, 0.05 h in
/// test mode (`cargo test --all-targets` runs each bench once, unoptimised).
pub fn hours() -> f64 {
    if let Some(h) = std::env::var("METROVIB_BENCH_HOURS").ok().and_then(|s| s.parse().ok()) {
        return h;
    }
    if std::env::args().any(|a| a == "--bench") {
        1.0
    } else {
        0.05
    }
}

/// Standard normal f32 samples (Box–Muller on a seeded ChaCha8; no extra dependency).
pub fn normal(r: &mut impl Rng, n: usize) -> Vec<f32> {
    let mut out = Vec::with_capacity(n + 1);
    while out.len() < n {
        let u1: f64 = 1.0 - r.gen::<f64>();
        let u2: f64 = r.gen();
        let rad = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        out.push((rad * c) as f32);
        out.push((rad * s) as f32);
    }
    out.truncate(n);
    out
}

/// Three independent axes of `n` samples, seed 42.
pub fn signal(n: usize) -> [Vec<f32>; 3] {
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(42);
    [normal(&mut r, n), normal(&mut r, n), normal(&mut r, n)]
}

/// Wall-clock time, ns since the Unix epoch (the publishers' block stamps).
pub fn now_ns() -> i64 {
    let d = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap();
    d.as_nanos() as i64
}

/// Clock ticks per second of `/proc/<pid>/stat` times.
pub fn clk_tck() -> f64 {
    std::process::Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(100.0)
}

/// utime + stime of process `pid` ("self" for this one), s: every thread included.
pub fn cpu_s(pid: &str) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / clk_tck()
}

/// True under `cargo bench`.
pub fn bench_mode() -> bool {
    std::env::args().any(|a| a == "--bench")
}

/// The passage of a bench: `full` under `cargo bench`; in test mode the 8–12.5 Hz bands, one
/// line per band and a ±10 m window.
pub fn passage_options(full: PassageOptions) -> PassageOptions {
    if bench_mode() {
        full
    } else {
        PassageOptions {
            band_lo_hz: 8.0,
            band_hi_hz: 12.5,
            window_half_length_m: 10.0,
            lines_per_band: 1,
            ..PassageOptions::default()
        }
    }
}
