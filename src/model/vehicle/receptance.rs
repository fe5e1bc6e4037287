//! The car's frequency response: the dynamic stiffness D(ω) = K + iωC − ω²M, the DOF
//! receptance A_c = D⁻¹ (paper Eq. 2) and the wheel receptance A_wheel = T·A_c·Tᵀ at the 8
//! contact points (paper Eq. 3, track-model §5.3).
//!
//! Signs (track-model §1): a contact force F (N) is positive in compression, i.e. it pushes the
//! wheel **up**, and wheel displacements (m) are positive **down**, so U_wheel = −A_wheel·F. For
//! ω > 0 and the e^{+iωt} convention the damped receptance has −Im A_wheel positive
//! semi-definite (the car absorbs power). ω may be negative (A(−ω) = A(ω)*), never zero: the free
//! car has five rigid-body/mechanism modes (see [`super::ModalSummary`]) and A diverges like
//! 1/ω² as ω → 0.

use super::car::Car;
use super::dynamic_stiffness::{dynamic_stiffness, point_receptance, solve};
use super::error::{check_omega, VehicleError};
use crate::model::C64;
use faer::Mat;

impl Car {
    /// D(ω) = K + iωC − ω²M (17 × 17), ω in rad/s.
    pub fn dynamic_stiffness(&self, omega_rad_s: f64) -> Result<Mat<C64>, VehicleError> {
        check_omega(omega_rad_s)?;
        let m = &self.matrices();
        Ok(dynamic_stiffness(&m.mass, &m.damping, &m.stiffness, omega_rad_s))
    }

    /// DOF receptance A_c(ω) = D(ω)⁻¹ (17 × 17): DOF displacement (m or rad, down/front-down/
    /// left-down positive) per unit generalised force along the DOF (N or N·m). Errors on ω = 0,
    /// non-finite ω and a singular D.
    pub fn dof_receptance(&self, omega_rad_s: f64) -> Result<Mat<C64>, VehicleError> {
        let d = self.dynamic_stiffness(omega_rad_s)?;
        let n = d.nrows();
        solve(&d, &Mat::identity(n, n), omega_rad_s)
    }

    /// Wheel receptance A_wheel(ω) = T·D(ω)⁻¹·Tᵀ (8 × 8, [`super::ContactPoint`] order), m/N:
    /// downward displacement of contact i per unit compressive contact force at contact j, so
    /// that U_wheel = −A_wheel·F. Errors on ω = 0, non-finite ω and a singular D.
    pub fn wheel_receptance(&self, omega_rad_s: f64) -> Result<Mat<C64>, VehicleError> {
        let m = &self.matrices();
        point_receptance(&m.mass, &m.damping, &m.stiffness, self.contact_map(), omega_rad_s)
    }
}
