//! The reduced passage solver (`PassageSolver::Reduced`: one β sweep per excitation line serves
//! Eq. 14 and the support forces) against the reference (`PassageSolver::Full`: a cell solve at
//! every ᾱ quadrature node and per (ω_k, line)) on the default site, CFST and ordinary track,
//! 4–80 Hz, static axle loads included: the same supports and grid, wheel forces, support
//! spectra and band levels within the tolerances the README quotes. Plus the refusals.

use metrovib::config::Site;
use metrovib::dsp::octave::Band;
use metrovib::model::passage::{
    simulate, Passage, PassageOptions, PassageSolver, ReducedOptions, TrackVariant,
};
use metrovib::model::track::sweep::SweepSettings;
use std::path::Path;

fn site() -> Site {
    Site::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3").as_path())
        .expect("default site loads")
}

/// Largest |reduced − reference| over the bands, dB, with its band (Hz).
fn worst(a: &[(Band, f64)], b: &[(Band, f64)]) -> (f64, f64) {
    a.iter().zip(b).map(|((band, x), (_, y))| (x - y, band.nominal_hz)).fold((0.0, 0.0), |m, d| {
        if d.0.abs() > m.0.abs() {
            d
        } else {
            m
        }
    })
}

/// Relative L2 difference of all support spectra over the bins in [lo, hi] Hz.
fn spectral_error(r: &Passage, f: &Passage, lo: f64, hi: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (sr, sf) in r.support.spectra.iter().zip(&f.support.spectra) {
        for ((x, y), w) in sr.iter().zip(sf).zip(&f.support.omega) {
            let hz = w / (2.0 * std::f64::consts::PI);
            if (lo..=hi).contains(&hz) {
                num += (x - y).norm_sqr();
                den += y.norm_sqr();
            }
        }
    }
    (num / den).sqrt()
}

/// Measured (dev profile, 2-core VM, 2026-12-24): CFST wheel forces 3.2e-3, total-force bands
/// 0.029 dB, support bands 0.012 dB, spectra 4.8e-3; ordinary 5.5e-4, 0.002 dB, 0.001 dB,
/// 3.7e-5. The reduced passage took 0.9 s against 9.2 s. With the slab modes cut at 200 Hz
/// (`mode_cutoff_hz: Some(200.0)`, half the time again) CFST was 0.035 / 0.054 dB and 3.7e-2:
/// not the default.
#[test]
fn reduced_passage_matches_the_reference() {
    let site = site();
    let base = PassageOptions {
        band_lo_hz: 4.0,
        band_hi_hz: 80.0,
        lines_per_band: 1,
        ..Default::default()
    };
    let red = PassageOptions {
        solver: PassageSolver::Reduced(ReducedOptions::default()),
        ..base.clone()
    };
    for variant in [TrackVariant::Fst("cfst"), TrackVariant::Ordinary] {
        let t0 = std::time::Instant::now();
        let r = simulate(site.model().unwrap(), variant, &red).expect("reduced passage");
        let t_red = t0.elapsed();
        let f = simulate(site.model().unwrap(), variant, &base).expect("reference passage");
        let t_full = t0.elapsed() - t_red;
        assert_eq!(r.support.points, f.support.points);
        assert_eq!(r.support.omega, f.support.omega);
        assert_eq!(r.wheel_forces.omega_f, f.wheel_forces.omega_f);
        assert_eq!(r.natural_frequency_hz, f.natural_frequency_hz);
        let mut wf = 0.0f64;
        for (a, b) in r.wheel_forces.forces.iter().zip(&f.wheel_forces.forces) {
            let n: f64 = a.iter().zip(b).map(|(x, y)| (x - y).norm_sqr()).sum();
            let d: f64 = b.iter().map(|y| y.norm_sqr()).sum();
            wf = wf.max((n / d).sqrt());
        }
        let tot = worst(&r.total_force_bands, &f.total_force_bands);
        let sup = worst(&r.support_force_bands, &f.support_force_bands);
        let spec = spectral_error(&r, &f, 3.5, 90.0);
        // The static line: the 1–3 Hz bins carry the moving axle loads.
        let stat = spectral_error(&r, &f, 0.05, 1.0);
        eprintln!(
            "{}: reduced {:.1} s, reference {:.1} s; wheel forces {wf:.2e}; total-force bands \
             {:.3} dB at {} Hz; support bands {:.3} dB at {} Hz; spectra {spec:.2e}; \
             below 1 Hz {stat:.2e}",
            variant.name(),
            t_red.as_secs_f64(),
            t_full.as_secs_f64(),
            tot.0,
            tot.1,
            sup.0,
            sup.1
        );
        assert!(wf < 1e-2, "{}: wheel forces {wf:.2e}", variant.name());
        assert!(tot.0.abs() < 0.05, "{}: total force {tot:?}", variant.name());
        assert!(sup.0.abs() < 0.1, "{}: support bands {sup:?}", variant.name());
        assert!(spec < 2e-2, "{}: spectra {spec:.2e}", variant.name());
        assert!(stat < 2e-2, "{}: static line {stat:.2e}", variant.name());
    }
}

#[test]
fn reduced_passage_refuses_an_uncovered_sweep_or_mode_cut() {
    let site = site();
    let with = |r: ReducedOptions| PassageOptions {
        band_lo_hz: 8.0,
        band_hi_hz: 10.0,
        lines_per_band: 1,
        window_half_length_m: 10.0,
        solver: PassageSolver::Reduced(r),
        ..Default::default()
    };
    let narrow = ReducedOptions {
        sweep: Some(SweepSettings { cell_limit: 1.0, ..Default::default() }),
        ..Default::default()
    };
    let e = simulate(site.model().unwrap(), TrackVariant::Fst("cfst"), &with(narrow)).unwrap_err();
    assert!(e.to_string().contains("reduced.sweep.cell_limit"), "{e}");
    let low = ReducedOptions { mode_cutoff_hz: Some(12.0), ..Default::default() };
    let e = simulate(site.model().unwrap(), TrackVariant::Fst("cfst"), &with(low)).unwrap_err();
    assert!(e.to_string().contains("reduced.mode_cutoff_hz"), "{e}");
}
