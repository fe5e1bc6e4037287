//! The full chain (`model::chain`, `app::transfer_cache`): the k_y → Δy synthesis against the
//! closed-form 3D full-space solution, the exact consistency of the coupling sum, convergence
//! of the receiver band level in Δk_y and k_max on the real ground model, the cache's
//! stale/corrupt handling, bad input, and (from the committed cache) a golden test and the
//! paper's full-chain physics statements.

use metrovib::app::transfer_cache;
use metrovib::config::Site;
use metrovib::model::chain::build::adaptive_samples;
use metrovib::model::chain::grid::SiteScales;
use metrovib::model::chain::synth::{synthesize, taper_knee, taper_start};
use metrovib::model::chain::table::{input_hash, load_points};
use metrovib::model::chain::{
    build_table, receiver_spectra, BandBlock, ChainError, FrequencyBlock, GridRules, TableSpec,
    TransferTable,
};
use metrovib::model::ground::analytic::fullspace_green;
use metrovib::model::ground::Medium;
use metrovib::model::track::{RailSide, SupportForces, SupportPoint};
use metrovib::model::C64;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use crate::chain_common;
use chain_common::{levels, print_comparison};

fn site_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("calibration/tianjin-line3")
}

fn site() -> Site {
    Site::load(&site_dir()).unwrap_or_else(|e| panic!("{e}"))
}

fn medium() -> Medium {
    let (cs, nu, rho) = (200.0, 0.3, 2000.0);
    Medium {
        youngs_modulus_pa: 2.0 * rho * cs * cs * (1.0 + nu),
        poisson_ratio: nu,
        density_kg_m3: rho,
        damping_ratio: 0.03,
    }
}

/// Stokes' 3D full-space Green's tensor (e^{+iωt}): G_ij = (1/ρω²)[k_s²g_s δ_ij +
/// ∂_i∂_j(g_s − g_p)], g = e^{−ikR}/(4πR), complex k from the hysteretic moduli.
fn stokes(m: &Medium, omega: f64, x: [f64; 3], i: usize, j: usize) -> C64 {
    let eta = C64::new(1.0, 2.0 * m.damping_ratio);
    let ks = omega / (m.mu_pa() * eta / m.density_kg_m3).sqrt();
    let kp = omega / ((m.lambda_pa() + 2.0 * m.mu_pa()) * eta / m.density_kg_m3).sqrt();
    let r = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    let h = |k: C64| {
        let e = (C64::new(0.0, -1.0) * k * r).exp() / (4.0 * PI);
        let ikr = C64::new(0.0, 1.0) * k * r;
        let h0 = e / r;
        let h1 = -e * (ikr + 1.0) / (r * r);
        let h2 = e * (-(k * k) * r * r + 2.0 * ikr + 2.0) / (r * r * r);
        (h0, h1, h2)
    };
    let (s0, s1, s2) = h(ks);
    let (_, p1, p2) = h(kp);
    let (f1, f2) = (s1 - p1, s2 - p2);
    let d = if i == j { 1.0 } else { 0.0 };
    let dd = f2 * (x[i] * x[j] / (r * r)) + f1 * (d / r - x[i] * x[j] / (r * r * r));
    (ks * ks * s0 * d + dd) / (m.density_kg_m3 * omega * omega)
}

