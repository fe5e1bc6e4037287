//! The paper's comparison (§4.1, Fig. 10) over its whole 1–100 Hz range, from the committed
//! 1–100 Hz transfer cache, with the passages of `predict ground`'s default (reduced) track
//! solver: the 63–100 Hz bands, where the paper reports "up to 40 dB" of reduction, and a golden
//! pin of the CFST receiver levels at 36 m over all 21 bands. The 1–50 Hz comparison with the
//! reference solver and its golden values are in `tests/it/model_chain.rs`.

use metrovib::app::transfer_cache;
use metrovib::config::Site;
use metrovib::model::chain::table::input_hash;
use metrovib::model::chain::{predict_passage, ScenarioPrediction, TableSpec, TransferTable};
use metrovib::model::passage::{PassageOptions, PassageSolver, ReducedOptions, TrackVariant};
use std::path::PathBuf;

use crate::chain_common;
use chain_common::{levels, print_comparison};

/// The committed cache's band range.
const CACHE_HI_HZ: f64 = 100.0;

fn committed() -> (Site, TransferTable) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3");
    let site = Site::load(&dir).expect("default site");
    let spec = TableSpec::new(1.0, CACHE_HI_HZ);
    let t = transfer_cache::load(&dir, &site, &spec).unwrap_or_else(|e| {
        panic!("{e:#}\n(the site or the builder changed: rebuild the cache with `metrovib transfer build --band-hi {CACHE_HI_HZ}` and re-pin the golden values)")
    });
    assert_eq!(
        t.input_hash(),
        input_hash(site.model().unwrap(), &spec).expect("hash"),
        "rebuild the cache"
    );
    (site, t)
}

fn scenario(site: &Site, t: &TransferTable, v: TrackVariant) -> ScenarioPrediction {
    scenario_on(site.model().unwrap(), t, v)
}

fn scenario_on(
    model: &metrovib::model::site::ModelSite,
    t: &TransferTable,
    v: TrackVariant,
) -> ScenarioPrediction {
    let o = PassageOptions {
        band_hi_hz: CACHE_HI_HZ,
        lines_per_band: 1,
        solver: PassageSolver::Reduced(ReducedOptions::default()),
        ..Default::default()
    };
    let ri = t.receiver_index(36.0).expect("36 m");
    predict_passage(model, t, v, 0, &o, &[ri]).expect("prediction")
}

#[test]
fn full_chain_to_100_hz_reduces_most_in_the_top_bands() {
    let (site, t) = committed();
    let o = levels(&scenario(&site, &t, TrackVariant::Ordinary));
    let cfst = scenario(&site, &t, TrackVariant::Fst("cfst"));
    let c = levels(&cfst);
    let s = levels(&scenario(&site, &t, TrackVariant::Fst("sfst")));
    assert_eq!(o.len(), 21);
    print_comparison(&o, &c, &s);
    let got: Vec<f64> = c.iter().map(|b| (b.1 * 100.0).round() / 100.0).collect();
    eprintln!("golden cfst 36 m, 1–100 Hz: {got:?}");
    for (i, (g, w)) in c.iter().map(|b| b.1).zip(GOLDEN_CFST_36M_100).enumerate() {
        assert!((g - w).abs() < 0.05, "band {i}: {g} vs golden {w}");
    }
    // The top bands: a large reduction at the receiver that follows the source's (the ground
    // transfer is nearly the same for both tracks), larger at its peak than at 50 Hz.
    let il = |f: &[(f64, f64, f64)], i: usize| o[i].1 - f[i].1;
    let top: Vec<usize> = (0..o.len()).filter(|&i| o[i].0 >= 63.0).collect();
    assert_eq!(top.len(), 3);
    for &i in &top {
        let (rx, src) = (il(&c, i), o[i].2 - c[i].2);
        assert!(rx > 20.0, "{} Hz: CFST receiver IL {rx}", o[i].0);
        assert!((rx - src).abs() < 3.0, "{} Hz: receiver IL {rx} vs source {src}", o[i].0);
        assert!(il(&s, i) > 20.0, "{} Hz: SFST receiver IL {}", o[i].0, il(&s, i));
    }
    let max_il = top.iter().map(|&i| il(&c, i)).fold(f64::NEG_INFINITY, f64::max);
    let il50 = il(&c, o.iter().position(|b| b.0 == 50.0).expect("50 Hz"));
    eprintln!("CFST IL: 50 Hz {il50:.1} dB, largest at 63–100 Hz {max_il:.1} dB");
    assert!(max_il > il50, "the reduction should grow above 50 Hz: {max_il} vs {il50}");
    // Why not the paper's 40 dB: the isolators' viscous damping (Table 3, 0.03 MN·s/m per
    // isolator) carries the force above k/(2πc) = 37 Hz, so the transmissibility falls at
    // 20 dB/decade instead of 40. Without it the top-band IL rises towards 40 dB (and the
    // resonance is undamped: far more than the paper's ≈ 8 dB of amplification at 10 Hz).
    let mut undamped = site.model().unwrap().clone();
    for f in undamped.fst.iter_mut().filter(|f| f.id == "cfst") {
        f.isolator_damping_n_s_m = 1.0;
    }
    let u = levels(&scenario_on(&undamped, &t, TrackVariant::Fst("cfst")));
    let ten = o.iter().position(|b| b.0 == 10.0).expect("10 Hz");
    eprintln!(
        "CFST without isolator damping: IL 63/80/100 Hz {:.1}/{:.1}/{:.1} dB (with: \
         {:.1}/{:.1}/{:.1}); 10 Hz amplification {:.1} dB (with: {:.1})",
        il(&u, top[0]),
        il(&u, top[1]),
        il(&u, top[2]),
        il(&c, top[0]),
        il(&c, top[1]),
        il(&c, top[2]),
        -il(&u, ten),
        -il(&c, ten)
    );
    for &i in &top {
        assert!(il(&u, i) > il(&c, i) + 3.0, "{} Hz: undamped IL {}", o[i].0, il(&u, i));
    }
    assert!(-il(&u, ten) > -il(&c, ten) + 10.0, "the undamped resonance should be far higher");
}

/// Pinned from the committed 1–100 Hz cache, reduced solver, default seed, one line per band
/// (dB re 1e-6 m/s², record mean square over 32 s).
const GOLDEN_CFST_36M_100: [f64; 21] = [
    6.1, 6.47, 11.36, 5.74, 15.92, 14.2, 10.16, 22.07, 28.08, 32.14, 33.24, 27.78, 21.57, 25.76,
    19.26, 16.06, 25.02, 24.2, 26.72, 20.29, 8.0,
];
