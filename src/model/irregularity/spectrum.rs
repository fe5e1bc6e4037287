//! The spatial-spectrum abstraction: the [`Spectrum`] trait every irregularity spectrum
//! implements, and [`SpectrumModel`], the closed enum of the spectra this module provides.
//!
//! **One-sided convention** (track-model §2.1): S(Ω) is the one-sided spatial PSD in
//! m²/(rad/m) over the spatial angular frequency Ω > 0 in rad/m, so the variance is
//! σ² = ∫₀^∞ S(Ω) dΩ. The two-sided density over −∞ < Ω < ∞ would be S/2. This is the
//! convention under which the paper's amplitude √(2S·ΔΩ) (Eq. 8) gives the variance S·ΔΩ per
//! component.

use super::combined::Combined;
use super::fra::FraVertical;
use super::german::GermanVertical;
use super::measured::MeasuredRoughness;

/// A one-sided spatial irregularity PSD.
pub trait Spectrum: std::fmt::Debug + Send + Sync {
    /// One-sided spatial PSD S(Ω) in m²/(rad/m) at the spatial angular frequency
    /// `omega_rad_m` = 2π/λ in rad/m. Must be ≥ 0; defined for Ω > 0 (returns 0 for Ω ≤ 0 or
    /// NaN).
    fn psd(&self, omega_rad_m: f64) -> f64;

    /// Wavenumbers (rad/m) at which `psd` is discontinuous (band edges, switch-over points), in
    /// any order. Quadrature splits there. Smooth spectra return none.
    fn breakpoints_rad_m(&self) -> Vec<f64> {
        Vec::new()
    }

    /// The wavenumber range (rad/m) outside which `psd` is zero: (lower, upper). Analytic fits
    /// return (0, ∞) even where they are extrapolations.
    fn support_rad_m(&self) -> (f64, f64) {
        (0.0, f64::INFINITY)
    }
}

/// The spectra this module provides, as one value (what a configuration selects).
#[derive(Debug, Clone, PartialEq)]
pub enum SpectrumModel {
    /// FRA vertical profile, classes 1–6 (track-model §2.1).
    Fra(FraVertical),
    /// German low/high-interference vertical profile (track-model §2.3).
    German(GermanVertical),
    /// Measured short-wave rail roughness from one-third-octave wavelength-band levels.
    Measured(MeasuredRoughness),
    /// Long-wave spectrum above, short-wave spectrum below a switch-over wavelength.
    Combined(Combined),
}

impl SpectrumModel {
    fn inner(&self) -> &dyn Spectrum {
        match self {
            SpectrumModel::Fra(s) => s,
            SpectrumModel::German(s) => s,
            SpectrumModel::Measured(s) => s,
            SpectrumModel::Combined(s) => s,
        }
    }
}

impl Spectrum for SpectrumModel {
    fn psd(&self, omega_rad_m: f64) -> f64 {
        self.inner().psd(omega_rad_m)
    }
    fn breakpoints_rad_m(&self) -> Vec<f64> {
        self.inner().breakpoints_rad_m()
    }
    fn support_rad_m(&self) -> (f64, f64) {
        self.inner().support_rad_m()
    }
}

impl From<FraVertical> for SpectrumModel {
    fn from(s: FraVertical) -> Self {
        SpectrumModel::Fra(s)
    }
}
impl From<GermanVertical> for SpectrumModel {
    fn from(s: GermanVertical) -> Self {
        SpectrumModel::German(s)
    }
}
impl From<MeasuredRoughness> for SpectrumModel {
    fn from(s: MeasuredRoughness) -> Self {
        SpectrumModel::Measured(s)
    }
}
impl From<Combined> for SpectrumModel {
    fn from(s: Combined) -> Self {
        SpectrumModel::Combined(s)
    }
}