/// The synthesis from analytic 2.5D samples, on the builder's grid rule and adaptive
/// refinement, reproduces the 3D point-load response (z load; components z, x even and y odd)
/// over the ±50 m window.
#[test]
fn synthesis_reproduces_the_3d_fullspace_point_load() {
    let m = medium();
    let rules = GridRules::default();
    for (f_hz, dx, dz) in [(20.0, 10.0, 15.0_f64), (5.0, 30.0, 19.0)] {
        let omega = 2.0 * PI * f_hz;
        let r0: f64 = (dx * dx + dz * dz).sqrt();
        let scales = SiteScales {
            cs_source_m_s: m.cs_m_s(),
            zeta_source: m.damping_ratio,
            crossing_m: r0,
            r0_m: r0,
            cr_top_m_s: 0.93 * m.cs_m_s(),
        };
        let g = rules.ky_grid(&scales, omega);
        let mut solve = |_: usize, pts: &[(usize, f64)]| {
            Ok(pts
                .iter()
                .map(|&(_, k)| {
                    let t = fullspace_green(&m, omega, k, dx, dz);
                    vec![[t[0][2], t[1][2], t[2][2]]]
                })
                .collect())
        };
        let (ks, vals) = adaptive_samples(&[g], rules.refine_tol, rules.refine_levels, &mut solve)
            .expect("samples")
            .remove(0);
        let k0 = taper_start(g.k_max, rules.taper_fraction, taper_knee(&ks, &vals, 1));
        let n = 2 * g.n_coarse;
        let mut worst = [0.0f64; 3];
        let mut scale = [0.0f64; 3];
        for dy in [0.0, 5.0, 12.0, 25.0, 40.0, 50.0] {
            for (c, odd) in [(0usize, false), (1, true), (2, false)] {
                let series: Vec<C64> = vals.iter().map(|t| t[c]).collect();
                let h = synthesize(&ks, &series, k0, g.k_max, dy, odd);
                let want = stokes(&m, omega, [dx, dy, dz], c, 2);
                worst[c] = worst[c].max((h - want).norm());
                scale[c] = scale[c].max(want.norm());
            }
        }
        let rel: Vec<f64> = (0..3).map(|c| worst[c] / scale[c]).collect();
        eprintln!(
            "{f_hz} Hz, r = {r0:.1} m: {} k_y samples (k_max {:.3}, base Δk {:.4}, taper from {k0:.3}); max error x/y/z = {:.2e} / {:.2e} / {:.2e} of max |G|",
            ks.len(),
            g.k_max,
            g.k_max / n as f64,
            rel[0],
            rel[1],
            rel[2]
        );
        for (c, e) in rel.iter().enumerate() {
            assert!(*e < 0.03, "{f_hz} Hz component {c}: error {e}");
        }
    }
}

fn toy_table() -> TransferTable {
    let m = medium();
    let spec = TableSpec { receivers_x_m: vec![20.0, 36.0], ..TableSpec::new(10.0, 10.0) };
    let spec = TableSpec { n_omega: 1, ..spec };
    let site = site();
    let loads = load_points(site.model().unwrap(), &spec).expect("loads");
    let omega = 2.0 * PI * 10.0;
    let ks: Vec<f64> = (0..=40).map(|j| 0.02 * j as f64).collect();
    let mut g = Vec::new();
    for &k in &ks {
        for l in &loads {
            for &x in &spec.receivers_x_m {
                let t = fullspace_green(&m, omega, k, x - l.x_m, l.z_m);
                g.push([t[0][2], t[1][2], t[2][2]]);
            }
        }
    }
    TransferTable {
        hash: input_hash(site.model().unwrap(), &spec).expect("hash"),
        tube_x_m: vec![-6.0, 6.0],
        loads,
        bands: vec![BandBlock {
            band_n: 10,
            mesh_f_max_hz: 14.0,
            n_dofs: 0,
            freqs: vec![FrequencyBlock { omega, k_max: 0.8, k_y: ks, g }],
        }],
        spec,
    }
}

fn one_support(x_m: f64, y_m: f64, amp: C64) -> SupportForces {
    let df = 1.0 / 32.0;
    let n = 2 * 640;
    let omega: Vec<f64> = (0..=n / 2).map(|k| 2.0 * PI * df * k as f64).collect();
    SupportForces {
        spectra: vec![vec![amp; omega.len()]],
        omega,
        points: vec![SupportPoint { cell: 0, index: 0, side: RailSide::Left, x_m, y_m }],
        dt_s: 1.0 / (n as f64 * df),
        histories: vec![],
    }
}

