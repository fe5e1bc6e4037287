//! Measured short-wave rail roughness given as one-third-octave wavelength-band levels in dB re
//! 1 µm (ISO 3095 / EN 15610 convention), turned into a one-sided spatial PSD.
//!
//! Band i with level L_i has RMS r_i = 1e-6·10^(L_i/20) m. Its density is the band mean square
//! over the band width in wavenumber, S_i = r_i² / ΔΩ_i in m²/(rad/m), with
//! ΔΩ_i = 2π/λ_lower − 2π/λ_upper. S is constant within each band (the minimum-assumption
//! reading of a band spectrum), so ∫_band S dΩ = r_i² exactly and the band levels round-trip.
//! Outside the outermost band edges S = 0. The bands must be contiguous.
//!
//! Averaging several records ([`MeasuredRoughness::energetic_mean`]) is energetic:
//! L̄ = 10·lg(mean 10^(L/10)) per band, over the records that have the band.

use super::bands::{level_to_rms_m, BandLevel, WavelengthBand};
use super::error::IrregularityError;
use super::spectrum::Spectrum;
use std::collections::BTreeMap;

/// One band of a measured spectrum, with its density.
#[derive(Debug, Clone, Copy, PartialEq)]
struct MeasuredBand {
    level: BandLevel,
    omega_lo_rad_m: f64,
    omega_hi_rad_m: f64,
    density_m2_rad_m: f64,
}

/// A measured roughness spectrum, band-constant density, one-sided, m²/(rad/m).
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredRoughness {
    /// Ascending in Ω (descending in wavelength).
    bands: Vec<MeasuredBand>,
}

impl MeasuredRoughness {
    /// From band levels (any order). Errors for no bands, a repeated band, a gap between bands
    /// or a non-finite level.
    pub fn from_band_levels(levels: &[BandLevel]) -> Result<MeasuredRoughness, IrregularityError> {
        if levels.is_empty() {
            return Err(IrregularityError::EmptyRoughness);
        }
        let mut sorted: Vec<BandLevel> = levels.to_vec();
        // Longest wavelength (largest n) first = ascending Ω.
        sorted.sort_by_key(|l| std::cmp::Reverse(l.band.n));
        for w in sorted.windows(2) {
            if w[0].band.n == w[1].band.n {
                return Err(IrregularityError::DuplicateBand {
                    wavelength_m: w[0].band.centre_m(),
                });
            }
            if w[0].band.n != w[1].band.n + 1 {
                return Err(IrregularityError::BandGap {
                    longer_m: w[0].band.centre_m(),
                    shorter_m: w[1].band.centre_m(),
                });
            }
        }
        let bands = sorted
            .into_iter()
            .map(|level| {
                if !level.level_db.is_finite() {
                    return Err(IrregularityError::NonFiniteLevel {
                        wavelength_m: level.band.centre_m(),
                        level_db: level.level_db,
                    });
                }
                let r = level_to_rms_m(level.level_db);
                Ok(MeasuredBand {
                    level,
                    omega_lo_rad_m: level.band.omega_lo_rad_m(),
                    omega_hi_rad_m: level.band.omega_hi_rad_m(),
                    density_m2_rad_m: r * r / level.band.width_rad_m(),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(MeasuredRoughness { bands })
    }

    /// From (centre wavelength in m, level in dB re 1 µm) pairs; each wavelength is snapped to
    /// its exact band centre ([`WavelengthBand::nearest`]).
    pub fn from_wavelengths_m(
        pairs: &[(f64, f64)],
    ) -> Result<MeasuredRoughness, IrregularityError> {
        let levels = pairs
            .iter()
            .map(|&(wl, level_db)| Ok(BandLevel { band: WavelengthBand::nearest(wl)?, level_db }))
            .collect::<Result<Vec<_>, IrregularityError>>()?;
        MeasuredRoughness::from_band_levels(&levels)
    }

    /// Energetic mean of several band spectra: per band L̄ = 10·lg((1/N)·Σ 10^(L_j/10)) over the
    /// N records that contain the band. The result must be contiguous.
    pub fn energetic_mean<'a, I>(records: I) -> Result<MeasuredRoughness, IrregularityError>
    where
        I: IntoIterator<Item = &'a [BandLevel]>,
    {
        let mut acc: BTreeMap<WavelengthBand, (f64, usize)> = BTreeMap::new();
        for record in records {
            for l in record {
                if !l.level_db.is_finite() {
                    return Err(IrregularityError::NonFiniteLevel {
                        wavelength_m: l.band.centre_m(),
                        level_db: l.level_db,
                    });
                }
                let e = acc.entry(l.band).or_insert((0.0, 0));
                e.0 += 10f64.powf(l.level_db / 10.0);
                e.1 += 1;
            }
        }
        let levels: Vec<BandLevel> = acc
            .into_iter()
            .map(|(band, (sum, n))| BandLevel { band, level_db: 10.0 * (sum / n as f64).log10() })
            .collect();
        MeasuredRoughness::from_band_levels(&levels)
    }

    /// The band levels, longest wavelength first, dB re 1 µm.
    pub fn levels(&self) -> Vec<BandLevel> {
        self.bands.iter().map(|b| b.level).collect()
    }

    /// Shortest and longest wavelength covered (outer band edges), m.
    pub fn wavelength_range_m(&self) -> (f64, f64) {
        let (lo, hi) = self.support_rad_m();
        (std::f64::consts::TAU / hi, std::f64::consts::TAU / lo)
    }
}

impl Spectrum for MeasuredRoughness {
    fn psd(&self, omega_rad_m: f64) -> f64 {
        self.bands
            .iter()
            .find(|b| omega_rad_m >= b.omega_lo_rad_m && omega_rad_m < b.omega_hi_rad_m)
            .map_or(0.0, |b| b.density_m2_rad_m)
    }
    fn breakpoints_rad_m(&self) -> Vec<f64> {
        let mut v: Vec<f64> = self.bands.iter().map(|b| b.omega_lo_rad_m).collect();
        if let Some(last) = self.bands.last() {
            v.push(last.omega_hi_rad_m);
        }
        v
    }
    fn support_rad_m(&self) -> (f64, f64) {
        match (self.bands.first(), self.bands.last()) {
            (Some(f), Some(l)) => (f.omega_lo_rad_m, l.omega_hi_rad_m),
            _ => (0.0, 0.0),
        }
    }
}
