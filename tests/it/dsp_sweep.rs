//! Sweeps sample rate, window length, overlap and method through `dsp::analyze_axis`
//! (style rule 12, "one tester for all paths"): two tones at the exact centres of the 16 Hz and
//! 50 Hz bands must read their RMS in every configuration, and the `resolved`/`method` flags must
//! follow the documented rules.

use metrovib::dsp::bandmap::MIN_BINS_RESOLVED;
use metrovib::dsp::{analyze_axis, AnalysisConfig, BandMethod, MethodChoice};
use std::f64::consts::PI;

const SECS: f64 = 40.0;

fn signal(fs: f64) -> Vec<f32> {
    let (f12, f17) = (10f64.powf(1.2), 10f64.powf(1.7));
    (0..(SECS * fs) as usize)
        .map(|i| {
            let t = i as f64 / fs;
            ((2.0 * PI * f12 * t).sin() + 0.1 * (2.0 * PI * f17 * t).sin() + 0.3) as f32
        })
        .collect()
}

fn level(a: f64) -> f64 {
    20.0 * (a / 1e-6).log10()
}

fn check(fs: f64, x: &[f32], cfg: &AnalysisConfig) {
    let a = analyze_axis(x, fs, cfg).expect("analysis of a finite record");
    let s = &a.spectrum;
    let ctx = format!("fs={fs} window={} overlap={} {:?}", cfg.window_s, cfg.overlap, cfg.method);
    assert!(s.bands.iter().all(|b| b.upper_hz < fs / 2.0), "{ctx}: band above Nyquist");
    for (n, want) in [(12, 116.990), (17, 96.990)] {
        let i = s.bands.iter().position(|b| b.n == n).expect("band below Nyquist at every fs");
        let got = level(s.accel_rms[i]);
        assert!((got - want).abs() < 0.2, "{ctx}: n={n} reads {got:.3} dB, want {want}");
        assert!(s.resolved[i], "{ctx}: n={n} unresolved");
    }
    let df = fs / a.nfft as f64;
    for (i, b) in s.bands.iter().enumerate() {
        match cfg.method {
            MethodChoice::Fft => {
                assert_eq!(s.method[i], BandMethod::Fft);
                assert_eq!(
                    s.resolved[i],
                    b.width_hz() >= MIN_BINS_RESOLVED * df,
                    "{ctx} n={}",
                    b.n
                );
            }
            MethodChoice::FilterBank => assert_eq!(s.method[i], BandMethod::FilterBank),
            MethodChoice::Hybrid { .. } => {
                let fft_ok = b.width_hz() >= MIN_BINS_RESOLVED * df;
                let want = if fft_ok { BandMethod::Fft } else { BandMethod::FilterBank };
                assert_eq!(s.method[i], want, "{ctx} n={}", b.n);
            }
        }
    }
    // a 0.3 m/s² offset is removed before the overall figures
    assert!((a.overall.mean - 0.3).abs() < 1e-3, "{ctx}: mean {}", a.overall.mean);
    let want_rms = (0.5f64 + 0.005).sqrt();
    assert!((a.overall.accel_rms / want_rms - 1.0).abs() < 1e-3, "{ctx}");
}

#[test]
fn sweep_rate_window_overlap_method() {
    for fs in [256.0, 512.0, 1024.0, 2048.0] {
        let x = signal(fs);
        check(fs, &x, &AnalysisConfig { method: MethodChoice::FilterBank, ..Default::default() });
        for window_s in [2.0, 4.0, 8.0, 16.0] {
            for overlap in [0.0, 0.5, 0.75] {
                for method in [MethodChoice::Fft, MethodChoice::Hybrid { split_n: None }] {
                    let cfg = AnalysisConfig { window_s, overlap, method, ..Default::default() };
                    check(fs, &x, &cfg);
                }
            }
        }
    }
}