/// A single stationary support force reproduces H(Δy) exactly (and only inside the band),
/// and two supports superpose.
#[test]
fn single_support_force_reproduces_the_synthesised_transfer() {
    let t = toy_table();
    let f = &t.bands[0].freqs[0];
    let (nl, nr) = (t.loads.len(), 2);
    // Tube 0 = near side = section tube 1 (x = +6); the support at +1.0 m lateral.
    let l = t.loads.iter().position(|l| l.tube == 1 && (l.offset_m - 1.0).abs() < 1e-9).unwrap();
    let y_p = 7.3;
    let series = |c: usize, r: usize| -> Vec<C64> {
        (0..f.k_y.len()).map(|j| f.g[(j * nl + l) * nr + r][c]).collect()
    };
    let s = one_support(1.0, y_p, C64::new(1.0, 0.0));
    let out = receiver_spectra(&t, &s, 0, &[1]).expect("spectra");
    let k0 = taper_start(f.k_max, t.spec.rules.taper_fraction, taper_knee(&f.k_y, &f.g, nl * nr));
    let hz = synthesize(&f.k_y, &series(2, 1), k0, f.k_max, -y_p, false);
    let hx = synthesize(&f.k_y, &series(0, 1), k0, f.k_max, -y_p, false);
    let band = metrovib::dsp::octave::Band::new(10);
    let mut inside = 0;
    for (k, w) in s.omega.iter().enumerate() {
        let fk = w / (2.0 * PI);
        if fk > band.lower_hz && fk <= band.upper_hz {
            inside += 1;
            assert!((out[0].up[k] + hz).norm() <= 1e-12 * hz.norm(), "bin {k}");
            assert!((out[0].x[k] - hx).norm() <= 1e-12 * hx.norm(), "bin {k}");
        } else {
            assert_eq!(out[0].up[k], C64::new(0.0, 0.0), "bin {k} outside the band");
        }
    }
    assert!(inside > 50);
    // Superposition: a second support with another amplitude adds its own H·F.
    let mut two = one_support(1.0, y_p, C64::new(1.0, 0.0));
    two.points.push(SupportPoint {
        cell: 1,
        index: 0,
        side: RailSide::Right,
        x_m: -1.0,
        y_m: -3.0,
    });
    two.spectra.push(vec![C64::new(0.0, 2.0); two.omega.len()]);
    let l2 = t.loads.iter().position(|l| l.tube == 1 && (l.offset_m + 1.0).abs() < 1e-9).unwrap();
    let s2: Vec<C64> = (0..f.k_y.len()).map(|j| f.g[(j * nl + l2) * nr + 1][2]).collect();
    let hz2 = synthesize(&f.k_y, &s2, k0, f.k_max, 3.0, false);
    let out2 = receiver_spectra(&t, &two, 0, &[1]).expect("spectra");
    let k = (10.0 * 32.0) as usize;
    let want = -(hz + hz2 * C64::new(0.0, 2.0));
    assert!((out2[0].up[k] - want).norm() <= 1e-12 * want.norm());
}

#[test]
fn bad_input_is_refused() {
    let t = toy_table();
    let s = one_support(1.0, 0.0, C64::new(1.0, 0.0));
    match receiver_spectra(&t, &s, 0, &[2]) {
        Err(ChainError::UnknownReceiver { index: 2, n: 2, .. }) => {}
        other => panic!("expected UnknownReceiver, got {other:?}"),
    }
    let s = one_support(0.3, 0.0, C64::new(1.0, 0.0));
    match receiver_spectra(&t, &s, 0, &[0]) {
        Err(e @ ChainError::NoLoadPoint { .. }) => eprintln!("{e}"),
        other => panic!("expected NoLoadPoint, got {other:?}"),
    }
    assert!(matches!(receiver_spectra(&t, &s, 2, &[0]), Err(ChainError::BadSpec { .. })));
    let bad = TableSpec { n_omega: 0, ..TableSpec::new(1.0, 2.0) };
    assert!(bad.validate().is_err());
    assert!(TableSpec::new(1.0, 3.0).validate().is_err(), "3 Hz is not a nominal band");
}

