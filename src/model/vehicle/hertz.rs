//! The linearised Hertz wheel–rail contact stiffness (paper §2.1, track-model §6.1).
//!
//! The Hertz law δ = G·P^{2/3} (δ in m, P in N, G in m/N^{2/3}) linearised at the static load P0
//! gives k_H = dP/dδ = (3/2)·G^{−3/2}·δ0^{1/2} = 3·P0^{1/3}/(2G) = 1.5·P0/δ0 (N/m). With the
//! paper's G = 5.147e-8 m/N^{2/3} and P0 = 7e4 N: δ0 = 87.42 µm and k_H = 1.20107e9 N/m.

use super::error::{positive, VehicleError};

/// The paper's wheel–rail contact constant G (Table 3), m/N^{2/3}.
pub const PAPER_CONTACT_CONSTANT_M_N23: f64 = 5.147e-8;

/// Linearised Hertz stiffness k_H = 3·P0^{1/3}/(2G), N/m, for the static wheel load `p0_n` (N)
/// and the contact constant `g_coefficient` G (m/N^{2/3}). The plain formula: non-positive inputs
/// give a meaningless value (NaN, ∞ or ≤ 0); use [`hertz_stiffness_checked`] to reject them.
pub fn hertz_stiffness(p0_n: f64, g_coefficient: f64) -> f64 {
    1.5 * p0_n.cbrt() / g_coefficient
}

/// [`hertz_stiffness`] with both inputs required positive and finite.
pub fn hertz_stiffness_checked(p0_n: f64, g_coefficient: f64) -> Result<f64, VehicleError> {
    positive("p0_n", p0_n)?;
    positive("g_coefficient", g_coefficient)?;
    Ok(hertz_stiffness(p0_n, g_coefficient))
}

/// Static Hertz compression δ0 = G·P0^{2/3}, m, for `p0_n` (N) and G (m/N^{2/3}).
pub fn hertz_compression(p0_n: f64, g_coefficient: f64) -> f64 {
    g_coefficient * p0_n.cbrt().powi(2)
}
