//! Validation of `model::track` against independent computations (track-model §11): analytical
//! kernels, direct numerical integrals, a finite Green's-matrix solve, Leissa's plate values and
//! exact identities (impulse balance, Floquet mapping, real-signal symmetry, supercell).

use faer::linalg::solvers::{PartialPivLu, Solve};
use faer::Mat;
use metrovib::model::site::track::{FstVariant, Track};
use metrovib::model::track::moving::{moving_harmonic, BetaQuadrature};
use metrovib::model::track::plate::free_square_plate_lambdas;
use metrovib::model::track::quad::{composite, composite_breaks};
use metrovib::model::track::rail::{kelvin_receptance, Rail};
use metrovib::model::track::*;
use metrovib::model::C64;
use std::f64::consts::PI;

fn track() -> Track {
    Track {
        rail_mass_kg_m: 60.64,
        rail_bending_stiffness_n_m2: 6.625e6,
        rail_loss_factor: 0.01,
        fastener_stiffness_n_m: 65e6,
        fastener_damping_n_s_m: 3e4,
        fastener_spacing_m: 0.6,
        rail_gauge_m: 1.435,
        contact_half_spacing_m: 0.7465,
        ordinary_track_spring_stiffness_n_m: 1e12,
    }
}

fn fst(id: &str) -> FstVariant {
    let (h, k, c) = if id == "cfst" { (0.4, 6.9e6, 3e4) } else { (0.54, 5.5e6, 5e4) };
    FstVariant {
        id: id.into(),
        name: id.into(),
        slab_thickness_m: h,
        slab_length_m: 25.0,
        slab_width_m: 3.0,
        slab_density_kg_m3: 2500.0,
        slab_youngs_modulus_pa: 3.1e10,
        slab_poisson_ratio: 0.2,
        slab_loss_factor: 0.05,
        isolator_stiffness_n_m: k,
        isolator_damping_n_s_m: c,
        isolator_spacing_m: 1.2,
        isolator_lateral_offset_m: 1.0,
        stated_natural_frequency_hz: None,
    }
}

fn rel(a: C64, b: C64) -> f64 {
    (a - b).norm() / b.norm()
}

fn rail() -> Rail {
    Rail { ei: 6.625e6, mass: 60.64, eta: 0.01 }
}

/// Smaller slab basis for the slower FST tests.
fn small_slab(mut p: TrackParams, cutoff: f64) -> TrackParams {
    if let Support::FloatingSlab(s) = &mut p.support {
        s.ritz_along = 16;
        s.ritz_across = 4;
        s.mode_cutoff_hz = cutoff;
    }
    p
}

#[test]
fn kelvin_closed_form_vs_wavenumber_integral() {
    let r = rail();
    let (k, c) = (65e6 / 0.6, 3e4 / 0.6);
    let (xs, ws) = composite(-80.0, 80.0, 4000, 8);
    for f in [5.0, 100.0, 212.0, 600.0] {
        let om = 2.0 * PI * f;
        let ei = r.ei_star(om);
        for x in [0.0, 0.5] {
            let closed = kelvin_receptance(&r, k, c, om, x);
            let mut num = C64::new(0.0, 0.0);
            for (xi, w) in xs.iter().zip(&ws) {
                num += C64::new((xi * x).cos() * w, 0.0)
                    / (ei * xi.powi(4) + C64::new(k - r.mass * om * om, om * c));
            }
            // free-beam tail beyond |ξ| = 80
            num += if x == 0.0 {
                C64::new(2.0 / (3.0 * 80f64.powi(3)), 0.0) / ei
            } else {
                C64::new(-2.0 * (80.0 * x).sin() / (x * 80f64.powi(4)), 0.0) / ei
            };
            num /= 2.0 * PI;
            let e = rel(closed, num);
            println!("Kelvin f={f} x={x}: closed {closed:.6e} numeric {num:.6e} rel {e:.2e}");
            assert!(e < 1e-6, "f={f} x={x} rel {e}");
        }
    }
    // static limit β/(2k)
    let a0 = kelvin_receptance(&r, k, c, 0.0, 0.0);
    let b = (k / (4.0 * r.ei)).powf(0.25);
    assert!((a0.re - b / (2.0 * k)).abs() < 1e-12 * a0.re);
}