/// A tiny cache in a temporary copy of the site: loads when current; stale after a soil
/// change, truncated and corrupt files are refused by `load` (with the reason) and rebuilt by
/// `load_or_build`.
#[test]
fn cache_is_versioned_and_never_used_when_stale_or_corrupt() {
    let dir = tempfile::tempdir().expect("tmp");
    let toml = std::fs::read_to_string(site_dir().join("site.toml")).expect("site.toml");
    std::fs::write(dir.path().join("site.toml"), &toml).expect("write");
    let site = Site::load(dir.path()).expect("site");
    let t = toy_table();
    let spec = t.spec.clone();
    let path = transfer_cache::cache_path(dir.path(), &spec);
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    let bytes = transfer_cache::encode(&t);
    std::fs::write(&path, &bytes).unwrap();
    let back = transfer_cache::load(dir.path(), &site, &spec).expect("current cache loads");
    assert_eq!(back.bands[0].freqs[0].k_y, t.bands[0].freqs[0].k_y);
    let (a, b) = (back.bands[0].freqs[0].g[17][2], t.bands[0].freqs[0].g[17][2]);
    assert!((a - b).norm() <= 1e-6 * b.norm(), "f32 storage: {a} vs {b}");

    let expect_err = |why: &str| {
        let e = transfer_cache::load(dir.path(), &Site::load(dir.path()).unwrap(), &spec)
            .expect_err("must refuse");
        let msg = format!("{e:#}");
        assert!(msg.contains(why) && msg.contains("rebuild"), "{msg}");
    };
    std::fs::write(&path, &bytes[..bytes.len() - 10]).unwrap();
    expect_err("truncated");
    let mut flipped = bytes.clone();
    let i = flipped.len() - 100;
    flipped[i] ^= 0x55;
    std::fs::write(&path, &flipped).unwrap();
    expect_err("CRC");
    std::fs::write(&path, b"hello").unwrap();
    expect_err("truncated");
    std::fs::write(&path, &bytes).unwrap();
    let changed = toml.replacen("density_kg_m3 = 1880.0", "density_kg_m3 = 1890.0", 1);
    assert_ne!(changed, toml);
    std::fs::write(dir.path().join("site.toml"), &changed).unwrap();
    expect_err("stale");

    // load_or_build rebuilds (a cheap spec: one band, one frequency, short alias distance).
    let mut cheap = TableSpec { n_omega: 1, receivers_x_m: vec![36.0], ..TableSpec::new(1.0, 1.0) };
    cheap.rules.max_alias_distance_m = 150.0;
    cheap.rules.refine_levels = 0;
    let p2 = transfer_cache::cache_path(dir.path(), &cheap);
    std::fs::write(&p2, b"garbage that is not a cache").unwrap();
    let site2 = Site::load(dir.path()).unwrap();
    let rebuilt =
        transfer_cache::load_or_build(dir.path(), &site2, &cheap, false).expect("rebuilt");
    assert_eq!(rebuilt.input_hash(), input_hash(site2.model().unwrap(), &cheap).unwrap());
    let again = transfer_cache::load(dir.path(), &site2, &cheap).expect("now current");
    assert_eq!(again.n_pairs(), rebuilt.n_pairs());
    assert!(p2.with_extension("json").exists(), "build stats sidecar");
}

/// Refining Δk_y (×½) and k_max (×1.5) with one more bisection level changes the 36 m band
/// level of a real passage by < 0.5 dB (10 Hz band, FE ground model of the default site).
#[test]
fn receiver_level_converges_in_dk_and_kmax() {
    use metrovib::model::chain::predict_with_passage;
    use metrovib::model::passage::{simulate, PassageOptions, TrackVariant};
    let site = site();
    let base = TableSpec { n_omega: 1, receivers_x_m: vec![36.0], ..TableSpec::new(10.0, 10.0) };
    let mut fine = base.clone();
    fine.rules.dk_factor = 0.5;
    fine.rules.kmax_factor = 1.5;
    fine.rules.refine_levels = 2;
    let none = |_: &metrovib::model::chain::BuildProgress| {};
    let a = build_table(site.model().unwrap(), &base, &none).expect("base table");
    let b = build_table(site.model().unwrap(), &fine, &none).expect("fine table");
    let o = PassageOptions {
        band_lo_hz: 10.0,
        band_hi_hz: 10.0,
        lines_per_band: 1,
        ..Default::default()
    };
    let p = simulate(site.model().unwrap(), TrackVariant::Fst("cfst"), &o).expect("passage");
    let la = predict_with_passage(&a, &p, 0, &[0]).expect("a").receivers[0].bands[0].accel_db;
    let lb = predict_with_passage(&b, &p, 0, &[0]).expect("b").receivers[0].bands[0].accel_db;
    eprintln!(
        "10 Hz band at 36 m: {la:.2} dB ({} pairs) vs {lb:.2} dB ({} pairs, Δk/2, 1.5 k_max, 2 levels)",
        a.n_pairs(),
        b.n_pairs()
    );
    assert!((la - lb).abs() < 0.5, "{la} vs {lb}");
}

