//! What the criterion benches share: the signal length rule and the seeded test signal.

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