/// Heckl's finite Green's-matrix solve over N supports (track-model §3.4 a).
fn heckl(r: &Rail, kp: C64, om: f64, x_f: f64, n: i64) -> C64 {
    let xs: Vec<f64> = (-n..=n).map(|j| j as f64 * 0.6).collect();
    let m = xs.len();
    let g = |x: f64| r.free_green(x, om).expect("ω ≠ 0");
    let a = Mat::<C64>::from_fn(m, m, |i, j| {
        let d = if i == j { C64::new(1.0, 0.0) } else { C64::new(0.0, 0.0) };
        d + kp * g(xs[i] - xs[j])
    });
    let rhs = Mat::<C64>::from_fn(m, 1, |i, _| g(xs[i] - x_f));
    let lu = PartialPivLu::new(a.as_ref());
    let u = lu.solve(&rhs);
    let mut s = g(0.0);
    for j in 0..m {
        s -= kp * g(x_f - xs[j]) * u[(j, 0)];
    }
    s
}

#[test]
fn discrete_pads_green_matrix_vs_floquet_integral() {
    let model = TrackModel::new(TrackParams::rigid_base(&track())).expect("model");
    let r = rail();
    for f in [50.0, 150.0, 300.0] {
        let om = 2.0 * PI * f;
        let kp = C64::new(65e6, om * 3e4);
        for x_f in [0.0, 0.3] {
            let a = heckl(&r, kp, om, x_f, 200);
            let b = model.rail_receptance_at(om, x_f, 64, 16).expect("floquet");
            let e = rel(b, a);
            println!("pads f={f} x_F={x_f}: Heckl {a:.6e} Floquet {b:.6e} rel {e:.2e}");
            assert!(e < 1e-5, "f={f} x_F={x_f}: rel {e}");
        }
    }
    // pinned–pinned: midspan receptance much larger than over a pad
    let fpp = PI / (2.0 * 0.36) * (6.625e6f64 / 60.64).sqrt();
    let om = 2.0 * PI * fpp;
    let over = model.rail_receptance_at(om, 0.0, 64, 16).expect("pad");
    let mid = model.rail_receptance_at(om, 0.3, 64, 16).expect("mid");
    println!("pinned-pinned {fpp:.1} Hz: |α_pad| {:.3e} |α_mid| {:.3e}", over.norm(), mid.norm());
    assert!(mid.norm() > 3.0 * over.norm());
}

#[test]
fn moving_load_on_continuous_foundation_vs_numerical_integral() {
    // closely spaced pads (5 cm) represent the continuous Kelvin foundation k = k_p/L, c = c_p/L
    let mut t = track();
    let l = 0.05;
    t.fastener_stiffness_n_m = 65e6 / 0.6 * l;
    t.fastener_damping_n_s_m = 3e4 / 0.6 * l;
    t.fastener_spacing_m = l;
    let q = BetaQuadrature {
        inner_limit: 30.0,
        inner_panel: 0.1,
        outer_limit: 300.0,
        outer_panel: 1.0,
        order: 8,
    };
    let model = TrackModel::new(TrackParams::rigid_base(&t)).expect("model").with_quadrature(q);
    let r = rail();
    let (k, c) = (65e6 / 0.6, 3e4 / 0.6);
    let (big_w, v) = (2.0 * PI * 30.0, 40.0);
    let offs = [0.0, 1.5, -1.5];
    let mr = model.moving_receptance(big_w, v, &offs).expect("moving");
    let mut br: Vec<f64> = (0..=6000).map(|i| -300.0 + 0.1 * i as f64).collect();
    br.push(-big_w / v);
    br.sort_by(|a, b| a.partial_cmp(b).expect("finite"));
    let (xs, ws) = composite_breaks(&br, 8);
    for (i, s) in offs.iter().enumerate() {
        let mut num = C64::new(0.0, 0.0);
        for (xi, w) in xs.iter().zip(&ws) {
            let om = big_w + xi * v;
            let d = r.ei_star(om) * xi.powi(4) + C64::new(k - r.mass * om * om, om * c);
            num += C64::new(0.0, -xi * s).exp() * *w / d;
        }
        num /= 2.0 * PI;
        let e = rel(mr.same_rail[i], num);
        println!(
            "moving continuous s={s}: model {:.6e} integral {num:.6e} rel {e:.2e}",
            mr.same_rail[i]
        );
        assert!(e < 1e-3, "s={s}: rel {e}");
    }
    // Doppler asymmetry, present in both
    let asym = rel(mr.same_rail[1], mr.same_rail[2]);
    println!("asymmetry |ᾱ(1.5) − ᾱ(−1.5)|/|ᾱ(−1.5)| = {asym:.3e}");
    assert!(asym > 1e-2);
}