/// The committed cache's band range (`calibration/tianjin-line3/transfer/`).
const CACHE_HI_HZ: f64 = 50.0;

fn committed() -> (Site, TransferTable) {
    let site = site();
    let spec = TableSpec::new(1.0, CACHE_HI_HZ);
    let t = transfer_cache::load(&site_dir(), &site, &spec).unwrap_or_else(|e| {
        panic!("{e:#}\n(the site or the builder changed: rebuild the cache with `metrovib transfer build --band-hi {CACHE_HI_HZ}` and re-pin the golden values)")
    });
    assert_eq!(
        t.input_hash(),
        input_hash(site.model().unwrap(), &spec).expect("hash"),
        "rebuild the cache"
    );
    (site, t)
}

fn scenario(
    site: &Site,
    t: &TransferTable,
    v: metrovib::model::passage::TrackVariant,
) -> metrovib::model::chain::ScenarioPrediction {
    use metrovib::model::passage::PassageOptions;
    let o = PassageOptions { band_hi_hz: CACHE_HI_HZ, lines_per_band: 1, ..Default::default() };
    let ri = t.receiver_index(36.0).expect("36 m");
    metrovib::model::chain::predict_passage(site.model().unwrap(), t, v, 0, &o, &[ri])
        .expect("prediction")
}

/// Golden: the default-site CFST receiver levels at 36 m from the committed cache (default
/// seed, one line per band). A change of the site, the builder or the coupling fails here.
/// Called by the paper-comparison test, which computes the same CFST passage (one passage of
/// test time less than a test of its own).
fn assert_golden_default_site_levels_at_36_m(s: &metrovib::model::chain::ScenarioPrediction) {
    let got: Vec<f64> = s.receivers[0].bands.iter().map(|b| b.accel_db).collect();
    eprintln!(
        "golden cfst 36 m: {:?}",
        got.iter().map(|v| (v * 100.0).round() / 100.0).collect::<Vec<_>>()
    );
    let want = GOLDEN_CFST_36M;
    assert_eq!(got.len(), want.len());
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() < 0.05, "band {i}: {g} vs golden {w}");
    }
}

/// Paper §4.1 (Fig. 10) through the whole chain, and the golden CFST levels: CFST amplifies near its natural frequency,
/// reduces above 20 Hz by about the source insertion loss, and SFST moves the amplification
/// from the 10 Hz to the 8 Hz band.
#[test]
fn full_chain_reproduces_the_paper_comparison() {
    use metrovib::model::passage::TrackVariant;
    let (site, t) = committed();
    let ord = scenario(&site, &t, TrackVariant::Ordinary);
    let cfst = scenario(&site, &t, TrackVariant::Fst("cfst"));
    assert_golden_default_site_levels_at_36_m(&cfst);
    let sfst = scenario(&site, &t, TrackVariant::Fst("sfst"));
    let (o, c, sf) = (levels(&ord), levels(&cfst), levels(&sfst));
    print_comparison(&o, &c, &sf);
    let at = |v: &[(f64, f64, f64)], f: f64| *v.iter().find(|b| b.0 == f).expect("band");
    // Amplification: the band of largest (FST − ordinary) among 5–16 Hz.
    let peak = |v: &[(f64, f64, f64)]| {
        o.iter()
            .zip(v)
            .filter(|(a, _)| a.0 >= 5.0 && a.0 <= 16.0)
            .map(|(a, b)| (a.0, b.1 - a.1))
            .fold((0.0, f64::NEG_INFINITY), |m, x| if x.1 > m.1 { x } else { m })
    };
    let (fc, ac) = peak(&c);
    let (fs, as_) = peak(&sf);
    eprintln!(
        "CFST amplification {ac:.1} dB in the {fc} Hz band; SFST {as_:.1} dB in the {fs} Hz band"
    );
    assert!(ac > 3.0 && (fc == 10.0 || fc == 8.0 || fc == 12.5), "CFST peak {ac} at {fc}");
    assert!(as_ > 3.0 && fs < fc, "SFST peak {as_} at {fs} (CFST at {fc})");
    let c10 = at(&c, 10.0).1 - at(&sf, 10.0).1;
    eprintln!("SFST below CFST at 10 Hz by {c10:.1} dB");
    assert!(c10 > 3.0, "SFST should be lower than CFST at 10 Hz: {c10}");
    // Above 20 Hz: the receiver insertion loss is large and within 2.5 dB of the source's (the
    // two tracks load the invert differently — springs at ±1.0 m every 1.2 m against fasteners
    // at ±0.75 m every 0.6 m — so their ground transfers differ at short wavelengths; measured
    // ≤ 2.1 dB, at 50 Hz).
    for b in o.iter().filter(|b| b.0 >= 25.0) {
        let (rx, src) = (b.1 - at(&c, b.0).1, b.2 - at(&c, b.0).2);
        assert!(rx > 10.0, "{} Hz: receiver IL {rx}", b.0);
        assert!((rx - src).abs() < 2.5, "{} Hz: receiver IL {rx} vs source IL {src}", b.0);
    }
}
/// Pinned from the committed 1–50 Hz cache (dB re 1e-6 m/s², record mean square over 32 s).
const GOLDEN_CFST_36M: [f64; 18] = [
    6.1, 6.47, 11.36, 5.74, 15.92, 14.2, 10.16, 22.07, 28.08, 32.14, 33.24, 27.78, 21.59, 25.77,
    19.25, 16.06, 25.02, 24.2,
];

