//! Every row of reference §3.4 ("weighting values in dB at the 1/3-octave centres",
//! `tests/data/dsp/weighting_table_3_4.csv`, transcribed from the reference without edits)
//! against `dsp::weighting`, ±0.01 dB (the table's rounding is 0.005 dB for the computed columns
//! and whole dB for the GB/JGJ columns, which must match exactly).

use metrovib::dsp::weighting::Z1985Form;
use metrovib::dsp::{Band, Weighting};

fn opt(s: &str) -> Option<f64> {
    if s.is_empty() {
        None
    } else {
        Some(s.parse().expect("numeric table cell"))
    }
}

#[test]
fn reference_table_3_4_all_rows() {
    let path = format!("{}/tests/data/dsp/weighting_table_3_4.csv", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("table file is committed");
    let mut rows = 0;
    let mut worst: f64 = 0.0;
    for line in text.lines().skip(1) {
        let c: Vec<&str> = line.split(',').collect();
        let nominal: f64 = c[0].parse().expect("nominal frequency");
        let band = Band::from_nominal(nominal).expect("nominal label of a band");
        let checks = [
            ("z1985 table", Weighting::Z1985.band_gain_db(&band), opt(c[1])),
            (
                "z1985 asymptote",
                Weighting::band_gain_db_z1985(&band, Z1985Form::Asymptote),
                opt(c[2]),
            ),
            ("wk", Weighting::Wk.band_gain_db(&band), opt(c[3])),
            ("wd", Weighting::Wd.band_gain_db(&band), opt(c[4])),
            ("wm", Weighting::Wm.band_gain_db(&band), opt(c[5])),
            ("jgj170", Weighting::Jgj170.band_gain_db(&band), opt(c[6])),
        ];
        for (what, got, want) in checks {
            match (got, want) {
                (Some(g), Some(w)) => {
                    assert!((g - w).abs() <= 0.01, "{what} at {nominal} Hz: {g:.3} vs {w}");
                    worst = worst.max((g - w).abs());
                }
                (None, None) => {}
                // Wk/Wd/Wm are defined everywhere; the table just stops at 200 Hz
                (Some(_), None) if what.starts_with('w') => {}
                _ => panic!("{what} at {nominal} Hz: defined {got:?} vs table {want:?}"),
            }
        }
        rows += 1;
    }
    assert_eq!(rows, 24);
    eprintln!("reference §3.4: 24 rows, worst |Δ| = {worst:.4} dB");
}