#[test]
fn zero_speed_limit_is_bay_averaged_stationary_receptance() {
    let model = TrackModel::new(TrackParams::rigid_base(&track())).expect("model");
    for f in [40.0, 120.0] {
        let om = 2.0 * PI * f;
        let mr = model.moving_receptance(om, 0.01, &[0.0]).expect("moving");
        let (xs, ws) = composite(0.0, 0.6, 1, 12);
        let mut avg = C64::new(0.0, 0.0);
        for (x, w) in xs.iter().zip(&ws) {
            avg += model.rail_receptance_at(om, *x, 32, 16).expect("stat") * *w;
        }
        avg /= 0.6;
        let e = rel(mr.same_rail[0], avg);
        println!("v→0 f={f}: ᾱ {:.7e} bay-average {avg:.7e} rel {e:.2e}", mr.same_rail[0]);
        assert!(e < 1e-5, "f={f} rel {e}");
    }
}

#[test]
fn impulse_balance_pads_and_springs() {
    let rigid = TrackModel::new(TrackParams::rigid_base(&track())).expect("rigid");
    let r = rigid.cell_response(0.0, 0.0).expect("static");
    assert!(rel(r.fastener_loaded[0], C64::new(0.6, 0.0)) < 1e-10, "{:?}", r.fastener_loaded);
    let cf = TrackModel::new(small_slab(TrackParams::floating_slab(&track(), &fst("cfst")), 150.0))
        .expect("cfst");
    let r = cf.cell_response(0.0, 0.0).expect("static");
    let total: C64 = r.spring_loaded.iter().chain(&r.spring_other).sum();
    println!("Σ spring forces at ω = β = 0: {total} (L_s = {})", cf.cell().period);
    assert!(rel(total, C64::new(cf.cell().period, 0.0)) < 1e-9);
    // through the support-force API: one wheel with P = 70 kN at 15 m/s, bin ω = 0
    let (p, v) = (7e4, 15.0);
    let wheels = [Wheel { y_m: -40.0, side: RailSide::Left }];
    let none = WheelForces { omega_f: vec![], forces: vec![] };
    // only the bin ω = 0 (β = 0 of the static line) is needed; β_cut keeps the grid covering
    let grid = FrequencyGrid { df_hz: 0.1, n_time: 2 };
    let win = TrackWindow { centre_m: 12.6, half_length_m: 1.0 };
    let opts = SupportOptions { kind: SupportKind::Springs, beta_cut: 0.01 };
    let sf = cf.support_forces(v, &wheels, &[p], &none, &grid, &win, &opts).expect("support");
    let s0: C64 = sf.spectra.iter().map(|s| s[0]).sum();
    let want = p * cf.cell().period / v;
    println!("∫ΣF dt over one cell = {s0:.6} N·s, P·L_s/v = {want:.6}");
    assert!(rel(s0, C64::new(want, 0.0)) < 1e-9);
}

#[test]
fn supercell_reproduces_single_pad() {
    let model = TrackModel::new(TrackParams::rigid_base(&track())).expect("model");
    let single = model.cell().clone();
    let mut sup = single.clone();
    sup.period = 25.2;
    sup.fastener_y = (0..42).map(|a| 0.3 + 0.6 * a as f64).collect();
    for &(f, beta) in &[(0.0, 0.0), (10.0, 0.3), (-55.0, -2.0), (90.0, 7.1), (3.0, 11.0)] {
        let om = 2.0 * PI * f;
        let a = single.solve_moving(om, beta).expect("single");
        let b = sup.solve_moving(om, beta).expect("supercell");
        let e = rel(b.s_loaded, a.s_loaded);
        assert!(e < 1e-9, "f={f} β={beta}: S rel {e}");
        for (ya, ra) in sup.fastener_y.iter().zip(&b.fastener_loaded) {
            let want = a.fastener_loaded[0] * C64::new(0.0, -beta * ya).exp();
            assert!(rel(*ra, want) < 1e-9, "pad at {ya}");
        }
    }
}

