//! Throughput of the Welch 1/3-octave hot path (issue "Performance"; figures in the README).
//!
//! `welch_third_octave/{8s,16s}`: Hann FFT (realfft) plus fractional bin→band sums of a seeded
//! random triaxial 1024 Hz signal (one hour by default), 50 % overlap, bands n = 0..=24
//! (1–250 Hz), one [`WelchBandAnalyzer`] over the three axes on one core.
//! `welch_third_octave_2threads/16s`: the same through `dsp::parallel::TriaxialParallel`.
//! Throughput is in samples (3 axes × n), so criterion prints elements/s; the numpy peer on the
//! same signal is `python3 tests/bench/numpy_welch.py`.
//!
//! Run: `cargo bench --bench dsp`. Under `cargo test --all-targets` (no `--bench` argument)
//! each bench runs once on a 3-minute signal so the unoptimised test build stays fast;
//! `METROVIB_BENCH_HOURS` overrides the length in both modes.

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode, Throughput};
mod common;

use common::{hours, signal};
use metrovib::dsp::octave::bands;
use metrovib::dsp::parallel::TriaxialParallel;
use metrovib::dsp::WelchBandAnalyzer;
use std::hint::black_box;
use std::time::Duration;

const FS: f64 = 1024.0;

fn welch(c: &mut Criterion) {
    let n = (hours() * 3600.0 * FS) as usize;
    let x = signal(n);
    let axes = [&x[0][..], &x[1][..], &x[2][..]];
    let bl = bands(0, 24);
    assert_eq!(bl.len(), 25);

    let mut g = c.benchmark_group("welch_third_octave");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .throughput(Throughput::Elements(3 * n as u64));
    for window_s in [8.0, 16.0] {
        let mut an = WelchBandAnalyzer::new(FS, window_s, 0.5, &bl).expect("analyser");
        let (mut a, mut v) = (vec![0.0; bl.len()], vec![0.0; bl.len()]);
        g.bench_function(format!("{window_s}s"), |b| {
            b.iter(|| {
                let mut segs = 0;
                for ax in axes {
                    segs += an
                        .record_mean_square_into(black_box(ax), &mut a, &mut v)
                        .expect("analysis");
                    black_box(&a);
                }
                segs
            })
        });
    }
    g.finish();

    let mut g = c.benchmark_group("welch_third_octave_2threads");
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .throughput(Throughput::Elements(3 * n as u64));
    for window_s in [8.0, 16.0] {
        let mut par = TriaxialParallel::new(FS, window_s, 0.5, &bl, 2).expect("analyser");
        g.bench_function(format!("{window_s}s"), |b| {
            b.iter(|| par.analyze(black_box(axes)).expect("analysis"))
        });
    }
    g.finish();
}

criterion_group!(benches, welch);
criterion_main!(benches);
