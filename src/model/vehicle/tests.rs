//! Unit tests of the vehicle model against independent computations: closed-form clamped-wheel
//! frequencies, the separately assembled 10-DOF half vehicle, the hand-built rigid-body modes,
//! statics on stiff contact springs, reciprocity, passivity and the error cases.

use super::*;
use crate::model::C64;
use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::Mat;
use std::f64::consts::PI;

fn paper_car() -> Car {
    Car::new(CarParams::default()).expect("paper car is valid")
}

fn max_abs(a: &Mat<C64>) -> f64 {
    let mut m = 0.0f64;
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            m = m.max(a[(i, j)].norm());
        }
    }
    m
}

/// Eigenfrequencies (Hz) of the 2-DOF problem diag(m1, m2), [[k11, k12], [k12, k22]].
fn two_dof_hz(m1: f64, m2: f64, k11: f64, k12: f64, k22: f64) -> [f64; 2] {
    let (p, q) = (k11 / m1, k22 / m2);
    let r = ((p - q).powi(2) + 4.0 * k12 * k12 / (m1 * m2)).sqrt();
    [((p + q - r) / 2.0).sqrt() / (2.0 * PI), ((p + q + r) / 2.0).sqrt() / (2.0 * PI)]
}

/// Hand computation of the 9 clamped-wheel frequencies of a symmetric car.
fn hand_clamped_hz(p: &CarParams) -> Vec<f64> {
    let (ks, kp) = (p.secondary_stiffness_n_m, p.primary_stiffness_n_m);
    let (b, a, b1, b2) = (
        p.half_bogie_spacing_m,
        p.half_wheelbase_m,
        p.primary_half_spacing_m,
        p.secondary_half_spacing_m,
    );
    let mut f = Vec::new();
    // Bounce: body with the two bogies in phase.
    f.extend(two_dof_hz(
        p.car_body_mass_kg,
        2.0 * p.bogie_mass_kg,
        4.0 * ks,
        -4.0 * ks,
        4.0 * ks + 8.0 * kp,
    ));
    // Pitch: body pitch with the bogies bouncing in anti-phase.
    f.extend(two_dof_hz(
        p.car_body_pitch_inertia_kg_m2,
        2.0 * p.bogie_mass_kg,
        4.0 * ks * b * b,
        -4.0 * ks * b,
        4.0 * ks + 8.0 * kp,
    ));
    // Roll: body roll with the bogies rolling in phase.
    f.extend(two_dof_hz(
        p.car_body_roll_inertia_kg_m2,
        2.0 * p.bogie_roll_inertia_kg_m2,
        4.0 * ks * b2 * b2,
        -4.0 * ks * b2 * b2,
        4.0 * ks * b2 * b2 + 8.0 * kp * b1 * b1,
    ));
    // Bogies rolling in anti-phase (body still).
    f.push(
        ((2.0 * ks * b2 * b2 + 4.0 * kp * b1 * b1) / p.bogie_roll_inertia_kg_m2).sqrt()
            / (2.0 * PI),
    );
    // Bogie pitch, twice.
    let pitch = (4.0 * kp * a * a / p.bogie_pitch_inertia_kg_m2).sqrt() / (2.0 * PI);
    f.extend([pitch, pitch]);
    f.sort_by(f64::total_cmp);
    f
}

#[test]
fn clamped_frequencies_match_hand_computation() {
    for reading in [InertiaLabelReading::AxisWords, InertiaLabelReading::Subscripts] {
        let p = CarParams::paper(reading);
        let modal = Car::new(p.clone()).expect("valid").modal_summary().expect("evd");
        let got: Vec<f64> = modal.clamped.iter().map(|m| m.frequency_hz).collect();
        let want = hand_clamped_hz(&p);
        assert_eq!(got.len(), 9);
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-9 * w, "{reading:?}: got {got:?}, want {want:?}");
        }
    }
}

