//! The US FRA vertical-profile irregularity spectrum, classes 1–6, in the form used in the
//! Chinese literature and hence by the paper (track-model §2.1):
//!
//! S_v(Ω) = k·A_v·Ω_c² / [Ω²(Ω² + Ω_c²)]  in cm²/(rad/m) with A_v in cm²·rad/m and Ω, Ω_c in
//! rad/m; multiplied by 1e-4 to give m²/(rad/m). k = 0.25. One-sided (σ² = ∫₀^∞ S dΩ). The fit
//! is defined for wavelengths 1.524–304.8 m; shorter wavelengths are an extrapolation.

use super::error::{positive, IrregularityError};
use super::spectrum::Spectrum;

/// cm² → m².
pub const CM2_TO_M2: f64 = 1e-4;

/// The usual FRA "safety factor" k.
pub const FRA_K: f64 = 0.25;

/// Shortest wavelength of the FRA fit, m (5 ft = 1.524 m).
pub const FRA_MIN_WAVELENGTH_M: f64 = 1.524;
/// Longest wavelength of the FRA fit, m (1000 ft = 304.8 m).
pub const FRA_MAX_WAVELENGTH_M: f64 = 304.8;

/// One row of the FRA table (track-model §2.1). A in cm²·rad/m, Ω in rad/m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FraClassRow {
    /// Class 1–6.
    pub class: u32,
    /// Vertical-profile roughness constant A_v, cm²·rad/m.
    pub a_v_cm2_rad_m: f64,
    /// Alignment roughness constant A_a, cm²·rad/m (classes 1–4 unverified).
    pub a_a_cm2_rad_m: f64,
    /// Cross-level break wavenumber Ω_s, rad/m (classes 1–4 unverified).
    pub omega_s_rad_m: f64,
    /// Cut-off wavenumber Ω_c, rad/m.
    pub omega_c_rad_m: f64,
}

/// The FRA table, classes 1–6 (track-model §2.1).
pub const FRA_TABLE: [FraClassRow; 6] = [
    FraClassRow {
        class: 1,
        a_v_cm2_rad_m: 1.2107,
        a_a_cm2_rad_m: 3.3634,
        omega_s_rad_m: 0.6046,
        omega_c_rad_m: 0.8245,
    },
    FraClassRow {
        class: 2,
        a_v_cm2_rad_m: 1.0181,
        a_a_cm2_rad_m: 1.2107,
        omega_s_rad_m: 0.9308,
        omega_c_rad_m: 0.8245,
    },
    FraClassRow {
        class: 3,
        a_v_cm2_rad_m: 0.6816,
        a_a_cm2_rad_m: 0.4128,
        omega_s_rad_m: 0.8520,
        omega_c_rad_m: 0.8245,
    },
    FraClassRow {
        class: 4,
        a_v_cm2_rad_m: 0.5376,
        a_a_cm2_rad_m: 0.3027,
        omega_s_rad_m: 1.1312,
        omega_c_rad_m: 0.8245,
    },
    FraClassRow {
        class: 5,
        a_v_cm2_rad_m: 0.2095,
        a_a_cm2_rad_m: 0.0762,
        omega_s_rad_m: 0.8209,
        omega_c_rad_m: 0.8245,
    },
    FraClassRow {
        class: 6,
        a_v_cm2_rad_m: 0.0339,
        a_a_cm2_rad_m: 0.0339,
        omega_s_rad_m: 0.4380,
        omega_c_rad_m: 0.8245,
    },
];

/// The table row of FRA class `class` (1–6).
pub fn fra_class_row(class: u32) -> Result<FraClassRow, IrregularityError> {
    FRA_TABLE
        .iter()
        .copied()
        .find(|r| r.class == class)
        .ok_or(IrregularityError::UnknownFraClass { class })
}

/// FRA vertical-profile spectrum S_v(Ω), one-sided, m²/(rad/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FraVertical {
    class: u32,
    k: f64,
    a_v_cm2_rad_m: f64,
    omega_c_rad_m: f64,
}

impl FraVertical {
    /// Class `class` (1–6) with k = 0.25 and the table constants.
    pub fn class(class: u32) -> Result<FraVertical, IrregularityError> {
        let row = fra_class_row(class)?;
        Ok(FraVertical {
            class,
            k: FRA_K,
            a_v_cm2_rad_m: row.a_v_cm2_rad_m,
            omega_c_rad_m: row.omega_c_rad_m,
        })
    }

    /// The same class with another factor k (0.25–1.0 is quoted); `k` must be > 0.
    pub fn with_k(self, k: f64) -> Result<FraVertical, IrregularityError> {
        Ok(FraVertical { k: positive("k", k)?, ..self })
    }

    /// FRA class (1–6).
    pub fn class_number(&self) -> u32 {
        self.class
    }
    /// Factor k (dimensionless).
    pub fn k(&self) -> f64 {
        self.k
    }
    /// A_v in cm²·rad/m (the table's unit).
    pub fn a_v_cm2_rad_m(&self) -> f64 {
        self.a_v_cm2_rad_m
    }
    /// A_v in m²·rad/m (table value × 1e-4).
    pub fn a_v_m2_rad_m(&self) -> f64 {
        self.a_v_cm2_rad_m * CM2_TO_M2
    }
    /// Ω_c in rad/m.
    pub fn omega_c_rad_m(&self) -> f64 {
        self.omega_c_rad_m
    }

    /// S_v(Ω) in the table's unit cm²/(rad/m).
    pub fn psd_cm2_rad_m(&self, omega_rad_m: f64) -> f64 {
        if omega_rad_m.is_nan() || omega_rad_m <= 0.0 {
            return 0.0;
        }
        let w2 = omega_rad_m * omega_rad_m;
        let c2 = self.omega_c_rad_m * self.omega_c_rad_m;
        self.k * self.a_v_cm2_rad_m * c2 / (w2 * (w2 + c2))
    }
}

impl Spectrum for FraVertical {
    /// S_v(Ω) in m²/(rad/m): the cm² form × 1e-4.
    fn psd(&self, omega_rad_m: f64) -> f64 {
        self.psd_cm2_rad_m(omega_rad_m) * CM2_TO_M2
    }
}
