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
    let loads = load_points(&site, &spec).expect("loads");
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
        hash: input_hash(&site, &spec).expect("hash"),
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
    assert_eq!(rebuilt.input_hash(), input_hash(&site2, &cheap).unwrap());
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
    let a = build_table(&site, &base, &none).expect("base table");
    let b = build_table(&site, &fine, &none).expect("fine table");
    let o = PassageOptions {
        band_lo_hz: 10.0,
        band_hi_hz: 10.0,
        lines_per_band: 1,
        ..Default::default()
    };
    let p = simulate(&site.model, TrackVariant::Fst("cfst"), &o).expect("passage");
    let la = predict_with_passage(&a, &p, 0, &[0]).expect("a").receivers[0].bands[0].accel_db;
    let lb = predict_with_passage(&b, &p, 0, &[0]).expect("b").receivers[0].bands[0].accel_db;
    eprintln!(
        "10 Hz band at 36 m: {la:.2} dB ({} pairs) vs {lb:.2} dB ({} pairs, Δk/2, 1.5 k_max, 2 levels)",
        a.n_pairs(),
        b.n_pairs()
    );
    assert!((la - lb).abs() < 0.5, "{la} vs {lb}");
}
