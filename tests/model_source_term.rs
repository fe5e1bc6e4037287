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
    let st = source_term(&site.model, variant, &base).expect("source term");
    assert_eq!(st.bands.len(), 3);
    assert!(st.transfer_db.iter().all(|t| t.is_finite()));

    let k = site.model.irregularity.k * 4.0;
    let scaled = PassageOptions { fra_k: Some(k), include_static_loads: false, ..base.clone() };
    let irr: Vec<f64> =
        irregularity_levels(&site.model, &scaled).expect("irr").iter().map(|x| x.1).collect();
    for (a, b) in irr.iter().zip(&st.irregularity_db) {
        assert!((a - b - 6.0206).abs() < 1e-3, "irregularity level step {}", a - b);
    }
    let predicted = st.force_levels_db(&irr).expect("levels");
    let full = simulate(&site.model, variant, &scaled).expect("passage");
    for ((b, got), want) in full.total_force_bands.iter().zip(&predicted) {
        assert!(
            (got - want).abs() < 0.01,
            "{} Hz: passage {got:.3} dB, source term {want:.3} dB",
            b.nominal_hz
        );
    }
    assert!(st.force_levels_db(&irr[..2]).is_err());
}