#[test]
fn clamped_frequencies_match_reference_table() {
    // track-model §5.1: body bounce 1.061, body pitch 1.063, bogie pitch 4.224 (7.82 with
    // 2809 kg·m²), bogie bounce 6.914 Hz.
    let half = HalfVehicle::from_car(&CarParams::default()).expect("valid");
    let f = half.clamped_frequencies_hz().expect("evd");
    let want = [1.061, 1.063, 4.224, 4.224, 6.914, 6.914];
    assert_eq!(f.len(), 6);
    for (g, w) in f.iter().zip(want) {
        assert!((g - w).abs() < 1.5e-3, "half vehicle clamped {f:?}");
    }
    let car = paper_car().modal_summary().expect("evd");
    let bogie_pitch: Vec<f64> = car
        .clamped
        .iter()
        .filter(|m| matches!(m.dominant, CarDof::BogiePitch(_)))
        .map(|m| m.frequency_hz)
        .collect();
    assert_eq!(bogie_pitch.len(), 2);
    assert!(bogie_pitch.iter().all(|f| (f - 4.224).abs() < 1e-3));
    let sub = Car::new(CarParams::paper(InertiaLabelReading::Subscripts))
        .expect("valid")
        .modal_summary()
        .expect("evd");
    let n_782 = sub.clamped.iter().filter(|m| (m.frequency_hz - 7.82).abs() < 5e-3).count();
    assert_eq!(n_782, 2, "{:?}", sub.clamped);
}

/// Hand-built basis of the free car's zero-energy modes (5 columns, 17 rows).
fn rigid_basis(p: &CarParams) -> Mat<f64> {
    let mut n = Mat::<f64>::zeros(N_CAR_DOF, 5);
    let id = |d: CarDof| d.index().expect("in range");
    // Bounce.
    for d in CarDof::all() {
        if matches!(d, CarDof::BodyBounce | CarDof::BogieBounce(_) | CarDof::WheelsetBounce(_)) {
            n[(id(d), 0)] = 1.0;
        }
    }
    // Pitch of the whole car.
    n[(id(CarDof::BodyPitch), 1)] = 1.0;
    for j in 0..2 {
        n[(id(CarDof::BogieBounce(j)), 1)] = bogie_offset_m(p, j);
        n[(id(CarDof::BogiePitch(j)), 1)] = 1.0;
    }
    for k in 0..4 {
        n[(id(CarDof::WheelsetBounce(k)), 1)] = wheelset_offset_m(p, k);
    }
    // Roll of the whole car.
    for d in CarDof::all() {
        if matches!(d, CarDof::BodyRoll | CarDof::BogieRoll(_) | CarDof::WheelsetRoll(_)) {
            n[(id(d), 2)] = 1.0;
        }
    }
    // Each bogie pitching with its wheelsets in anti-phase bounce.
    for j in 0..2 {
        n[(id(CarDof::BogiePitch(j)), 3 + j)] = 1.0;
        for k in [2 * j, 2 * j + 1] {
            n[(id(CarDof::WheelsetBounce(k)), 3 + j)] = wheelset_offset_in_bogie_m(p, k);
        }
    }
    n
}

#[test]
fn free_car_has_five_rigid_body_modes() {
    let car = paper_car();
    let modal = car.modal_summary().expect("evd");
    assert_eq!(modal.n_rigid_body, 5);
    assert_eq!(modal.free.len(), 17);
    assert!(modal.free[..5].iter().all(|m| m.frequency_hz == 0.0));
    assert!(modal.free[5..].iter().all(|m| m.frequency_hz > 0.5));
    // The hand-built modes carry no strain energy.
    let n = rigid_basis(car.params());
    let kn = &car.matrices().stiffness * &n;
    let kmax = car.matrices().stiffness[(9, 9)];
    for i in 0..kn.nrows() {
        for j in 0..kn.ncols() {
            assert!(kn[(i, j)].abs() < 1e-9 * kmax * 10.0, "K·N[{i},{j}] = {}", kn[(i, j)]);
        }
    }
}

