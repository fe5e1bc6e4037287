//! The car's undamped modal summary: natural frequencies of the free car (wheels unsupported,
//! with its rigid-body and mechanism modes) and of the car with its wheelsets clamped
//! (track-model §5.1, §5.2, §11.9).
//!
//! Both come from the generalised eigenproblem K·φ = ω²·M·φ; M is diagonal and positive, so it is
//! solved exactly as the symmetric problem M^{-1/2}·K·M^{-1/2} (faer self-adjoint EVD). The free
//! car has **five** zero-frequency modes: body bounce, pitch and roll of the whole car, and each
//! bogie pitching with its two wheelsets in anti-phase bounce (the 10-DOF half vehicle of §5.1
//! has four: no roll). They make A_wheel ~ −T·Φ₀·Φ₀ᵀ·Tᵀ/ω² as ω → 0.

use super::car::Car;
use super::dof::{idx, CarDof, N_CAR_DOF};
use super::dynamic_stiffness::{undamped_modes, RawMode};
use super::error::VehicleError;
use faer::Mat;
use std::f64::consts::PI;

/// Eigenvalues below this fraction of the largest one count as rigid-body (zero) modes.
const RIGID_RELATIVE_TOLERANCE: f64 = 1e-9;

/// One undamped mode of the car.
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Natural frequency, Hz (exactly 0 for a rigid-body or mechanism mode).
    pub frequency_hz: f64,
    /// Mass-normalised shape (φᵀMφ = 1) over all 17 DOFs in [`CarDof`] order; the wheelset
    /// entries are zero for a clamped-wheel mode.
    pub shape: Vec<f64>,
    /// The DOF holding the largest share of the mode's kinetic energy (first one on a tie).
    pub dominant: CarDof,
}

/// Undamped natural frequencies of one car.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalSummary {
    /// The 17 modes of the free car (no wheel–rail contact), ascending.
    pub free: Vec<Mode>,
    /// Number of zero-frequency (rigid-body and mechanism) modes of the free car; 5 for a
    /// valid car.
    pub n_rigid_body: usize,
    /// The 9 modes with all wheelset DOFs fixed ("clamped wheels"), ascending.
    pub clamped: Vec<Mode>,
}

fn to_modes(raw: Vec<RawMode>, dofs: &[CarDof], mass_diag: &[f64]) -> (Vec<Mode>, usize) {
    let max = raw.iter().map(|m| m.omega_sq.abs()).fold(0.0, f64::max);
    let mut n_rigid = 0;
    let modes = raw
        .into_iter()
        .map(|m| {
            let rigid = m.omega_sq < RIGID_RELATIVE_TOLERANCE * max;
            if rigid {
                n_rigid += 1;
            }
            let frequency_hz = if rigid { 0.0 } else { m.omega_sq.sqrt() / (2.0 * PI) };
            let mut shape = vec![0.0; N_CAR_DOF];
            let mut dominant = dofs[0];
            let mut best = f64::NEG_INFINITY;
            for ((dof, &v), &mass) in dofs.iter().zip(&m.shape).zip(mass_diag) {
                if let Some(i) = dof.index() {
                    shape[i] = v;
                }
                let energy = mass * v * v;
                if energy > best {
                    best = energy;
                    dominant = *dof;
                }
            }
            Mode { frequency_hz, shape, dominant }
        })
        .collect();
    (modes, n_rigid)
}

impl Car {
    /// The free-car and clamped-wheel undamped modes.
    pub fn modal_summary(&self) -> Result<ModalSummary, VehicleError> {
        let m = self.matrices();
        let all = CarDof::all();
        let mass_diag: Vec<f64> = (0..N_CAR_DOF).map(|i| m.mass[(i, i)]).collect();
        let raw = undamped_modes(&m.stiffness, &mass_diag, "free car")?;
        let (free, n_rigid_body) = to_modes(raw, &all, &mass_diag);

        let n = idx::FIRST_WHEELSET;
        let k_clamped = Mat::from_fn(n, n, |i, j| m.stiffness[(i, j)]);
        let raw = undamped_modes(&k_clamped, &mass_diag[..n], "clamped wheels")?;
        let (clamped, _) = to_modes(raw, &all[..n], &mass_diag[..n]);
        Ok(ModalSummary { free, n_rigid_body, clamped })
    }
}