#[test]
fn stiff_springs_reproduce_rigid_base_track() {
    let rigid = TrackModel::new(TrackParams::rigid_base(&track())).expect("rigid");
    let ord = TrackModel::new(small_slab(TrackParams::ordinary(&track(), &fst("cfst")), 150.0))
        .expect("ordinary");
    for f in [20.0, 63.0] {
        let om = 2.0 * PI * f;
        let a = rigid.rail_receptance_point(om).expect("rigid");
        let b = ord.rail_receptance_point(om).expect("ordinary");
        let e = rel(b, a);
        println!("stiff springs f={f}: rigid {a:.6e} ordinary {b:.6e} rel {e:.2e}");
        assert!(e < 2e-3, "f={f} rel {e}");
    }
    for &(f, beta) in &[(20.0, 0.4), (40.0, -1.1)] {
        let om = 2.0 * PI * f;
        let a = rigid.cell_response(om, beta).expect("rigid");
        let b = ord.cell_response(om, beta).expect("ord");
        let e = rel(b.s_loaded, a.s_loaded);
        println!(
            "stiff springs moving S f={f} β={beta}: rel {e:.2e}, |S_other/S| {:.2e}",
            (b.s_other / b.s_loaded).norm()
        );
        assert!(e < 2e-3);
        assert!((b.s_other / b.s_loaded).norm() < 1e-3);
    }
}

#[test]
fn continuous_double_beam_limit() {
    // long slab with closely spaced springs; the plate acts as a beam at low frequency
    let mut v = fst("cfst");
    v.slab_length_m = 50.2;
    v.isolator_spacing_m = 0.6;
    v.isolator_stiffness_n_m = 6.9e6 / 2.0;
    v.isolator_damping_n_s_m = 3e4 / 2.0;
    let mut p = TrackParams::floating_slab(&track(), &v);
    if let Support::FloatingSlab(s) = &mut p.support {
        s.first_spring_offset_m = 0.3;
        s.ritz_along = 44;
        s.ritz_across = 4;
        s.mode_cutoff_hz = 1500.0;
    }
    let model = TrackModel::new(p).expect("model");
    let r = rail();
    let (xs, ws) = composite(-60.0, 60.0, 2400, 8);
    // below the slab resonance (≈ 9.9 Hz): above it the finite slab's end reflections differ
    // from the infinite double beam
    for f in [3.0, 8.0] {
        let om = 2.0 * PI * f;
        let kp = C64::new(65e6, om * 3e4) / 0.6;
        let ks = C64::new(6.9e6 / 2.0, om * 3e4 / 2.0) / 0.6;
        let eis = C64::new(3.1e10, 3.1e10 * 0.05) * 3.0 * 0.4f64.powi(3) / 12.0 / 2.0;
        let ms = 2500.0 * 3.0 * 0.4 / 2.0;
        let mut u = C64::new(0.0, 0.0);
        for (xi, w) in xs.iter().zip(&ws) {
            let sr = r.ei_star(om) * xi.powi(4) - r.mass * om * om + kp;
            let ss = eis * xi.powi(4) - ms * om * om + kp + ks;
            u += ss / (sr * ss - kp * kp) * *w;
        }
        u /= 2.0 * PI;
        // the double beam carries a unit load on each rail: symmetric loading = loaded + other
        let (al, ao) =
            model.rail_receptance_both_at(om, model.mid_slab_fastener_y(), 16, 8).expect("cell");
        let a = al + ao;
        let e = rel(a, u);
        println!("double beam f={f}: cell {a:.5e} double-beam {u:.5e} rel {e:.2e}");
        assert!(e < 0.01, "f={f}: rel {e}");
    }
}

#[test]
fn floquet_mapping_cell_n_equals_phase_times_cell_0() {
    let model =
        TrackModel::new(small_slab(TrackParams::floating_slab(&track(), &fst("sfst")), 150.0))
            .expect("sfst");
    let c0 = model.cell().clone();
    for n in [1i64, -2, 3] {
        let mut cn = c0.clone();
        let shift = n as f64 * c0.period;
        for y in &mut cn.fastener_y {
            *y += shift;
        }
        for y in &mut cn.spring_y {
            *y += shift;
        }
        for &(f, beta) in &[(7.0, 0.21), (45.0, -0.8)] {
            let om = 2.0 * PI * f;
            let a = c0.solve_moving(om, beta).expect("cell 0");
            let b = cn.solve_moving(om, beta).expect("cell n");
            let ph = C64::new(0.0, -beta * shift).exp();
            for (x, y) in b.spring_loaded.iter().zip(&a.spring_loaded) {
                assert!(rel(*x, *y * ph) < 1e-9, "n={n} spring");
            }
            for (x, y) in b.fastener_other.iter().zip(&a.fastener_other) {
                assert!(rel(*x, *y * ph) < 1e-9, "n={n} fastener");
            }
            assert!(rel(b.s_loaded, a.s_loaded) < 1e-9);
        }
    }
}

