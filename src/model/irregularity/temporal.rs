//! Spatial → temporal mapping at train speed v (track-model §2.2). A wheel at y = y_k + vt
//! sees cos(Ω(y_k + vt) + θ), so ω = vΩ (rad/s), f = vΩ/2π (Hz), λ = v/f, and, keeping the
//! variance (∫S_t df = ∫S dΩ over mapped ranges):
//!
//! S_t(ω) [m²/(rad/s)] = S(ω/v)/v,   S_t(f) [m²/Hz] = (2π/v)·S(2πf/v).
//!
//! Both one-sided, like S.

use super::error::{speed, IrregularityError};
use super::spectrum::Spectrum;
use std::f64::consts::TAU;

/// The temporal PSD of a spatial spectrum seen at a speed.
#[derive(Debug, Clone, Copy)]
pub struct TemporalPsd<'a> {
    spectrum: &'a dyn Spectrum,
    speed_m_s: f64,
}

impl<'a> TemporalPsd<'a> {
    /// `spectrum` seen at `speed_m_s` (m/s, > 0).
    pub fn new(
        spectrum: &'a dyn Spectrum,
        speed_m_s: f64,
    ) -> Result<TemporalPsd<'a>, IrregularityError> {
        Ok(TemporalPsd { spectrum, speed_m_s: speed(speed_m_s)? })
    }
    /// Speed, m/s.
    pub fn speed_m_s(&self) -> f64 {
        self.speed_m_s
    }
    /// S_t(f) in m²/Hz at frequency `f_hz` (Hz): (2π/v)·S(2πf/v).
    pub fn psd_hz(&self, f_hz: f64) -> f64 {
        TAU / self.speed_m_s * self.spectrum.psd(TAU * f_hz / self.speed_m_s)
    }
    /// S_t(ω) in m²/(rad/s) at angular frequency `omega_rad_s` (rad/s): S(ω/v)/v.
    pub fn psd_rad_s(&self, omega_rad_s: f64) -> f64 {
        self.spectrum.psd(omega_rad_s / self.speed_m_s) / self.speed_m_s
    }
    /// Spatial wavenumber 2πf/v (rad/m) excited at `f_hz`.
    pub fn wavenumber_rad_m(&self, f_hz: f64) -> f64 {
        TAU * f_hz / self.speed_m_s
    }
    /// Frequency v/λ (Hz) at which wavelength `wavelength_m` is seen.
    pub fn frequency_hz(&self, wavelength_m: f64) -> f64 {
        self.speed_m_s / wavelength_m
    }
}
