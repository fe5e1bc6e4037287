//! One-third-octave bands of irregularity: the base-10 *wavelength* bands of the ISO 3095 /
//! EN 15610 roughness convention ([`WavelengthBand`], λ_c = 10^(n/10) m, edges λ_c·10^(∓1/20)),
//! band levels in dB re 1 µm of any spectrum, and the irregularity RMS per IEC 61260-1
//! *frequency* band at a train speed (f = v/λ, so a frequency band maps to the wavenumber band
//! [2πf₁/v, 2πf₂/v]).

use super::error::{speed, IrregularityError};
use super::quadrature::integrate;
use super::spectrum::Spectrum;
use crate::dsp::Band;
use std::f64::consts::TAU;

/// Reference roughness of the dB scale, m (1 µm).
pub const ROUGHNESS_REF_M: f64 = 1e-6;

/// Relative tolerance for snapping a given centre wavelength to an exact band centre.
const SNAP_TOLERANCE: f64 = 0.02;

/// A base-10 one-third-octave wavelength band: centre λ_c = 10^(n/10) m (n = −5 is 31.62 cm,
/// n = −29 is 1.259 mm), edges λ_c·10^(∓1/20).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct WavelengthBand {
    /// Band number n: λ_c = 10^(n/10) m.
    pub n: i32,
}

impl WavelengthBand {
    /// The band whose exact centre is within 2 % of `wavelength_m` (so nominal labels such as
    /// 31.5 mm or 16 mm and the 5-digit values of measurement files are accepted).
    pub fn nearest(wavelength_m: f64) -> Result<WavelengthBand, IrregularityError> {
        if !(wavelength_m.is_finite() && wavelength_m > 0.0) {
            return Err(IrregularityError::NonPositive {
                name: "wavelength_m",
                value: wavelength_m,
            });
        }
        let n = (10.0 * wavelength_m.log10()).round();
        let band = WavelengthBand { n: n as i32 };
        if ((band.centre_m() - wavelength_m) / band.centre_m()).abs() > SNAP_TOLERANCE {
            return Err(IrregularityError::NotThirdOctaveBand { wavelength_m });
        }
        Ok(band)
    }
    /// Exact centre wavelength λ_c = 10^(n/10), m.
    pub fn centre_m(&self) -> f64 {
        10f64.powf(self.n as f64 / 10.0)
    }
    /// Shorter edge λ_c·10^(−1/20), m.
    pub fn lower_m(&self) -> f64 {
        self.centre_m() * 10f64.powf(-0.05)
    }
    /// Longer edge λ_c·10^(+1/20), m.
    pub fn upper_m(&self) -> f64 {
        self.centre_m() * 10f64.powf(0.05)
    }
    /// Lower wavenumber edge 2π/λ_upper, rad/m.
    pub fn omega_lo_rad_m(&self) -> f64 {
        TAU / self.upper_m()
    }
    /// Upper wavenumber edge 2π/λ_lower, rad/m.
    pub fn omega_hi_rad_m(&self) -> f64 {
        TAU / self.lower_m()
    }
    /// Band width in wavenumber, ΔΩ = (2π/λ_c)·(10^(1/20) − 10^(−1/20)), rad/m.
    pub fn width_rad_m(&self) -> f64 {
        self.omega_hi_rad_m() - self.omega_lo_rad_m()
    }
    /// Centre frequency v/λ_c at `speed_m_s`, Hz.
    pub fn centre_frequency_hz(&self, speed_m_s: f64) -> Result<f64, IrregularityError> {
        Ok(speed(speed_m_s)? / self.centre_m())
    }
    /// Frequency edges (v/λ_upper, v/λ_lower) at `speed_m_s`, Hz.
    pub fn frequency_range_hz(&self, speed_m_s: f64) -> Result<(f64, f64), IrregularityError> {
        let v = speed(speed_m_s)?;
        Ok((v / self.upper_m(), v / self.lower_m()))
    }
}

/// A roughness level in one wavelength band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandLevel {
    /// The band.
    pub band: WavelengthBand,
    /// Level L = 20·lg(r_rms / 1 µm), dB re 1 µm.
    pub level_db: f64,
}

/// Band RMS in m for a level in dB re 1 µm: r = 1e-6·10^(L/20).
pub fn level_to_rms_m(level_db: f64) -> f64 {
    ROUGHNESS_REF_M * 10f64.powf(level_db / 20.0)
}