#[test]
fn real_signal_symmetry() {
    let model =
        TrackModel::new(small_slab(TrackParams::floating_slab(&track(), &fst("cfst")), 150.0))
            .expect("cfst");
    for &(f, beta) in &[(9.0, 0.3), (31.0, -1.7), (0.4, 0.02)] {
        let om = 2.0 * PI * f;
        let a = model.cell_response(om, beta).expect("+");
        let b = model.cell_response(-om, -beta).expect("−");
        assert!(rel(b.s_loaded, a.s_loaded.conj()) < 1e-10);
        for (x, y) in b.spring_loaded.iter().zip(&a.spring_loaded) {
            assert!(rel(*x, y.conj()) < 1e-10);
        }
    }
    // assembled Eq. 17 for one wheel with lines 0, ±ω_F: F(−ω) = F(ω)*
    let (v, y0, p) = (15.0, -30.0, 7e4);
    let wf = 2.0 * PI * 6.0;
    let amp = C64::new(300.0, -120.0);
    let lines = [(0.0, C64::new(p, 0.0)), (wf, amp), (-wf, amp.conj())];
    let total = |om: f64| -> C64 {
        lines
            .iter()
            .map(|(w, a)| {
                let beta = (om - w) / v;
                let r = model.cell_response(om, beta).expect("cell");
                *a * C64::new(0.0, beta * y0).exp() * r.spring_loaded[10] / v
            })
            .sum()
    };
    for f in [2.0, 8.5, 14.0] {
        let om = 2.0 * PI * f;
        let e = rel(total(-om), total(om).conj());
        assert!(e < 1e-10, "f={f}: {e}");
    }
}

#[test]
fn leissa_free_square_plate() {
    let lam = free_square_plate_lambdas(0.3, 14).expect("plate");
    println!("free square plate λ: {:?}", &lam[..12]);
    for l in &lam[..3] {
        assert!(l.abs() < 1e-3, "rigid-body mode λ = {l}");
    }
    let want = [13.468, 19.596, 24.270, 34.801, 34.801, 61.093, 61.093, 63.686, 69.27];
    for (got, w) in lam[3..12].iter().zip(want) {
        assert!((got / w - 1.0).abs() < 1e-3, "λ {got} vs {w}");
    }
}

#[test]
fn fst_natural_frequencies_match_slab_on_springs() {
    for (id, want) in [("cfst", 9.854), ("sfst", 7.572)] {
        let p = TrackParams::floating_slab(&track(), &fst(id));
        if let Support::FloatingSlab(s) = &p.support {
            assert!((s.rigid_natural_frequency_hz() / want - 1.0).abs() < 1e-3);
        }
        let m = TrackModel::new(p).expect("model");
        let f0 = m.natural_frequency_hz().expect("eig").expect("fst");
        println!("{id}: f0 = {f0:.4} Hz (estimate {want})");
        assert!((f0 / want - 1.0).abs() < 0.02, "{id}: {f0}");
    }
    let rigid = TrackModel::new(TrackParams::rigid_base(&track())).expect("rigid");
    assert_eq!(rigid.natural_frequency_hz().expect("none"), None);
}

