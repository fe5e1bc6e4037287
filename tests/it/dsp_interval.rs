//! The daemon's interval analyser against the batch functions it replaces: FFT bands,
//! statistics, VLz, JGJ VLmax and FTA VdB identical to `analyze_axis` / `jgj_vlmax` / `vdb_max`
//! on the same interval; the streaming filter-bank bands against a long batch filter-bank run.
#![allow(clippy::unwrap_used)] // test code: a panic is a test failure

use metrovib::dsp::interval::{IntervalAnalyzer, IntervalOptions};
use metrovib::dsp::running::vdb_max;
use metrovib::dsp::{analyze_axis, jgj_vlmax, AnalysisConfig, BandMethod, MethodChoice};
use std::f64::consts::PI;

fn noise(n: usize, seed: u64) -> Vec<f32> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) as f32
        })
        .collect()
}

/// Vibration-like test signal: gravity, broadband noise and a few tones, at 1024 Hz.
fn signal(secs: f64, seed: u64) -> Vec<f32> {
    let fs = 1024.0;
    let w = noise((secs * fs) as usize, seed);
    w.iter()
        .enumerate()
        .map(|(i, v)| {
            let t = i as f64 / fs;
            let tones = 0.02 * (2.0 * PI * 2.0 * t).sin()
                + 0.01 * (2.0 * PI * 8.0 * t).sin()
                + 0.005 * (2.0 * PI * 63.0 * t).sin();
            (9.81 + 0.01 * f64::from(*v) + tones) as f32
        })
        .collect()
}

