//! A combined spectrum: the long-wave spectrum (e.g. an FRA class) for wavelengths longer than
//! a switch-over wavelength λ_s, the short-wave spectrum (e.g. a measured roughness) for
//! wavelengths up to λ_s. Hard switch at Ω_s = 2π/λ_s (no overlap, no double counting).

use super::error::{positive, IrregularityError};
use super::spectrum::{Spectrum, SpectrumModel};
use std::f64::consts::TAU;

/// Long-wave part for λ > λ_s, short-wave part for λ ≤ λ_s; one-sided, m²/(rad/m).
#[derive(Debug, Clone, PartialEq)]
pub struct Combined {
    long: Box<SpectrumModel>,
    short: Box<SpectrumModel>,
    switch_wavelength_m: f64,
}

impl Combined {
    /// Combines `long` and `short` at `switch_wavelength_m` (m, > 0). Errors when the short
    /// part does not reach up to λ_s or the long part does not reach down to it (the combined
    /// spectrum would have a hole).
    pub fn new(
        long: SpectrumModel,
        short: SpectrumModel,
        switch_wavelength_m: f64,
    ) -> Result<Combined, IrregularityError> {
        let ls = positive("switch_wavelength_m", switch_wavelength_m)?;
        let omega_s = TAU / ls;
        let tol = 1e-9 * omega_s;
        let (s_lo, s_hi) = short.support_rad_m();
        if s_lo > omega_s + tol || s_hi <= omega_s {
            return Err(IrregularityError::SwitchOutsideCoverage {
                switch_wavelength_m: ls,
                part: "short",
                min_m: TAU / s_hi,
                max_m: TAU / s_lo,
            });
        }
        let (l_lo, l_hi) = long.support_rad_m();
        if l_lo >= omega_s || l_hi < omega_s - tol {
            return Err(IrregularityError::SwitchOutsideCoverage {
                switch_wavelength_m: ls,
                part: "long",
                min_m: TAU / l_hi,
                max_m: TAU / l_lo,
            });
        }
        Ok(Combined { long: Box::new(long), short: Box::new(short), switch_wavelength_m: ls })
    }
    /// The long-wave part.
    pub fn long(&self) -> &SpectrumModel {
        &self.long
    }
    /// The short-wave part.
    pub fn short(&self) -> &SpectrumModel {
        &self.short
    }
    /// Switch-over wavelength λ_s, m.
    pub fn switch_wavelength_m(&self) -> f64 {
        self.switch_wavelength_m
    }
    /// Switch-over wavenumber Ω_s = 2π/λ_s, rad/m.
    pub fn switch_omega_rad_m(&self) -> f64 {
        TAU / self.switch_wavelength_m
    }
}

impl Spectrum for Combined {
    fn psd(&self, omega_rad_m: f64) -> f64 {
        if omega_rad_m < self.switch_omega_rad_m() {
            self.long.psd(omega_rad_m)
        } else {
            self.short.psd(omega_rad_m)
        }
    }
    fn breakpoints_rad_m(&self) -> Vec<f64> {
        let s = self.switch_omega_rad_m();
        let mut v: Vec<f64> =
            self.long.breakpoints_rad_m().into_iter().filter(|&b| b < s).collect();
        v.extend(self.short.breakpoints_rad_m().into_iter().filter(|&b| b > s));
        v.push(s);
        v
    }
    fn support_rad_m(&self) -> (f64, f64) {
        (self.long.support_rad_m().0, self.short.support_rad_m().1)
    }
}