#[test]
fn receptance_grows_like_minus_rigid_projection_over_omega_squared() {
    let car = paper_car();
    let n = rigid_basis(car.params());
    let m = &car.matrices().mass;
    // P = T·N·(NᵀMN)⁻¹·Nᵀ·Tᵀ: the mass-normalised rigid-body projection at the contacts.
    let ntmn = n.transpose() * m * &n;
    let inv = ntmn.partial_piv_lu().inverse();
    let tn = car.contact_map() * &n;
    let proj = &tn * &inv * tn.transpose();
    let err = |w: f64| {
        let a = car.wheel_receptance(w).expect("finite ω");
        let mut e = 0.0f64;
        let mut s = 0.0f64;
        for i in 0..8 {
            for j in 0..8 {
                e = e.max((a[(i, j)] * (w * w) + proj[(i, j)]).norm());
                s = s.max(proj[(i, j)].abs());
            }
        }
        e / s
    };
    let (e1, e2) = (err(0.1), err(0.01));
    assert!(e2 < 1e-5, "ω²A + P relative error {e2} at 0.01 rad/s");
    assert!(e1 / e2 > 30.0, "error should fall like ω²: {e1} → {e2}");
    // 1/ω² growth of the raw receptance.
    let a1 = max_abs(&car.wheel_receptance(0.01).expect("finite"));
    let a2 = max_abs(&car.wheel_receptance(0.001).expect("finite"));
    assert!((a2 / a1 - 100.0).abs() < 1e-3, "growth ratio {}", a2 / a1);
}

#[test]
fn symmetric_loading_equals_half_vehicle() {
    let p = CarParams::default();
    let car = Car::new(p.clone()).expect("valid");
    let half = HalfVehicle::from_car(&p).expect("valid");
    for f_hz in [-37.0, 0.05, 0.9, 1.06, 4.2, 6.9, 15.0, 63.0, 250.0, 2000.0] {
        let w = 2.0 * PI * f_hz;
        let a = car.wheel_receptance(w).expect("finite");
        let h = half.wheel_receptance(w).expect("finite");
        let scale = max_abs(&h);
        for k in 0..4 {
            for l in 0..4 {
                let sym_l = a[(2 * k, 2 * l)] + a[(2 * k, 2 * l + 1)];
                let sym_r = a[(2 * k + 1, 2 * l + 1)] + a[(2 * k + 1, 2 * l)];
                assert!(
                    (sym_l - h[(k, l)]).norm() <= 1e-9 * scale,
                    "{f_hz} Hz ({k},{l}): {sym_l} vs {}",
                    h[(k, l)]
                );
                assert!((sym_r - h[(k, l)]).norm() <= 1e-9 * scale, "{f_hz} Hz ({k},{l}) right");
            }
        }
    }
}

#[test]
fn receptance_is_reciprocal_and_passive() {
    let car = paper_car();
    for f_hz in [0.3, 1.0, 5.0, 20.0, 80.0, 400.0] {
        let w = 2.0 * PI * f_hz;
        let a = car.wheel_receptance(w).expect("finite");
        let scale = max_abs(&a);
        for i in 0..8 {
            assert!(a[(i, i)].im < 0.0, "{f_hz} Hz: Im A[{i},{i}] = {}", a[(i, i)].im);
            for j in 0..8 {
                assert!((a[(i, j)] - a[(j, i)]).norm() <= 1e-12 * scale, "reciprocity {i},{j}");
            }
        }
        // −Im A positive semi-definite (power absorbed for every force pattern).
        let im = Mat::from_fn(8, 8, |i, j| -0.5 * (a[(i, j)].im + a[(j, i)].im));
        let ev = im.self_adjoint_eigenvalues(faer::Side::Lower).expect("evd");
        assert!(ev.iter().all(|&e| e >= -1e-12 * scale), "{f_hz} Hz: eigenvalues {ev:?}");
        // Negative frequency: A(−ω) = A(ω)*.
        let an = car.wheel_receptance(-w).expect("finite");
        for i in 0..8 {
            for j in 0..8 {
                assert!((an[(i, j)] - a[(i, j)].conj()).norm() <= 1e-12 * scale);
            }
        }
    }
}

