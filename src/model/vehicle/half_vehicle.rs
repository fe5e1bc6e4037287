//! The 10-DOF pitch-plane half vehicle (one side) of track-model §5.1, assembled independently
//! from the reference's explicit matrix entries. It is the check of the 17-DOF car under
//! symmetric (in-phase left/right) loading, and of the clamped-wheel frequencies.
//!
//! State q = [z_c, θ_c, z_t1, θ_t1, z_t2, θ_t2, z_w1, z_w2, z_w3, z_w4]: z down positive, θ
//! positive when the front end goes down; bogie 1 at +b, its wheelsets at ±a. Per-side masses are
//! half the car's; the stiffnesses and dampings are those of one secondary spring and one axle
//! box. A contact force F_j (N, compression) pushes wheel j up, so z_w = −A_V·F with
//! A_V = [(K − ω²M + iωC)⁻¹]_ww (m/N).

use super::dynamic_stiffness::{point_receptance, undamped_modes};
use super::error::{non_negative, positive, VehicleError};
use super::params::CarParams;
use crate::model::C64;
use faer::Mat;
use std::f64::consts::PI;

/// Number of DOFs of the half vehicle.
pub const N_HALF_DOF: usize = 10;
/// Number of wheels of the half vehicle.
pub const N_HALF_WHEELS: usize = 4;

/// Per-side parameters of the half vehicle (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct HalfVehicleParams {
    /// Half body mass M_c/2, kg.
    pub body_mass_kg: f64,
    /// Half body pitch inertia J_c/2, kg·m².
    pub body_pitch_inertia_kg_m2: f64,
    /// Half bogie mass M_t/2, kg.
    pub bogie_mass_kg: f64,
    /// Half bogie pitch inertia J_t/2, kg·m².
    pub bogie_pitch_inertia_kg_m2: f64,
    /// Half wheelset mass M_w/2, kg.
    pub wheelset_mass_kg: f64,
    /// Secondary stiffness per side k_s, N/m.
    pub secondary_stiffness_n_m: f64,
    /// Secondary damping per side c_s, N·s/m.
    pub secondary_damping_n_s_m: f64,
    /// Primary stiffness per axle box k_p, N/m.
    pub primary_stiffness_n_m: f64,
    /// Primary damping per axle box c_p, N·s/m.
    pub primary_damping_n_s_m: f64,
    /// Half bogie spacing b, m.
    pub half_bogie_spacing_m: f64,
    /// Half wheelbase a, m.
    pub half_wheelbase_m: f64,
}

impl HalfVehicleParams {
    /// One side of a car: half its masses and pitch inertias, its per-spring suspension.
    pub fn from_car(p: &CarParams) -> Self {
        Self {
            body_mass_kg: p.car_body_mass_kg / 2.0,
            body_pitch_inertia_kg_m2: p.car_body_pitch_inertia_kg_m2 / 2.0,
            bogie_mass_kg: p.bogie_mass_kg / 2.0,
            bogie_pitch_inertia_kg_m2: p.bogie_pitch_inertia_kg_m2 / 2.0,
            wheelset_mass_kg: p.wheelset_mass_kg / 2.0,
            secondary_stiffness_n_m: p.secondary_stiffness_n_m,
            secondary_damping_n_s_m: p.secondary_damping_n_s_m,
            primary_stiffness_n_m: p.primary_stiffness_n_m,
            primary_damping_n_s_m: p.primary_damping_n_s_m,
            half_bogie_spacing_m: p.half_bogie_spacing_m,
            half_wheelbase_m: p.half_wheelbase_m,
        }
    }

    fn validate(&self) -> Result<(), VehicleError> {
        for (name, v) in [
            ("body_mass_kg", self.body_mass_kg),
            ("body_pitch_inertia_kg_m2", self.body_pitch_inertia_kg_m2),
            ("bogie_mass_kg", self.bogie_mass_kg),
            ("bogie_pitch_inertia_kg_m2", self.bogie_pitch_inertia_kg_m2),
            ("wheelset_mass_kg", self.wheelset_mass_kg),
            ("secondary_stiffness_n_m", self.secondary_stiffness_n_m),
            ("primary_stiffness_n_m", self.primary_stiffness_n_m),
            ("half_bogie_spacing_m", self.half_bogie_spacing_m),
            ("half_wheelbase_m", self.half_wheelbase_m),
        ] {
            positive(name, v)?;
        }
        non_negative("secondary_damping_n_s_m", self.secondary_damping_n_s_m)?;
        non_negative("primary_damping_n_s_m", self.primary_damping_n_s_m)
    }
}

