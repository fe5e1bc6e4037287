//! An isotropic linear-elastic material given by (E, ν, ρ), shared by the tunnel, the track bed
//! and the piles, with the wave speeds and moduli that follow from it. Wave speeds "as printed"
//! are carried only so that `config` can check them against (E, ν, ρ).

/// A linear-elastic isotropic material. Read from (E, ν, ρ), or from (Vs, Vp, ρ) when E and ν
/// are both absent (a missing primary is NaN until validation reports it).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν, in (0, 0.5).
    pub poisson_ratio: f64,
    /// Density ρ, kg/m³.
    pub density_kg_m3: f64,
    /// Shear-wave speed as printed in the source, m/s (checked only).
    pub shear_wave_velocity_m_s: Option<f64>,
    /// P-wave speed as printed in the source, m/s (checked only).
    pub p_wave_velocity_m_s: Option<f64>,
}

/// (E, ν) from (Vs, Vp, ρ): G = ρ·Vs², ν = (Vp² − 2Vs²)/(2(Vp² − Vs²)), E = 2G(1 + ν).
/// Non-physical speeds (Vp ≤ √2·Vs gives ν ≤ 0) come out as such and fail validation.
pub fn e_nu_from_velocities(vs: f64, vp: f64, rho: f64) -> (f64, f64) {
    let (s2, p2) = (vs * vs, vp * vp);
    let nu = (p2 - 2.0 * s2) / (2.0 * (p2 - s2));
    (2.0 * rho * s2 * (1.0 + nu), nu)
}

/// G = E/(2(1+ν)).
pub fn shear_modulus(e: f64, nu: f64) -> f64 {
    e / (2.0 * (1.0 + nu))
}

/// M = E(1−ν)/((1+ν)(1−2ν)), the P-wave (constrained) modulus.
pub fn constrained_modulus(e: f64, nu: f64) -> f64 {
    e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu))
}

impl Material {
    /// Shear modulus G = E/(2(1+ν)), Pa.
    pub fn shear_modulus_pa(&self) -> f64 {
        shear_modulus(self.youngs_modulus_pa, self.poisson_ratio)
    }
    /// Shear-wave speed from (E, ν, ρ), m/s.
    pub fn vs_m_s(&self) -> f64 {
        (self.shear_modulus_pa() / self.density_kg_m3).sqrt()
    }
    /// P-wave speed from (E, ν, ρ), m/s.
    pub fn vp_m_s(&self) -> f64 {
        (constrained_modulus(self.youngs_modulus_pa, self.poisson_ratio) / self.density_kg_m3)
            .sqrt()
    }
}
