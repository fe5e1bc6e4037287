//! The coupled passage (train + irregularity + track) on the default site: physical checks
//! that can fail (the FST natural frequencies, the CFST amplification near 10 Hz and its shift
//! down with the SFST), and a golden test pinning the predictions for the default seed.
//!
//! Reduced settings keep it fast: the 8–12.5 Hz bands, one excitation line per band, a ±10 m
//! support window.

use metrovib::config::Site;
use metrovib::model::passage::{simulate, Passage, PassageOptions, TrackVariant};
use std::path::Path;

fn run(v: TrackVariant) -> Passage {
    let site = Site::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3").as_path(),
    )
    .expect("default site loads");
    let o = PassageOptions {
        band_lo_hz: 8.0,
        band_hi_hz: 12.5,
        lines_per_band: 1,
        window_half_length_m: 10.0,
        ..Default::default()
    };
    simulate(site.model().unwrap(), v, &o).expect("passage")
}

fn level(p: &Passage, nominal: f64) -> f64 {
    p.total_force_bands.iter().find(|(b, _)| b.nominal_hz == nominal).expect("band").1
}

#[test]
fn passages_show_the_fst_resonance_its_shift_and_pin_the_prediction() {
    let ord = run(TrackVariant::Ordinary);
    let cfst = run(TrackVariant::Fst("cfst"));
    let sfst = run(TrackVariant::Fst("sfst"));

    // Natural frequencies: within 2 % of the slab-on-springs estimates (track-model §8).
    assert_eq!(ord.natural_frequency_hz, None);
    let f_c = cfst.natural_frequency_hz.expect("cfst f0");
    let f_s = sfst.natural_frequency_hz.expect("sfst f0");
    assert!((f_c / 9.85 - 1.0).abs() < 0.02, "cfst f0 {f_c}");
    assert!((f_s / 7.57 - 1.0).abs() < 0.02, "sfst f0 {f_s}");

    // The CFST amplifies the force on the base at its natural frequency (10 Hz band) against
    // ordinary track — the paper's motivating problem — by several dB.
    let il_c10 = level(&ord, 10.0) - level(&cfst, 10.0);
    assert!(il_c10 < -3.0, "CFST insertion loss at 10 Hz {il_c10}");
    // The SFST moves the resonance down: at 10 and 12.5 Hz it transmits less than the CFST.
    for f in [10.0, 12.5] {
        assert!(
            level(&sfst, f) < level(&cfst, f) - 3.0,
            "{f} Hz: sfst {} cfst {}",
            level(&sfst, f),
            level(&cfst, f)
        );
    }

    // Forces are finite, and the 48 wheels all carry a dynamic force on every line.
    for p in [&ord, &cfst, &sfst] {
        assert_eq!(p.wheels.len(), 48);
        for f in &p.wheel_forces.forces {
            assert!(f.iter().all(|z| z.norm().is_finite() && z.norm() > 0.0));
        }
        assert!(p.support.histories.iter().flatten().all(|x| x.is_finite()));
    }

    // Golden values (dB re 1 N, total force in the window) for the default site and seed,
    // recorded 2026-12-13; a change means the model changed: review it, then update.
    let golden: [(&Passage, [f64; 3]); 3] = [
        (&ord, [49.042346146, 54.570863332, 54.052737396]),
        (&cfst, [57.573404896, 62.534770913, 54.092934993]),
        (&sfst, [54.479476166, 54.339728380, 48.494636902]),
    ];
    for (p, want) in golden {
        for ((b, got), w) in p.total_force_bands.iter().zip(want) {
            assert!(
                (got - w).abs() < 1e-6,
                "{} {} Hz: {got:.9} vs golden {w:.9}",
                p.variant.name(),
                b.nominal_hz
            );
        }
    }
}