#[test]
fn coupling_single_wheel_matches_closed_form_and_rail_matrix_is_asymmetric() {
    let model = TrackModel::new(TrackParams::rigid_base(&track())).expect("rigid");
    let (v, kh, mw) = (15.0, 1.20107e9, 850.0);
    let wheels = [Wheel { y_m: 0.0, side: RailSide::Left }];
    let wfs = [2.0 * PI * 12.0, 2.0 * PI * 70.0];
    let aw = |w: f64| Mat::<C64>::from_fn(1, 1, |_, _| C64::new(-1.0 / (mw * w * w), 0.0));
    let r = vec![vec![C64::new(1e-4, 0.0)], vec![C64::new(0.0, 2e-5)]];
    let out = model.couple(v, &wheels, &wfs, &aw, &[kh], &r).expect("couple");
    for (f, wf) in wfs.iter().enumerate() {
        let ar = model.moving_receptance(*wf, v, &[0.0]).expect("ᾱ").same_rail[0];
        let want = -r[f][0] / (C64::new(-1.0 / (mw * wf * wf), 0.0) + ar + 1.0 / kh);
        assert!(rel(out.forces[f][0], want) < 1e-12);
    }
    let pair = [Wheel { y_m: 0.0, side: RailSide::Left }, Wheel { y_m: 2.2, side: RailSide::Left }];
    let q = model.quadrature().clone();
    let a = coupling::rail_matrix(model.cell(), &pair, 2.0 * PI * 20.0, 15.0, &q).expect("A_R");
    let asym = rel(a[1], a[2]);
    let slow =
        coupling::rail_matrix(model.cell(), &pair, 2.0 * PI * 20.0, 0.05, &q).expect("A_R slow");
    let asym_slow = rel(slow[1], slow[2]);
    println!("A_R asymmetry: v=15 {asym:.3e}, v=0.05 {asym_slow:.3e}");
    assert!(asym > 1e-2 && asym_slow < asym / 10.0);
    assert!(matches!(
        model.couple(v, &wheels, &[0.0], &aw, &[kh], &[vec![C64::new(0.0, 0.0)]]),
        Err(TrackError::ZeroExcitationFrequency { .. })
    ));
    let empty = model
        .couple(v, &[], &wfs, &|_w: f64| Mat::<C64>::zeros(0, 0), &[], &[vec![], vec![]])
        .expect("empty");
    assert!(empty.forces.iter().all(|f| f.is_empty()));
}

#[test]
fn parametric_harmonic_small_on_rigid_base() {
    let model = TrackModel::new(TrackParams::rigid_base(&track())).expect("rigid");
    let q = model.quadrature().clone();
    let wf = 2.0 * PI * 40.0;
    let a0 = moving_harmonic(model.cell(), wf, 15.0, 0, &q).expect("n=0");
    let mr = model.moving_receptance(wf, 15.0, &[0.0]).expect("ᾱ");
    // n = 0 without the analytic tail equals ᾱ up to the tail
    assert!(rel(a0, mr.same_rail[0]) < 1e-4);
    let a1 = moving_harmonic(model.cell(), wf, 15.0, 1, &q).expect("n=1");
    println!("|ᾱ_(1)|/|ᾱ_(0)| = {:.3e}", (a1 / a0).norm());
    assert!((a1 / a0).norm() < 1e-2 && a1.norm() > 0.0);
}

#[test]
fn parameter_errors_name_the_key() {
    let mut p = TrackParams::floating_slab(&track(), &fst("cfst"));
    if let Support::FloatingSlab(s) = &mut p.support {
        s.mass = SlabMass::PerMetre { density_kg_m3: 2500.0, mass_kg_m: 2500.0 };
    }
    let e = TrackModel::new(p).expect_err("density as mass per metre");
    assert!(
        matches!(&e, TrackError::DensityForMassPerMetre { area_m2, .. } if (area_m2 - 1.2).abs() < 1e-12),
        "{e}"
    );
    let mut p = TrackParams::floating_slab(&track(), &fst("cfst"));
    if let Support::FloatingSlab(s) = &mut p.support {
        s.joint_gap_m = 0.0;
    }
    let e = TrackModel::new(p).expect_err("25/0.6");
    assert!(matches!(&e, TrackError::SlabLayout { key, .. } if key == "slab.length_m"), "{e}");
    let mut t = track();
    t.fastener_stiffness_n_m = -1.0;
    let e = TrackModel::new(TrackParams::rigid_base(&t)).expect_err("negative k");
    assert!(e.to_string().contains("rail.fastener_stiffness_n_m"), "{e}");
    let cf = TrackModel::new(small_slab(TrackParams::floating_slab(&track(), &fst("cfst")), 100.0))
        .expect("cfst");
    let (vc, _) = cf.critical_speed();
    assert!(matches!(
        cf.moving_receptance(1.0, vc * 1.01, &[0.0]),
        Err(TrackError::AboveCriticalSpeed { .. })
    ));
}