/// Level in dB re 1 µm of an RMS in m: L = 20·lg(r/1e-6) (−∞ for 0).
pub fn rms_to_level_db(rms_m: f64) -> f64 {
    20.0 * (rms_m / ROUGHNESS_REF_M).log10()
}

/// Mean square ∫_{lo}^{hi} S dΩ of `spectrum` between two wavenumbers (rad/m), m².
pub fn mean_square_m2(
    spectrum: &dyn Spectrum,
    omega_lo_rad_m: f64,
    omega_hi_rad_m: f64,
) -> Result<f64, IrregularityError> {
    if !(omega_lo_rad_m.is_finite() && omega_lo_rad_m > 0.0) {
        return Err(IrregularityError::NonPositive {
            name: "omega_lo_rad_m",
            value: omega_lo_rad_m,
        });
    }
    if !(omega_hi_rad_m.is_finite() && omega_hi_rad_m > omega_lo_rad_m) {
        return Err(IrregularityError::InvertedWavelengthRange {
            min_m: TAU / omega_hi_rad_m,
            max_m: TAU / omega_lo_rad_m,
        });
    }
    Ok(integrate(spectrum, omega_lo_rad_m, omega_hi_rad_m))
}

/// RMS irregularity in m over the wavelength range [`wavelength_min_m`, `wavelength_max_m`].
pub fn rms_over_wavelengths_m(
    spectrum: &dyn Spectrum,
    wavelength_min_m: f64,
    wavelength_max_m: f64,
) -> Result<f64, IrregularityError> {
    check_wavelength_range(wavelength_min_m, wavelength_max_m)?;
    Ok(mean_square_m2(spectrum, TAU / wavelength_max_m, TAU / wavelength_min_m)?.sqrt())
}

/// Level of `spectrum` in wavelength band `band`, dB re 1 µm: 20·lg(√(∫_band S dΩ)/1 µm).
pub fn wavelength_band_level_db(spectrum: &dyn Spectrum, band: WavelengthBand) -> f64 {
    rms_to_level_db(integrate(spectrum, band.omega_lo_rad_m(), band.omega_hi_rad_m()).sqrt())
}

/// Levels of `spectrum` in each of `bands`, dB re 1 µm.
pub fn wavelength_band_levels(spectrum: &dyn Spectrum, bands: &[WavelengthBand]) -> Vec<BandLevel> {
    bands
        .iter()
        .map(|&band| BandLevel { band, level_db: wavelength_band_level_db(spectrum, band) })
        .collect()
}

/// RMS irregularity in m that a wheel at `speed_m_s` sees in the IEC 61260-1 frequency band
/// `band`: √(∫_{f₁}^{f₂} S_t(f) df) = √(∫_{2πf₁/v}^{2πf₂/v} S(Ω) dΩ).
pub fn frequency_band_rms_m(
    spectrum: &dyn Spectrum,
    speed_m_s: f64,
    band: &Band,
) -> Result<f64, IrregularityError> {
    let v = speed(speed_m_s)?;
    Ok(integrate(spectrum, TAU * band.lower_hz / v, TAU * band.upper_hz / v).sqrt())
}

/// RMS irregularity in m per frequency band n = `n_lo`..=`n_hi` (f_m = 10^(n/10) Hz) at
/// `speed_m_s`, ascending.
pub fn frequency_band_rms(
    spectrum: &dyn Spectrum,
    speed_m_s: f64,
    n_lo: i32,
    n_hi: i32,
) -> Result<Vec<(Band, f64)>, IrregularityError> {
    speed(speed_m_s)?;
    (n_lo..=n_hi)
        .map(|n| {
            let b = Band::new(n);
            frequency_band_rms_m(spectrum, speed_m_s, &b).map(|r| (b, r))
        })
        .collect()
}

/// Checks 0 < min < max for a wavelength range in m.
pub(crate) fn check_wavelength_range(min_m: f64, max_m: f64) -> Result<(), IrregularityError> {
    if !(min_m.is_finite() && min_m > 0.0) {
        return Err(IrregularityError::NonPositive { name: "wavelength_min_m", value: min_m });
    }
    if !(max_m.is_finite() && max_m > 0.0) {
        return Err(IrregularityError::NonPositive { name: "wavelength_max_m", value: max_m });
    }
    if min_m >= max_m {
        return Err(IrregularityError::InvertedWavelengthRange { min_m, max_m });
    }
    Ok(())
}