// ---- The row-pile barrier in the chain (issue 7 item 5, `model::chain::pile_transmission`) ----

use metrovib::model::bandgap::{Elastic, UnitCell};
use metrovib::model::chain::pile_transmission::{
    barrier_factors, rayleigh_energy_below, rayleigh_speed, BarrierSpec, BeyondCone, DepthLeak,
};
use metrovib::model::chain::receiver_spectra_through;

fn no_leak() -> DepthLeak {
    DepthLeak { pile_length_m: 24.0, vs_m_s: 200.0, vp_m_s: 374.2, apply: false }
}

/// Rows of a homogeneous "pile" (the matrix itself) change nothing; factors set by hand scale
/// exactly the crossing waves (receiver 36 m behind a strip at 26–30.5 m) and leave the
/// receiver in front (20 m) bit-identical; the angle table interpolates and clamps as
/// documented; a receiver inside the strip and factors of another table are refused.
#[test]
fn barrier_scales_exactly_the_waves_that_cross_it() {
    let t = toy_table();
    let m = medium();
    let soil = Elastic::from_e_nu(m.youngs_modulus_pa, m.poisson_ratio, m.density_kg_m3);
    let mut spec = BarrierSpec::behind_first_row(26.75, 1.5, 3, 2.0 * m.damping_ratio, no_leak());
    spec.sub_frequencies = 2;
    assert_eq!((spec.x_front_m, spec.x_back_m), (26.0, 30.5));
    let homogeneous = barrier_factors(&t, &UnitCell::homogeneous(1.5, soil), &spec).unwrap();
    let f = &homogeneous.bands[0][0];
    for v in f.vertical.iter().chain([&f.lateral]) {
        assert!((v - 1.0).abs() < 0.01, "homogeneous rows transmit {v}");
    }
    let s = one_support(1.0, 2.0, C64::new(1.0, 0.0));
    let plain = receiver_spectra(&t, &s, 0, &[0, 1]).unwrap();
    let through = receiver_spectra_through(&t, &s, 0, &[0, 1], Some(&homogeneous)).unwrap();
    assert_eq!(plain[0], through[0], "the receiver in front is untouched");
    let k = 10 * 32;
    let db = 20.0 * (through[1].up[k].norm() / plain[1].up[k].norm()).log10();
    assert!(db.abs() < 0.05, "homogeneous barrier changes the 36 m level by {db} dB");

    let mut half = homogeneous.clone();
    half.bands[0][0].vertical = vec![0.5; spec.sin_theta.len()];
    half.bands[0][0].lateral = 0.25;
    let h = receiver_spectra_through(&t, &s, 0, &[0, 1], Some(&half)).unwrap();
    assert_eq!(plain[0], h[0]);
    for k in 0..s.omega.len() {
        assert!((h[1].up[k] - plain[1].up[k] * 0.5).norm() <= 1e-12 * plain[1].up[k].norm());
        assert!((h[1].x[k] - plain[1].x[k] * 0.25).norm() <= 1e-12 * plain[1].x[k].norm());
    }

    // Angle table: sin θ = k_y/k_s; linear between nodes; clamp or transparent beyond 0.95.
    let mut ang = homogeneous.clone();
    ang.bands[0][0].vertical = vec![1.0, 1.0, 1.0, 1.0, 1.0, 0.0];
    let ks = ang.bands[0][0].k_s;
    assert_eq!(ang.vertical(0, 0, 0.0), 1.0);
    assert!((ang.vertical(0, 0, 0.875 * ks) - 0.5).abs() < 1e-12);
    assert_eq!(ang.vertical(0, 0, 1.2 * ks), 0.0);
    ang.spec.beyond_cone = BeyondCone::Transparent;
    assert_eq!(ang.vertical(0, 0, 1.2 * ks), 1.0);

    let mut inside = spec.clone();
    (inside.x_front_m, inside.x_back_m) = (18.0, 22.0);
    let bad = barrier_factors(&t, &UnitCell::homogeneous(1.5, soil), &inside).unwrap();
    match receiver_spectra_through(&t, &s, 0, &[0], Some(&bad)) {
        Err(ChainError::BadSpec { expected, .. }) => {
            assert!(expected.contains("receiver at x = 20 m"), "{expected}")
        }
        other => panic!("expected BadSpec, got {other:?}"),
    }
    let mut other_table = homogeneous.clone();
    other_table.bands.push(Vec::new());
    assert!(matches!(
        receiver_spectra_through(&t, &s, 0, &[1], Some(&other_table)),
        Err(ChainError::BadSpec { field: "barrier factors", .. })
    ));
}