fn site_config() -> AnalysisConfig {
    // the default site's [analysis]: 1 s windows, 0.75 overlap, 1–200 Hz, hybrid
    AnalysisConfig { window_s: 1.0, overlap: 0.75, n_lo: 0, n_hi: 23, ..Default::default() }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn fft_bands_statistics_and_maxima_equal_the_batch_functions() {
    let fs = 1024.0;
    for (cfg, secs) in [
        (site_config(), 10.0),
        (site_config(), 7.5),
        (AnalysisConfig { window_s: 2.0, overlap: 0.5, ..site_config() }, 10.0),
        (AnalysisConfig { method: MethodChoice::Fft, ..site_config() }, 10.0),
    ] {
        let x = signal(secs, 11);
        let opts = IntervalOptions { analysis: cfg, jgj_vlmax: true, vdb_max: true };
        let mut ia = IntervalAnalyzer::new(fs, opts).unwrap();
        for c in x.chunks(128) {
            ia.push(c).unwrap();
        }
        assert_eq!(ia.buffered(), x.len());
        let got = ia.close().unwrap();
        assert_eq!(ia.buffered(), 0);
        let batch = analyze_axis(&x, fs, &cfg).unwrap();
        assert_eq!(got.spectrum.bands, batch.spectrum.bands);
        let mut fft_bands = 0;
        for i in 0..got.spectrum.bands.len() {
            if got.spectrum.method[i] == BandMethod::Fft {
                assert_eq!(batch.spectrum.method[i], BandMethod::Fft);
                let (a, b) = (got.spectrum.accel_rms[i], batch.spectrum.accel_rms[i]);
                assert!(rel(a, b) < 1e-9, "band {i}: {a} vs {b}");
                let (a, b) = (got.spectrum.velocity_rms[i], batch.spectrum.velocity_rms[i]);
                assert!(rel(a, b) < 1e-9, "band {i} velocity: {a} vs {b}");
                assert_eq!(got.spectrum.resolved[i], batch.spectrum.resolved[i]);
                fft_bands += 1;
            } else {
                assert_eq!(batch.spectrum.method[i], BandMethod::FilterBank, "band {i}");
            }
        }
        assert!(fft_bands >= 8, "{fft_bands}");
        assert!(rel(got.stats.rms, batch.overall.accel_rms) < 1e-12);
        assert!(rel(got.stats.peak, batch.overall.peak) < 1e-12);
        let vlz = batch.overall.vlz_db.unwrap().value;
        assert!((got.vlz_db.unwrap() - vlz).abs() < 1e-6, "{:?} vs {vlz}", got.vlz_db);
        let jgj = jgj_vlmax(&x, fs, 1.0, 0.25).unwrap().level.value;
        assert!((got.jgj_vlmax_db.unwrap() - jgj).abs() < 1e-6, "{:?} vs {jgj}", got.jgj_vlmax_db);
        let vdb = vdb_max(&x, fs, 1.0, 0.25).unwrap().value;
        assert!((got.vdb_max.unwrap() - vdb).abs() < 1e-6, "{:?} vs {vdb}", got.vdb_max);
    }
}

#[test]
fn streaming_bank_bands_match_a_long_batch_run_and_resolve_after_start_up() {
    let fs = 1024.0;
    let cfg = site_config();
    let x = signal(120.0, 5);
    let opts = IntervalOptions { analysis: cfg, jgj_vlmax: false, vdb_max: false };
    let mut ia = IntervalAnalyzer::new(fs, opts).unwrap();
    let mut intervals = Vec::new();
    for iv in x.chunks(10 * 1024) {
        for c in iv.chunks(128) {
            ia.push(c).unwrap();
        }
        intervals.push(ia.close().unwrap());
    }
    // the 1 Hz band needs ≈ 20 s of start-up: flagged in the first interval, resolved later
    let bank_idx: Vec<usize> = (0..intervals[0].spectrum.bands.len())
        .filter(|&i| intervals[0].spectrum.method[i] == BandMethod::FilterBank)
        .collect();
    assert!(bank_idx.contains(&0), "1 Hz band is a bank band");
    assert!(!intervals[0].spectrum.resolved[0]);
    for iv in &intervals[3..] {
        for &i in &bank_idx {
            assert!(iv.spectrum.resolved[i], "band {i}");
        }
    }
    // energy average of the resolved intervals vs the batch bank on the whole record
    let cfg_bank = AnalysisConfig { method: MethodChoice::FilterBank, ..cfg };
    let batch = analyze_axis(&x, fs, &cfg_bank).unwrap();
    for &i in &bank_idx {
        let ms: f64 = intervals[3..].iter().map(|iv| iv.spectrum.accel_rms[i].powi(2)).sum::<f64>()
            / (intervals.len() - 3) as f64;
        let db = 10.0 * (ms / batch.spectrum.accel_rms[i].powi(2)).log10();
        assert!(db.abs() < 0.5, "band {i}: {db:+.3} dB against the batch bank");
    }
    // the 2 Hz and 8 Hz tones: RMS 0.02/√2 and 0.01/√2 in their bands (noise adds < 0.1 dB)
    for (n, amp) in [(3, 0.02), (9, 0.01)] {
        let i = intervals[5].spectrum.bands.iter().position(|b| b.n == n).unwrap();
        let db = 20.0 * (intervals[5].spectrum.accel_rms[i] / (amp / 2f64.sqrt())).log10();
        assert!(db.abs() < 0.2, "band n={n}: {db:+.3} dB");
    }
}

#[test]
fn restart_and_bad_input() {
    let fs = 1024.0;
    let opts = IntervalOptions { analysis: site_config(), jgj_vlmax: false, vdb_max: false };
    let mut ia = IntervalAnalyzer::new(fs, opts).unwrap();
    let x = signal(12.0, 2);
    ia.push(&x[..5000]).unwrap();
    assert!(ia.push(&[1.0, f32::NAN]).is_err());
    assert_eq!(ia.buffered(), 5000, "a rejected block adds nothing");
    ia.restart();
    assert_eq!(ia.buffered(), 0);
    ia.push(&x[..1]).unwrap();
    assert!(ia.close().is_err(), "one sample is too short");
    let bad = AnalysisConfig { window_s: -1.0, ..site_config() };
    let opts = IntervalOptions { analysis: bad, jgj_vlmax: false, vdb_max: false };
    assert!(IntervalAnalyzer::new(fs, opts).is_err());
}
