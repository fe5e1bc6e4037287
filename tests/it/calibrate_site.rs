//! The calibration tables on the default site: the source term's interpolation in ln(damping)
//! against a direct evaluation (the error the README states), and the path constants c, η0.

use metrovib::app::calibration_model::tables::{path_constants, variant_of};
use metrovib::calibrate::GridTable;
use metrovib::config::Site;
use metrovib::model::passage::PassageOptions;
use metrovib::model::source_term_swept::{source_term_swept, SweptOptions};
use std::path::Path;

fn site() -> Site {
    Site::load(Path::new("calibration/tianjin-line3")).expect("site")
}

#[test]
fn source_term_interpolated_in_ln_damping_matches_a_direct_evaluation() {
    let s = site();
    let variant = variant_of(s.model().unwrap(), "cfst").expect("variant");
    let opts = PassageOptions {
        speed_m_s: Some(15.0),
        band_lo_hz: 4.0,
        band_hi_hz: 20.0,
        lines_per_band: 1,
        include_static_loads: false,
        ..PassageOptions::default()
    };
    let c0 = s.model().unwrap().fst_variant("cfst").expect("cfst").isolator_damping_n_s_m;
    let at = |c: f64| {
        let mut m = s.model().unwrap().clone();
        if let Some(f) = m.fst.iter_mut().find(|f| f.id == "cfst") {
            f.isolator_damping_n_s_m = c;
        }
        source_term_swept(&m, variant, &opts, &SweptOptions::default())
            .expect("source term")
            .transfer_db
    };
    let nodes = [c0, 2.0 * c0];
    let vals: Vec<f64> = nodes.iter().flat_map(|&c| at(c)).collect();
    let nb = vals.len() / 2;
    let table = GridTable::new(
        vec![vec![15.0], nodes.iter().map(|c| c.ln()).collect(), vec![0.0]],
        nb,
        vals,
    )
    .expect("table");
    let mid = c0 * 2f64.sqrt();
    let mut interp = vec![0.0; nb];
    table.eval(&[15.0, mid.ln(), 0.0], &mut interp, None);
    let direct = at(mid);
    let err = interp.iter().zip(&direct).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("T_b interpolation error at c0·√2 (nodes c0, 2c0), CFST 4–20 Hz: max {err:.3} dB; per band {:?}", interp.iter().zip(&direct).map(|(a, b)| format!("{:+.2}", a - b)).collect::<Vec<_>>());
    assert!(err < 1.0, "interpolation error {err:.2} dB");
}

#[test]
fn path_constants_lie_within_the_layers() {
    let s = site();
    let depth = s.model().unwrap().tunnel.axis_depth_m();
    let (c, eta0) = path_constants(s.model().unwrap(), depth);
    let vs: Vec<f64> =
        s.model().unwrap().soil.layers.iter().map(|l| l.material().vs_m_s()).collect();
    let lo = vs.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = vs.iter().cloned().fold(0.0, f64::max);
    assert!(c >= lo - 1e-9 && c <= hi + 1e-9, "c = {c} outside {lo}–{hi}");
    assert!(eta0 > 0.0 && eta0 < 0.5, "η0 = {eta0}");
    eprintln!("axis depth {depth} m: c = {c:.1} m/s, η0 = {eta0:.4}");
}