/// The assembled half vehicle.
#[derive(Debug, Clone)]
pub struct HalfVehicle {
    mass: Mat<f64>,
    damping: Mat<f64>,
    stiffness: Mat<f64>,
    wheel_map: Mat<f64>,
}

/// The explicit §5.1 matrix for spring constant `ks` (secondary) and `kp` (primary); used for
/// both K (stiffnesses) and C (dampings).
fn explicit_matrix(ks: f64, kp: f64, b: f64, a: f64) -> Mat<f64> {
    let mut k = Mat::<f64>::zeros(N_HALF_DOF, N_HALF_DOF);
    let (w1, w2, w3, w4) = (6, 7, 8, 9);
    let mut set = |i: usize, j: usize, v: f64| {
        k[(i, j)] = v;
        k[(j, i)] = v;
    };
    set(0, 0, 2.0 * ks);
    set(1, 1, 2.0 * ks * b * b);
    set(0, 2, -ks);
    set(0, 4, -ks);
    set(1, 2, -ks * b);
    set(1, 4, ks * b);
    set(2, 2, ks + 2.0 * kp);
    set(4, 4, ks + 2.0 * kp);
    set(3, 3, 2.0 * kp * a * a);
    set(5, 5, 2.0 * kp * a * a);
    set(2, w1, -kp);
    set(2, w2, -kp);
    set(4, w3, -kp);
    set(4, w4, -kp);
    set(3, w1, -kp * a);
    set(5, w3, -kp * a);
    set(3, w2, kp * a);
    set(5, w4, kp * a);
    for w in [w1, w2, w3, w4] {
        set(w, w, kp);
    }
    k
}

impl HalfVehicle {
    /// Validates and assembles M, C, K from the explicit entries of track-model §5.1.
    pub fn new(p: &HalfVehicleParams) -> Result<Self, VehicleError> {
        p.validate()?;
        let (b, a) = (p.half_bogie_spacing_m, p.half_wheelbase_m);
        let stiffness = explicit_matrix(p.secondary_stiffness_n_m, p.primary_stiffness_n_m, b, a);
        let damping = explicit_matrix(p.secondary_damping_n_s_m, p.primary_damping_n_s_m, b, a);
        let diag = [
            p.body_mass_kg,
            p.body_pitch_inertia_kg_m2,
            p.bogie_mass_kg,
            p.bogie_pitch_inertia_kg_m2,
            p.bogie_mass_kg,
            p.bogie_pitch_inertia_kg_m2,
            p.wheelset_mass_kg,
            p.wheelset_mass_kg,
            p.wheelset_mass_kg,
            p.wheelset_mass_kg,
        ];
        let mass = Mat::from_fn(N_HALF_DOF, N_HALF_DOF, |i, j| if i == j { diag[i] } else { 0.0 });
        let wheel_map =
            Mat::from_fn(N_HALF_WHEELS, N_HALF_DOF, |i, j| if j == 6 + i { 1.0 } else { 0.0 });
        Ok(Self { mass, damping, stiffness, wheel_map })
    }

    /// The half vehicle of one side of `car`.
    pub fn from_car(car: &CarParams) -> Result<Self, VehicleError> {
        Self::new(&HalfVehicleParams::from_car(car))
    }

    /// Stiffness matrix K (10 × 10).
    pub fn stiffness(&self) -> &Mat<f64> {
        &self.stiffness
    }

    /// Wheel receptance A_V(ω) (4 × 4, wheels front to rear), m/N. Errors on ω = 0,
    /// non-finite ω and a singular dynamic stiffness.
    pub fn wheel_receptance(&self, omega_rad_s: f64) -> Result<Mat<C64>, VehicleError> {
        point_receptance(&self.mass, &self.damping, &self.stiffness, &self.wheel_map, omega_rad_s)
    }

    /// Undamped natural frequencies with the wheels clamped (the 6 body and bogie DOFs), Hz,
    /// ascending.
    pub fn clamped_frequencies_hz(&self) -> Result<Vec<f64>, VehicleError> {
        let n = 6;
        let k = Mat::from_fn(n, n, |i, j| self.stiffness[(i, j)]);
        let m: Vec<f64> = (0..n).map(|i| self.mass[(i, i)]).collect();
        Ok(undamped_modes(&k, &m, "half vehicle, clamped wheels")?
            .iter()
            .map(|mode| mode.omega_sq.max(0.0).sqrt() / (2.0 * PI))
            .collect())
    }
}
