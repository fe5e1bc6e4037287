//! The German (DB) low- and high-interference vertical-profile spectra (track-model §2.3):
//!
//! S_v(Ω) = A_v·Ω_c² / [(Ω² + Ω_r²)(Ω² + Ω_c²)]  in m²/(rad/m), A_v in m²·rad/m, Ω in rad/m,
//! Ω_c = 0.8246, Ω_r = 0.0206 rad/m; low A_v = 4.032e-7, high A_v = 1.080e-6 m²·rad/m.
//! Treated as one-sided, like the FRA form it is compared with in the reference.

use super::spectrum::Spectrum;

/// Ω_c of the German spectra, rad/m.
pub const GERMAN_OMEGA_C_RAD_M: f64 = 0.8246;
/// Ω_r of the German spectra, rad/m.
pub const GERMAN_OMEGA_R_RAD_M: f64 = 0.0206;

/// Interference level of the German spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GermanLevel {
    /// Low interference, A_v = 4.032e-7 m²·rad/m.
    Low,
    /// High interference, A_v = 1.080e-6 m²·rad/m.
    High,
}

impl GermanLevel {
    /// A_v in m²·rad/m.
    pub fn a_v_m2_rad_m(self) -> f64 {
        match self {
            GermanLevel::Low => 4.032e-7,
            GermanLevel::High => 1.080e-6,
        }
    }
}

/// German vertical-profile spectrum, one-sided, m²/(rad/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GermanVertical {
    /// Interference level.
    pub level: GermanLevel,
}

impl GermanVertical {
    /// The spectrum at `level`.
    pub fn new(level: GermanLevel) -> GermanVertical {
        GermanVertical { level }
    }
}

impl Spectrum for GermanVertical {
    fn psd(&self, omega_rad_m: f64) -> f64 {
        if omega_rad_m.is_nan() || omega_rad_m <= 0.0 {
            return 0.0;
        }
        let w2 = omega_rad_m * omega_rad_m;
        let c2 = GERMAN_OMEGA_C_RAD_M * GERMAN_OMEGA_C_RAD_M;
        let r2 = GERMAN_OMEGA_R_RAD_M * GERMAN_OMEGA_R_RAD_M;
        self.level.a_v_m2_rad_m() * c2 / ((w2 + r2) * (w2 + c2))
    }
}