#[test]
fn high_frequency_limit_is_the_unsprung_wheelset() {
    let car = paper_car();
    let p = car.params();
    let w = 2.0 * PI * 2.0e4;
    let a = car.wheel_receptance(w).expect("finite");
    let b0 = p.contact_half_spacing_m;
    let same = -(1.0 / p.wheelset_mass_kg + b0 * b0 / p.wheelset_roll_inertia_kg_m2) / (w * w);
    let other = -(1.0 / p.wheelset_mass_kg - b0 * b0 / p.wheelset_roll_inertia_kg_m2) / (w * w);
    for k in 0..4 {
        let (l, r) = (2 * k, 2 * k + 1);
        assert!((a[(l, l)].re / same - 1.0).abs() < 1e-3, "{} vs {same}", a[(l, l)]);
        assert!((a[(l, r)].re / other - 1.0).abs() < 1e-3, "{} vs {other}", a[(l, r)]);
    }
}

#[test]
fn static_loads_match_statics_on_stiff_contacts() {
    let car = paper_car();
    let loads = car.static_wheel_loads_n(GRAVITY_M_S2).expect("g > 0");
    let p = car.params();
    assert!((loads[0] - p.car_mass_kg() * 9.81 / 8.0).abs() < 1e-9 * loads[0]);
    assert!((loads[0] - 7.0e4).abs() < 0.002 * 7.0e4, "P0 = {}", loads[0]);
    assert!((car.static_axle_load_n(9.81).expect("g") - 2.0 * loads[0]).abs() < 1e-6);
    // Independent: the car standing on stiff contact springs under gravity.
    let kc = 1.0e10;
    let m = car.matrices();
    let t = car.contact_map();
    let k = &m.stiffness + (t.transpose() * t) * faer::Scale(kc);
    let w = Mat::from_fn(N_CAR_DOF, 1, |i, _| {
        let is_bounce = matches!(
            CarDof::all()[i],
            CarDof::BodyBounce | CarDof::BogieBounce(_) | CarDof::WheelsetBounce(_)
        );
        if is_bounce {
            m.mass[(i, i)] * 9.81
        } else {
            0.0
        }
    });
    let q = k.partial_piv_lu().solve(&w);
    let f = (t * &q) * faer::Scale(kc);
    for i in 0..8 {
        assert!(
            (f[(i, 0)] - loads[i]).abs() < 1e-6 * loads[i],
            "wheel {i}: {} vs {}",
            f[(i, 0)],
            loads[i]
        );
    }
}

#[test]
fn hertz_stiffness_matches_reference() {
    let k = hertz_stiffness(7.0e4, PAPER_CONTACT_CONSTANT_M_N23);
    assert!((k / 1.20107e9 - 1.0).abs() < 5e-6, "k_H = {k}");
    let d0 = hertz_compression(7.0e4, PAPER_CONTACT_CONSTANT_M_N23);
    assert!((d0 / 87.42e-6 - 1.0).abs() < 1e-4, "δ0 = {d0}");
    assert!((1.5 * 7.0e4 / d0 / k - 1.0).abs() < 1e-12);
    assert_eq!(
        hertz_stiffness_checked(0.0, 5e-8),
        Err(VehicleError::NonPositive { parameter: "p0_n", value: 0.0 })
    );
    assert!(matches!(
        hertz_stiffness_checked(7e4, -1.0),
        Err(VehicleError::NonPositive { parameter: "g_coefficient", .. })
    ));
}

#[test]
fn zero_and_non_finite_frequencies_are_errors() {
    let car = paper_car();
    assert_eq!(car.wheel_receptance(0.0).err(), Some(VehicleError::ZeroFrequency));
    assert_eq!(car.dof_receptance(-0.0).err(), Some(VehicleError::ZeroFrequency));
    assert!(matches!(car.wheel_receptance(f64::NAN), Err(VehicleError::NonFiniteFrequency { .. })));
    let half = HalfVehicle::from_car(car.params()).expect("valid");
    assert_eq!(half.wheel_receptance(0.0).err(), Some(VehicleError::ZeroFrequency));
    let empty = TrainModel::new(Vec::new()).expect("empty train");
    assert_eq!(empty.wheel_receptance(0.0).err(), Some(VehicleError::ZeroFrequency));
    let a = empty.wheel_receptance(1.0).expect("empty is fine");
    assert_eq!((a.nrows(), a.ncols()), (0, 0));
    assert!(empty.static_wheel_loads_n(9.81).expect("g").is_empty());
}

