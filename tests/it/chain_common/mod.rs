//! What the full-chain comparison tests share (`tests/it/model_chain.rs`, 1–50 Hz with the
//! reference solver; `tests/it/model_chain_100hz.rs`, 1–100 Hz with the reduced one): the
//! per-band levels of a scenario and the printed ordinary / CFST / SFST table.

use metrovib::model::chain::ScenarioPrediction;

/// (nominal Hz, receiver level dB re 1e-6 m/s², total support force dB re 1 N) per band.
pub fn levels(s: &ScenarioPrediction) -> Vec<(f64, f64, f64)> {
    s.receivers[0]
        .bands
        .iter()
        .zip(&s.total_force_bands)
        .map(|(b, (_, f))| (b.nominal_hz, b.accel_db, *f))
        .collect()
}

/// Prints the levels and the receiver / source insertion losses of CFST and SFST against
/// ordinary track, band by band.
pub fn print_comparison(o: &[(f64, f64, f64)], c: &[(f64, f64, f64)], s: &[(f64, f64, f64)]) {
    eprintln!("band  ord  cfst  sfst  | IL_rx cfst  IL_src cfst | IL_rx sfst  IL_src sfst");
    for i in 0..o.len() {
        eprintln!(
            "{:>5} {:6.1} {:6.1} {:6.1} | {:6.1} {:6.1} | {:6.1} {:6.1}",
            o[i].0,
            o[i].1,
            c[i].1,
            s[i].1,
            o[i].1 - c[i].1,
            o[i].2 - c[i].2,
            o[i].1 - s[i].1,
            o[i].2 - s[i].2
        );
    }
}
