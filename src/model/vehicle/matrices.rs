//! Assembly of the 17 × 17 mass, damping and stiffness matrices of one car from its suspension
//! elements (paper Eq. 1).
//!
//! Each vertical spring–damper adds k·e·eᵀ to K and c·e·eᵀ to C, where e is its elongation in
//! terms of the DOFs (track-model §5.1). For the secondary spring of bogie j on side s
//! (lateral sign s = ±1) e = (z_c + y_j·θ_c + s·b2·φ_c) − (z_tj + s·b2·φ_tj); for the primary
//! spring of wheelset k (in bogie j, at offset y_k = ±a from the bogie centre) on side s
//! e = (z_tj + y_k·θ_tj + s·b1·φ_tj) − (z_wk + s·b1·φ_wk). There are 4 secondary and 8 primary
//! springs. The mass matrix is diagonal (DOFs at the centres of mass).

use super::dof::{
    bogie_offset_m, idx, wheelset_offset_in_bogie_m, RailSide, N_BOGIES, N_CAR_DOF, N_WHEELSETS,
};
use super::params::CarParams;
use faer::Mat;

/// The real matrices of one car, each 17 × 17 in [`super::CarDof`] order.
#[derive(Debug, Clone)]
pub struct CarMatrices {
    /// Mass matrix M (kg for bounce, kg·m² for roll and pitch rows), diagonal.
    pub mass: Mat<f64>,
    /// Viscous damping matrix C (N·s/m, N·s, N·m·s per rad as the DOF units combine).
    pub damping: Mat<f64>,
    /// Stiffness matrix K (N/m, N, N·m/rad as the DOF units combine).
    pub stiffness: Mat<f64>,
}

/// A sparse elongation vector: (DOF index, coefficient).
type Elongation = [(usize, f64); 5];

fn add_element(m: &mut Mat<f64>, e: &Elongation, value: f64) {
    for &(i, ei) in e {
        for &(j, ej) in e {
            m[(i, j)] += value * ei * ej;
        }
    }
}

impl CarMatrices {
    /// Assembles M, C and K. The parameters are assumed validated ([`CarParams::validate`]).
    pub fn assemble(p: &CarParams) -> Self {
        let mut mass = Mat::<f64>::zeros(N_CAR_DOF, N_CAR_DOF);
        let mut damping = Mat::<f64>::zeros(N_CAR_DOF, N_CAR_DOF);
        let mut stiffness = Mat::<f64>::zeros(N_CAR_DOF, N_CAR_DOF);

        mass[(idx::BODY_Z, idx::BODY_Z)] = p.car_body_mass_kg;
        mass[(idx::BODY_ROLL, idx::BODY_ROLL)] = p.car_body_roll_inertia_kg_m2;
        mass[(idx::BODY_PITCH, idx::BODY_PITCH)] = p.car_body_pitch_inertia_kg_m2;
        for j in 0..N_BOGIES {
            mass[(idx::bogie_z(j), idx::bogie_z(j))] = p.bogie_mass_kg;
            mass[(idx::bogie_roll(j), idx::bogie_roll(j))] = p.bogie_roll_inertia_kg_m2;
            mass[(idx::bogie_pitch(j), idx::bogie_pitch(j))] = p.bogie_pitch_inertia_kg_m2;
        }
        for k in 0..N_WHEELSETS {
            mass[(idx::wheelset_z(k), idx::wheelset_z(k))] = p.wheelset_mass_kg;
            mass[(idx::wheelset_roll(k), idx::wheelset_roll(k))] = p.wheelset_roll_inertia_kg_m2;
        }

        let b2 = p.secondary_half_spacing_m;
        let b1 = p.primary_half_spacing_m;
        for side in RailSide::BOTH {
            let s = side.sign();
            for j in 0..N_BOGIES {
                let e: Elongation = [
                    (idx::BODY_Z, 1.0),
                    (idx::BODY_PITCH, bogie_offset_m(p, j)),
                    (idx::BODY_ROLL, s * b2),
                    (idx::bogie_z(j), -1.0),
                    (idx::bogie_roll(j), -s * b2),
                ];
                add_element(&mut stiffness, &e, p.secondary_stiffness_n_m);
                add_element(&mut damping, &e, p.secondary_damping_n_s_m);
            }
            for k in 0..N_WHEELSETS {
                let j = k / 2;
                let e: Elongation = [
                    (idx::bogie_z(j), 1.0),
                    (idx::bogie_pitch(j), wheelset_offset_in_bogie_m(p, k)),
                    (idx::bogie_roll(j), s * b1),
                    (idx::wheelset_z(k), -1.0),
                    (idx::wheelset_roll(k), -s * b1),
                ];
                add_element(&mut stiffness, &e, p.primary_stiffness_n_m);
                add_element(&mut damping, &e, p.primary_damping_n_s_m);
            }
        }
        Self { mass, damping, stiffness }
    }
}