/// The error of a car built from the paper car with one change.
fn bad(change: impl FnOnce(&mut CarParams)) -> Option<VehicleError> {
    let mut p = CarParams::default();
    change(&mut p);
    Car::new(p).err()
}

#[test]
fn invalid_parameters_name_the_parameter() {
    assert_eq!(
        bad(|p| p.car_body_mass_kg = -1.0),
        Some(VehicleError::NonPositive { parameter: "car_body_mass_kg", value: -1.0 })
    );
    assert!(matches!(
        bad(|p| p.primary_stiffness_n_m = 0.0),
        Some(VehicleError::NonPositive { parameter: "primary_stiffness_n_m", .. })
    ));
    assert!(matches!(
        bad(|p| p.secondary_damping_n_s_m = -5.0),
        Some(VehicleError::Negative { parameter: "secondary_damping_n_s_m", .. })
    ));
    assert!(matches!(
        bad(|p| p.half_wheelbase_m = 7.0),
        Some(VehicleError::Geometry { parameter: "half_wheelbase_m", .. })
    ));
    assert!(matches!(
        bad(|p| p.car_length_m = 14.0),
        Some(VehicleError::Geometry { parameter: "car_length_m", .. })
    ));
    let p = CarParams { secondary_half_spacing_m: f64::NAN, ..CarParams::default() };
    assert!(matches!(
        TrainModel::uniform(p, 6),
        Err(VehicleError::NonPositive { parameter: "secondary_half_spacing_m", .. })
    ));
    assert!(matches!(
        paper_car().static_wheel_loads_n(0.0),
        Err(VehicleError::NonPositive { parameter: "g_m_s2", .. })
    ));
}

#[test]
fn six_car_train_is_block_diagonal_with_paper_wheel_positions() {
    let train = TrainModel::uniform(CarParams::default(), 6).expect("valid");
    assert_eq!(train.n_wheels(), 48);
    let wheels = train.wheels();
    let ys: Vec<f64> = wheels.iter().step_by(2).take(8).map(|w| w.y_m).collect();
    let want = [7.4, 5.2, -5.2, -7.4, -11.6, -13.8, -24.2, -26.4];
    for (g, w) in ys.iter().zip(want) {
        assert!((g - w).abs() < 1e-12, "{ys:?}");
    }
    assert_eq!(wheels[1].side, RailSide::Right);
    assert!((wheels[1].lateral_m + 0.7465).abs() < 1e-15);
    assert_eq!((wheels[47].car, wheels[47].wheelset), (5, 3));
    assert!((train.car_centres_m()[5] + 95.0).abs() < 1e-12);
    let w = 2.0 * PI * 12.0;
    let a = train.wheel_receptance(w).expect("finite");
    let block = paper_car().wheel_receptance(w).expect("finite");
    for i in 0..48 {
        for j in 0..48 {
            let want = if i / 8 == j / 8 { block[(i % 8, j % 8)] } else { C64::new(0.0, 0.0) };
            assert_eq!(a[(i, j)], want, "({i},{j})");
        }
    }
    let loads = train.static_wheel_loads_n(9.81).expect("g");
    assert_eq!(loads.len(), 48);
    let total: f64 = loads.iter().sum();
    assert!((total - 6.0 * 57_000.0 * 9.81).abs() < 1e-6 * total);
}

#[test]
fn mixed_train_keeps_each_car_block() {
    let light = CarParams { car_body_mass_kg: 2.0e4, car_length_m: 22.0, ..CarParams::default() };
    let train = TrainModel::new(vec![CarParams::default(), light.clone()]).expect("valid");
    assert!((train.car_centres_m()[1] + 20.5).abs() < 1e-12);
    let w = 2.0 * PI * 1.0;
    let a = train.wheel_receptance(w).expect("finite");
    let b = Car::new(light).expect("valid").wheel_receptance(w).expect("finite");
    assert_eq!(a[(8, 8)], b[(0, 0)]);
    assert!((a[(0, 0)] - a[(8, 8)]).norm() > 1e-3 * a[(0, 0)].norm());
}
