//! Per-thread caches of FFT plans and of frequency-weighting tables, so that repeated
//! analyses of the same lengths (the daemon's 1 s segments, event windows rounded to the same
//! transform length) do not recompute twiddles and weighting responses each time.
//!
//! A cache only changes speed, never a result: a plan is a pure function of its length and a
//! table of (weighting, length, rate). Each cache holds at most [`MAX_ENTRIES`] entries and is
//! emptied when full (the working set of a site is a handful of lengths), so memory is bounded;
//! long one-off f32 transforms (event windows) are not cached at all.

use super::weighting::Weighting;
use num_complex::Complex64;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};
use std::cell::RefCell;
use std::collections::BTreeMap;
use std::sync::Arc;

/// Entries per cache before it is emptied.
pub const MAX_ENTRIES: usize = 16;

type Table = Arc<Vec<Complex64>>;

thread_local! {
    static F32: RefCell<RealFftPlanner<f32>> = RefCell::new(RealFftPlanner::new());
    static F64: RefCell<RealFftPlanner<f64>> = RefCell::new(RealFftPlanner::new());
    static COUNT32: RefCell<usize> = const { RefCell::new(0) };
    static COUNT64: RefCell<usize> = const { RefCell::new(0) };
    static TABLES: RefCell<BTreeMap<(u8, usize, u64), Table>> = const { RefCell::new(BTreeMap::new()) };
}

fn bump(count: &'static std::thread::LocalKey<RefCell<usize>>) -> bool {
    count.with(|c| {
        let mut c = c.borrow_mut();
        *c += 1;
        if *c > MAX_ENTRIES * 4 {
            *c = 0;
            true
        } else {
            false
        }
    })
}

/// Longest transform kept in the f32 plan cache. The lengths that repeat are the analysis
/// windows (1–8 s); an event window has its own length every time, and caching those plans
/// (≈ 1 MB each with Bluestein) only filled memory.
pub const MAX_CACHED_F32: usize = 8192;

/// Forward real FFT of length `n`, f32 (cached up to [`MAX_CACHED_F32`]).
pub fn forward_f32(n: usize) -> Arc<dyn RealToComplex<f32>> {
    if n > MAX_CACHED_F32 {
        return RealFftPlanner::new().plan_fft_forward(n);
    }
    if bump(&COUNT32) {
        F32.with(|p| *p.borrow_mut() = RealFftPlanner::new());
    }
    F32.with(|p| p.borrow_mut().plan_fft_forward(n))
}

/// Forward and inverse real FFTs of length `n`, f64.
pub fn pair_f64(n: usize) -> (Arc<dyn RealToComplex<f64>>, Arc<dyn ComplexToReal<f64>>) {
    if bump(&COUNT64) {
        F64.with(|p| *p.borrow_mut() = RealFftPlanner::new());
    }
    F64.with(|p| {
        let mut p = p.borrow_mut();
        (p.plan_fft_forward(n), p.plan_fft_inverse(n))
    })
}

/// H(k·fs/m) of `weighting` for k = 0..=m/2 (zero where the weighting is undefined).
pub fn weighting_table(weighting: Weighting, m: usize, fs: f64) -> Table {
    let key = (weighting as u8, m, fs.to_bits());
    if let Some(t) = TABLES.with(|t| t.borrow().get(&key).cloned()) {
        return t;
    }
    let df = fs / m as f64;
    let table: Table = Arc::new(
        (0..=m / 2).map(|k| weighting.response(k as f64 * df).unwrap_or_default()).collect(),
    );
    TABLES.with(|t| {
        let mut t = t.borrow_mut();
        if t.len() >= MAX_ENTRIES {
            t.clear();
        }
        t.insert(key, table.clone());
    });
    table
}