#[test]
fn support_forces_window_follows_floquet_mapping_and_zero_roughness_gives_no_dynamic_force() {
    let model =
        TrackModel::new(small_slab(TrackParams::floating_slab(&track(), &fst("cfst")), 150.0))
            .expect("cfst");
    let v = 15.0;
    let wheels =
        [Wheel { y_m: -50.0, side: RailSide::Right }, Wheel { y_m: -47.8, side: RailSide::Right }];
    // Eq. 14 with zero roughness: no dynamic force
    let wfs = [2.0 * PI * 4.0];
    let aw = |w: f64| {
        Mat::<C64>::from_fn(2, 2, |i, j| {
            if i == j {
                C64::new(-1.0 / (850.0 * w * w), 0.0)
            } else {
                C64::new(0.0, 0.0)
            }
        })
    };
    let zero = model
        .couple(v, &wheels, &wfs, &aw, &[1.2e9, 1.2e9], &[vec![C64::new(0.0, 0.0); 2]])
        .expect("couple");
    assert!(zero.forces[0].iter().all(|z| z.norm() == 0.0));
    let grid = FrequencyGrid { df_hz: 0.25, n_time: 96 };
    let win = TrackWindow { centre_m: 12.6, half_length_m: 50.0 };
    // 4 Hz line + v·β_cut/2π = 7.88 Hz ≤ f_max = 12 Hz: the grid covers the lines' spread
    let opts = SupportOptions { kind: SupportKind::Springs, beta_cut: 3.3 };
    let sf =
        model.support_forces(v, &wheels, &[7e4, 7e4], &zero, &grid, &win, &opts).expect("support");
    let ls = model.cell().period;
    assert!(
        sf.points.iter().any(|p| p.y_m <= 12.6 - 50.0)
            && sf.points.iter().any(|p| p.y_m >= 12.6 + 50.0 - ls)
    );
    // static line only: F_{b,n}(ω) = e^{−iβnL_s}F_{b,0}(ω), β = ω/v
    let find = |cell: i64, idx: usize| {
        sf.points
            .iter()
            .position(|p| p.cell == cell && p.index == idx && p.side == RailSide::Right)
            .expect("point")
    };
    for idx in [0usize, 10, 20] {
        let p0 = find(0, idx);
        for n in [-2i64, 1, 2] {
            let pn = find(n, idx);
            for (k, om) in sf.omega.iter().enumerate().skip(1) {
                let beta = om / v;
                let want = sf.spectra[p0][k] * C64::new(0.0, -beta * n as f64 * ls).exp();
                assert!(
                    (sf.spectra[pn][k] - want).norm()
                        <= 1e-9 * sf.spectra[p0][k].norm().max(1e-300)
                );
            }
        }
    }
    // springs on the loaded (right) side carry more than the far side at ω = 0
    let right: f64 = sf
        .points
        .iter()
        .zip(&sf.spectra)
        .filter(|(p, _)| p.cell == 0 && p.side == RailSide::Right)
        .map(|(_, s)| s[0].re)
        .sum();
    let left: f64 = sf
        .points
        .iter()
        .zip(&sf.spectra)
        .filter(|(p, _)| p.cell == 0 && p.side == RailSide::Left)
        .map(|(_, s)| s[0].re)
        .sum();
    assert!(right > left && (right + left - 2.0 * 7e4 * ls / v).abs() < 1e-6 * right);
    // histories are real and sum back to the zero-frequency bin: Δt·Σ f(t_n) = F(0)
    for (h, s) in sf.histories.iter().zip(&sf.spectra).take(5) {
        let integral: f64 = h.iter().sum::<f64>() * sf.dt_s;
        assert!((integral - s[0].re).abs() < 1e-9 * s[0].re.abs().max(1.0));
    }
}

#[test]
fn vanishing_springs_give_an_error_value_not_nan_and_results_are_deterministic() {
    let mut p = small_slab(TrackParams::floating_slab(&track(), &fst("cfst")), 100.0);
    if let Support::FloatingSlab(s) = &mut p.support {
        s.spring_stiffness_n_m = 1e-9;
        s.spring_damping_n_s_m = 0.0;
    }
    let m = TrackModel::new(p).expect("model");
    match m.cell_response(0.0, 0.0) {
        Err(TrackError::Singular { .. }) | Err(TrackError::NonFinite { .. }) => {}
        Ok(r) => {
            panic!("expected an error for a free slab at ω = 0, got {:?}", r.spring_loaded.first())
        }
        Err(e) => panic!("unexpected error {e}"),
    }
    // bit-identical across thread counts
    let rigid = TrackModel::new(TrackParams::rigid_base(&track())).expect("rigid");
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
        pool.install(|| {
            rigid.moving_receptance(2.0 * PI * 33.0, 15.0, &[0.0, 2.2, -2.2]).expect("ᾱ")
        })
    };
    let (a, b) = (run(1), run(2));
    for (x, y) in a.same_rail.iter().zip(&b.same_rail) {
        assert_eq!(x.re.to_bits(), y.re.to_bits());
        assert_eq!(x.im.to_bits(), y.im.to_bits());
    }
}

