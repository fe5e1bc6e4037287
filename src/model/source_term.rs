//! The band-wise source term for calibration: per 1/3-octave band, the level of the total
//! dynamic support force on the base per unit irregularity level,
//! T_b = L_F,b − L_r,b (dB re 1 N minus dB re 1 µm), for one track variant and speed.
//!
//! The coupled model is linear in the irregularity amplitude, so once T_b is known the force
//! levels for any irregularity band levels L_r,b are L_r,b + T_b: a table addition, which is
//! what a calibration loop evaluates many times. Computing T_b costs one dynamic-only passage
//! (static axle loads excluded, since they do not scale with the irregularity). Pure.
//!
//! Validation (`tests/it/model_source_term.rs`): the source term predicts a passage with 4× the
//! irregularity PSD within 0.01 dB per band.

use super::irregularity::frequency_band_rms;
use super::passage::{simulate, site_spectrum, PassageError, PassageOptions, TrackVariant};
use crate::dsp::octave::Band;
use crate::model::site::ModelSite;

/// T_b per band for one variant and speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SourceTerm {
    pub variant: &'static str,
    pub speed_m_s: f64,
    pub bands: Vec<Band>,
    /// T_b, dB (re 1 N per µm).
    pub transfer_db: Vec<f64>,
    /// The irregularity band levels the term was computed with, dB re 1 µm.
    pub irregularity_db: Vec<f64>,
}

/// Irregularity band levels (dB re 1 µm) of the site's spectrum at the passage speed.
pub fn irregularity_levels(
    site: &ModelSite,
    opts: &PassageOptions,
) -> Result<Vec<(Band, f64)>, PassageError> {
    let v = opts.speed_m_s.unwrap_or_else(|| site.train.speed_m_s());
    let (n_lo, n_hi) = opts.band_indices()?;
    let spec = site_spectrum(site, opts)?;
    Ok(frequency_band_rms(&spec, v, n_lo, n_hi)?
        .into_iter()
        .map(|(b, r)| (b, 20.0 * (r / 1e-6).max(1e-30).log10()))
        .collect())
}

/// Computes T_b from one dynamic-only passage with `opts`.
pub fn source_term(
    site: &ModelSite,
    variant: TrackVariant,
    opts: &PassageOptions,
) -> Result<SourceTerm, PassageError> {
    let o = PassageOptions { include_static_loads: false, ..opts.clone() };
    let p = simulate(site, variant, &o)?;
    let irr = irregularity_levels(site, &o)?;
    let transfer_db =
        p.total_force_bands.iter().zip(&irr).map(|((_, lf), (_, lr))| lf - lr).collect();
    Ok(SourceTerm {
        variant: variant.name(),
        speed_m_s: p.speed_m_s,
        bands: irr.iter().map(|(b, _)| *b).collect(),
        transfer_db,
        irregularity_db: irr.iter().map(|(_, l)| *l).collect(),
    })
}

impl SourceTerm {
    /// Total dynamic support-force levels (dB re 1 N) for irregularity band levels
    /// `irregularity_db` (dB re 1 µm, one per band of `bands`).
    pub fn force_levels_db(&self, irregularity_db: &[f64]) -> Result<Vec<f64>, PassageError> {
        if irregularity_db.len() != self.bands.len() {
            return Err(PassageError::Invalid {
                key: "irregularity_db",
                reason: format!("{} levels for {} bands", irregularity_db.len(), self.bands.len()),
            });
        }
        Ok(irregularity_db.iter().zip(&self.transfer_db).map(|(r, t)| r + t).collect())
    }
}
