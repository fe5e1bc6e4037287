//! The static wheel loads P0: the moving constant loads that are the separate ω_F = 0 term of
//! the paper's Eq. 17 (track-model §1). They never come from the receptance, which is singular at
//! ω = 0.
//!
//! The car is symmetric fore–aft and left–right, so statics alone splits its weight equally:
//! each wheel carries g·(M_c/8 + M_t/4 + M_w/2) = g·M_car/8 (N). With the paper's masses and
//! g = 9.81 m/s² that is 69.9 kN against the stated P0 = 70 kN (track-model §7.6).

use super::car::Car;
use super::dof::N_CAR_CONTACTS;
use super::error::{positive, VehicleError};

/// Gravitational acceleration used by the paper's consistency check M·g/8 = P0, m/s².
pub const GRAVITY_M_S2: f64 = 9.81;

impl Car {
    /// Static compressive contact force at each of the 8 contact points
    /// ([`super::ContactPoint`] order), N, for gravitational acceleration `g_m_s2` (m/s²,
    /// positive).
    pub fn static_wheel_loads_n(&self, g_m_s2: f64) -> Result<[f64; N_CAR_CONTACTS], VehicleError> {
        positive("g_m_s2", g_m_s2)?;
        let p = self.params();
        let per_wheel =
            g_m_s2 * (p.car_body_mass_kg / 8.0 + p.bogie_mass_kg / 4.0 + p.wheelset_mass_kg / 2.0);
        Ok([per_wheel; N_CAR_CONTACTS])
    }

    /// Static axle load (both wheels of one wheelset), N.
    pub fn static_axle_load_n(&self, g_m_s2: f64) -> Result<f64, VehicleError> {
        positive("g_m_s2", g_m_s2)?;
        Ok(g_m_s2 * self.params().car_mass_kg() / 4.0)
    }
}
