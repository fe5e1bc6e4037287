//! The band-wise source term: the model is linear in the irregularity amplitude, so force
//! levels from the source term for a 4× irregularity PSD (FRA k × 4, +6.02 dB per band) must
//! equal a full dynamic-only passage with that irregularity, band by band.

use metrovib::config::Site;
use metrovib::model::passage::{simulate, PassageOptions, TrackVariant};
use metrovib::model::source_term::{irregularity_levels, source_term};
use std::path::Path;

#[test]
fn source_term_predicts_a_scaled_irregularity_passage() {
    let site = Site::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3").as_path(),
    )
    .expect("site");
    let base = PassageOptions {
        band_lo_hz: 8.0,
        band_hi_hz: 12.5,
        lines_per_band: 1,
        window_half_length_m: 10.0,
        ..Default::default()
    };
    let variant = TrackVariant::Fst("cfst");
    let st = source_term(site.model().unwrap(), variant, &base).expect("source term");
    assert_eq!(st.bands.len(), 3);
    assert!(st.transfer_db.iter().all(|t| t.is_finite()));

    let k = site.model().unwrap().irregularity.k * 4.0;
    let scaled = PassageOptions { fra_k: Some(k), include_static_loads: false, ..base.clone() };
    let irr: Vec<f64> = irregularity_levels(site.model().unwrap(), &scaled)
        .expect("irr")
        .iter()
        .map(|x| x.1)
        .collect();
    for (a, b) in irr.iter().zip(&st.irregularity_db) {
        assert!((a - b - 6.0206).abs() < 1e-3, "irregularity level step {}", a - b);
    }
    let predicted = st.force_levels_db(&irr).expect("levels");
    let full = simulate(site.model().unwrap(), variant, &scaled).expect("passage");
    for ((b, got), want) in full.total_force_bands.iter().zip(&predicted) {
        assert!(
            (got - want).abs() < 0.01,
            "{} Hz: passage {got:.3} dB, source term {want:.3} dB",
            b.nominal_hz
        );
    }
    assert!(st.force_levels_db(&irr[..2]).is_err());
}

/// The fast source term (`model::source_term_swept`) against the reference (one full
/// dynamic-only passage) on the default site at 15 m/s, CFST and ordinary track, bands 4–80 Hz:
/// within 1 dB per band (measured in release: ≤ 0.44 dB CFST at 25 Hz, ≤ 0.42 dB ordinary at
/// 80 Hz). Slow in the dev profile (the reference is the full model).
#[test]
fn fast_source_term_matches_the_full_passage() {
    use metrovib::model::source_term_swept::{source_term_swept, SweptOptions};
    let site = Site::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3").as_path(),
    )
    .expect("site");
    let opts = PassageOptions {
        speed_m_s: Some(15.0),
        band_lo_hz: 4.0,
        band_hi_hz: 80.0,
        lines_per_band: 1,
        ..Default::default()
    };
    for variant in [TrackVariant::Fst("cfst"), TrackVariant::Ordinary] {
        let fast =
            source_term_swept(site.model().unwrap(), variant, &opts, &SweptOptions::default())
                .expect("fast source term");
        let full =
            source_term(site.model().unwrap(), variant, &opts).expect("reference source term");
        assert_eq!(fast.bands, full.bands);
        assert_eq!(fast.bands.len(), 14);
        let mut worst = (0.0f64, 0.0);
        for ((b, f), r) in fast.bands.iter().zip(&fast.transfer_db).zip(&full.transfer_db) {
            assert!(f.is_finite() && r.is_finite());
            if (f - r).abs() > worst.0.abs() {
                worst = (f - r, b.nominal_hz);
            }
        }
        eprintln!("{}: max |fast − full| = {:.3} dB at {} Hz", variant.name(), worst.0, worst.1);
        assert!(worst.0.abs() <= 1.0, "{}: {:.2} dB at {} Hz", variant.name(), worst.0, worst.1);
    }
}

/// The reduction's own guards: the cell region must cover the support β cut and the slab
/// modes the support-force grid.
#[test]
fn fast_source_term_rejects_an_uncovered_reduction() {
    use metrovib::model::source_term_swept::{source_term_swept, SweptOptions};
    use metrovib::model::track::sweep::SweepSettings;
    let site = Site::load(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3").as_path(),
    )
    .expect("site");
    let opts = PassageOptions::default();
    let narrow = SweptOptions {
        sweep: SweepSettings { cell_limit: 1.0, ..SweepSettings::default() },
        ..SweptOptions::default()
    };
    let e = source_term_swept(site.model().unwrap(), TrackVariant::Fst("cfst"), &opts, &narrow)
        .expect_err("cell region below the β cut");
    assert!(e.to_string().contains("fast.sweep.cell_limit"), "{e}");
    let few = SweptOptions { mode_cutoff_hz: 90.0, ..SweptOptions::default() };
    let e = source_term_swept(site.model().unwrap(), TrackVariant::Fst("cfst"), &opts, &few)
        .expect_err("modes below the grid");
    assert!(e.to_string().contains("fast.mode_cutoff_hz"), "{e}");
}