/// The Rayleigh speed against the closed form for ν = 1/4 (ξ² = 2 − 2/√3), and the energy
/// below depth against a quadrature of displacements built independently from the
/// potentials φ = e^{−qz}, ψ = B·e^{−sz} with B from the traction-free surface.
#[test]
fn rayleigh_energy_below_the_tips_matches_quadrature() {
    let vs = 200.0;
    let vp = vs * 3f64.sqrt();
    let c = rayleigh_speed(vs, vp);
    let exact = (2.0 - 2.0 / 3f64.sqrt()).sqrt() * vs;
    assert!((c - exact).abs() < 1e-8, "{c} vs {exact}");
    let f = 8.0;
    let k = 2.0 * PI * f / c;
    let q = k * (1.0 - (c / vp).powi(2)).sqrt();
    let s = k * (1.0 - (c / vs).powi(2)).sqrt();
    // u = ∇φ + ∇×(ψŷ), e^{ikx}: u_x = ikφ − ψ', u_z = φ' + ikψ; σ_xz = 0 at z = 0 gives
    // −2ikq − (k² + s²)·B = 0.
    let b = C64::new(0.0, -2.0 * k * q / (k * k + s * s));
    let energy = |z: f64| {
        let ux = C64::new(0.0, k) * (-q * z).exp() - b * (-s) * (-s * z).exp();
        let uz = -q * (-q * z).exp() + C64::new(0.0, k) * b * (-s * z).exp();
        ux.norm_sqr() + uz.norm_sqr()
    };
    let quad = |from: f64| {
        let (to, n) = (from + 40.0 * c / f, 200_000);
        let h = (to - from) / n as f64;
        (0..=n)
            .map(|i| {
                let w = if i == 0 || i == n { 0.5 } else { 1.0 };
                w * energy(from + i as f64 * h)
            })
            .sum::<f64>()
            * h
    };
    let total = quad(0.0);
    let mut last = 1.0;
    for depth in [0.0, 5.0, 12.0, 24.0, 40.0] {
        let want = quad(depth) / total;
        let got = rayleigh_energy_below(vs, vp, f, depth);
        eprintln!("{depth} m: {got:.6} (quadrature {want:.6})");
        assert!((got - want).abs() < 1e-4 * want.max(1e-3), "{depth} m: {got} vs {want}");
        assert!(got <= last);
        last = got;
    }
}
