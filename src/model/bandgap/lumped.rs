//! The lumped local-resonance estimate of the anti-plane gap of a coated-cylinder cell
//! (ground-and-piles §4.3): the rubber sleeve as a shear spring k = 2πμ_s/ln(r2/r1) per metre
//! under the rigid core mass m_c = ρ_c·π·r1², giving f0 = √(k/m_c)/2π (the lower edge), and
//! the mass-in-mass upper edge f_up = f0·√(1 + m_c/m_matrix). Variants add one third of the
//! sleeve mass to the core (a spring's consistent share) for f0, and count the sleeve in the
//! matrix mass for f_up. A check for the finite-element solver, not a design tool.

use std::f64::consts::PI;

/// Lumped gap edges, Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LumpedGap {
    /// f0 with the bare core mass.
    pub lower_hz: f64,
    /// f0 with one third of the sleeve mass added to the core.
    pub lower_with_sleeve_hz: f64,
    /// Mass-in-mass upper edge with the matrix = soil only.
    pub upper_hz: f64,
    /// Upper edge with the sleeve counted in the matrix mass (ground-and-piles §4.3).
    pub upper_with_sleeve_hz: f64,
    /// Sleeve stiffness per metre of pile, N/m².
    pub stiffness_n_m2: f64,
    pub core_mass_kg_m: f64,
    pub matrix_mass_kg_m: f64,
}

/// Estimate for cell side a, radii r1 < r2, sleeve shear modulus μ_s and densities.
pub fn lumped_gap(
    a: f64,
    r1: f64,
    r2: f64,
    mu_s: f64,
    rho_core: f64,
    rho_sleeve: f64,
    rho_soil: f64,
) -> LumpedGap {
    let k = 2.0 * PI * mu_s / (r2 / r1).ln();
    let mc = rho_core * PI * r1 * r1;
    let ms = rho_sleeve * PI * (r2 * r2 - r1 * r1);
    let mm = rho_soil * (a * a - PI * r2 * r2);
    let f = |kk: f64, m: f64| (kk / m).sqrt() / (2.0 * PI);
    let f0 = f(k, mc);
    let f0s = f(k, mc + ms / 3.0);
    LumpedGap {
        lower_hz: f0,
        lower_with_sleeve_hz: f0s,
        upper_hz: f0 * (1.0 + mc / mm).sqrt(),
        upper_with_sleeve_hz: f0 * (1.0 + mc / (mm + ms)).sqrt(),
        stiffness_n_m2: k,
        core_mass_kg_m: mc,
        matrix_mass_kg_m: mm,
    }
}