/// The support-force grid must cover the excitation band plus the β·v spread: a grid that stops
/// short is an error naming the grid and the needed f_max, never a truncated spectrum.
#[test]
fn support_grid_must_cover_band_and_spread() {
    let model = TrackModel::new(TrackParams::rigid_base(&track())).expect("rigid");
    let v = 15.0;
    let wheels = [Wheel { y_m: -20.0, side: RailSide::Left }];
    let forces =
        WheelForces { omega_f: vec![2.0 * PI * 5.0], forces: vec![vec![C64::new(1.0, 0.0)]] };
    let win = TrackWindow { centre_m: 0.0, half_length_m: 2.0 };
    let opts = SupportOptions { kind: SupportKind::Fasteners, beta_cut: 2.0 };
    // 5 Hz + 15·2/2π = 9.77 Hz needed; 8 Hz is short
    let short = FrequencyGrid { df_hz: 0.25, n_time: 64 };
    let e = model
        .support_forces(v, &wheels, &[0.0], &forces, &short, &win, &opts)
        .expect_err("grid too short");
    assert!(matches!(e, TrackError::GridCoverage { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.starts_with("grid") && msg.contains("9.775"), "{msg}");
    let ok = FrequencyGrid::covering(5.0 + v * 2.0 / (2.0 * PI), 0.25);
    let sf = model.support_forces(v, &wheels, &[0.0], &forces, &ok, &win, &opts).expect("covers");
    assert!(sf.spectra.iter().flatten().all(|z| z.re.is_finite() && z.im.is_finite()));
}

/// Plate-basis convergence: the slab-on-springs frequencies of the default Legendre basis
/// (28 along × 5 across) change by < 0.5 % with a larger basis (40 × 8): f0 and the first ten
/// modes for CFST and SFST.
#[test]
fn plate_basis_converged_for_slab_on_springs() {
    use metrovib::model::track::plate::PlateRitz;
    for id in ["cfst", "sfst"] {
        let p = TrackParams::floating_slab(&track(), &fst(id));
        let Support::FloatingSlab(s) = &p.support else { panic!("slab") };
        assert_eq!((s.ritz_along, s.ritz_across), (28, 5), "defaults changed");
        let springs: Vec<(f64, f64, f64)> = (0..21)
            .flat_map(|b| {
                let y = s.first_spring_offset_m + 1.2 * b as f64;
                [
                    (s.spring_stiffness_n_m, -s.spring_half_spacing_m, y),
                    (s.spring_stiffness_n_m, s.spring_half_spacing_m, y),
                ]
            })
            .collect();
        let d =
            s.youngs_modulus_pa * s.thickness_m.powi(3) / (12.0 * (1.0 - s.poisson_ratio.powi(2)));
        let freqs = |along: usize, across: usize| -> Vec<f64> {
            let plate = PlateRitz::new(
                s.length_m,
                s.width_m,
                d,
                s.density() * s.thickness_m,
                s.poisson_ratio,
                along,
                across,
            );
            let (om, _) = plate.modes(&springs).expect("modes");
            om.iter().take(11).map(|w| w / (2.0 * PI)).collect()
        };
        let base = freqs(28, 5);
        let big = freqs(40, 8);
        println!("{id}: default {base:.3?}\n{id}: 40×8    {big:.3?}");
        for (k, (a, b)) in base.iter().zip(&big).enumerate() {
            assert!((a / b - 1.0).abs() < 5e-3, "{id} mode {k}: {a:.4} vs {b:.4} Hz");
        }
        let f0 = TrackModel::new(p.clone()).expect("model").natural_frequency_hz().expect("f0");
        let f0 = f0.expect("fst");
        assert!(base.iter().any(|f| (f / f0 - 1.0).abs() < 1e-9), "f0 {f0} among the modes");
    }
}
