//! Random-number plumbing of the simulator: one user seed → independent, reproducible ChaCha8
//! streams per purpose (timetable, each receiver's and axis's ambient segments), and standard
//! normal samples. Deterministic across platforms (ChaCha8 and Box–Muller in f64).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// SplitMix64 finaliser: a bijective 64-bit mix, used to derive seeds that differ in every bit
/// from nearby inputs (the passage model uses `seed + band` internally, so passage seeds must
/// not be consecutive integers).
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seed derived from the user seed and a purpose tag and index.
pub fn derive_seed(seed: u64, tag: u64, index: u64) -> u64 {
    mix64(mix64(seed ^ mix64(tag)) ^ index)
}

/// The ChaCha8 stream for (seed, tag, index).
pub fn stream(seed: u64, tag: u64, index: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(derive_seed(seed, tag, index))
}

/// Purpose tags (arbitrary distinct constants).
pub const TAG_TIMETABLE: u64 = 0x7469_6d65;
pub const TAG_PASSAGE_SEED: u64 = 0x7365_6564;
pub const TAG_AMBIENT: u64 = 0x616d_6269;

/// A pair of independent standard normal samples (Box–Muller).
pub fn normal_pair(rng: &mut impl Rng) -> (f64, f64) {
    // u1 in (0, 1]: 1 − [0, 1) keeps ln finite.
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (2.0 * PI * u2).sin_cos();
    (r * c, r * s)
}

/// One standard normal sample.
pub fn normal(rng: &mut impl Rng) -> f64 {
    normal_pair(rng).0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_moments_and_reproducibility() {
        let mut r = stream(1, 2, 3);
        let n = 200_000;
        let mut s1 = 0.0;
        let mut s2 = 0.0;
        for _ in 0..n / 2 {
            let (a, b) = normal_pair(&mut r);
            s1 += a + b;
            s2 += a * a + b * b;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
        let a: Vec<f64> = (0..5).map(|_| normal(&mut stream(7, 1, 0))).collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        assert_ne!(derive_seed(7, 1, 0), derive_seed(7, 1, 1));
        assert_ne!(derive_seed(7, 1, 0), derive_seed(8, 1, 0));
    }
}
