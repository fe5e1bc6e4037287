//! Conversions from the site's `[model.irregularity]` description (`model::site::Irregularity`) into
//! this module's types. The FRA constants written in the configuration must agree with the
//! class table (0.1 %), so that `fra_class` and `a_v_m2_rad_m` cannot silently diverge; k is
//! taken from the configuration. `spectrum` selects the [`SpectrumModel`]: `fra_vertical`,
//! `german_low`, `german_high`, `measured` (the `measured_roughness` bands) or `combined`
//! (`long_wave`, default `fra_vertical`, above `switch_wavelength_m`, measured below). Errors
//! name the key.

use super::combined::Combined;
use super::error::IrregularityError;
use super::fra::FraVertical;
use super::german::{GermanLevel, GermanVertical};
use super::measured::MeasuredRoughness;
use super::spectrum::SpectrumModel;
use super::synthesis::{PhaseModel, SynthesisBand};
use crate::model::site::irregularity::{Irregularity, PhaseModel as ConfigPhaseModel};

const MATCH_TOLERANCE: f64 = 1e-3;

impl From<ConfigPhaseModel> for PhaseModel {
    fn from(p: ConfigPhaseModel) -> PhaseModel {
        match p {
            ConfigPhaseModel::Independent => PhaseModel::IndependentPerWheel,
            ConfigPhaseModel::SameRail => PhaseModel::PerRail,
        }
    }
}

impl TryFrom<&Irregularity> for FraVertical {
    type Error = IrregularityError;
    fn try_from(c: &Irregularity) -> Result<FraVertical, IrregularityError> {
        let s = FraVertical::class(c.fra_class)?.with_k(c.k)?;
        let checks = [
            ("model.irregularity.a_v_m2_rad_m", c.a_v_m2_rad_m, s.a_v_m2_rad_m()),
            ("model.irregularity.omega_c_rad_m", c.omega_c_rad_m, s.omega_c_rad_m()),
        ];
        for (key, config, table) in checks {
            let deviation = ((config - table) / table).abs();
            if deviation.is_nan() || deviation > MATCH_TOLERANCE {
                return Err(IrregularityError::ConfigMismatch {
                    key,
                    config,
                    class: c.fra_class,
                    table,
                });
            }
        }
        Ok(s)
    }
}

impl TryFrom<&Irregularity> for SynthesisBand {
    type Error = IrregularityError;
    fn try_from(c: &Irregularity) -> Result<SynthesisBand, IrregularityError> {
        SynthesisBand::new(c.wavelength_min_m, c.wavelength_max_m, c.n_components as usize)
    }
}

/// A named analytic spectrum of the configuration (`fra_vertical`, `german_low|high`).
fn analytic(
    c: &Irregularity,
    key: &'static str,
    name: &str,
) -> Result<SpectrumModel, IrregularityError> {
    Ok(match name {
        "fra_vertical" => FraVertical::try_from(c)?.into(),
        "german_low" => GermanVertical::new(GermanLevel::Low).into(),
        "german_high" => GermanVertical::new(GermanLevel::High).into(),
        other => return Err(IrregularityError::UnknownSpectrum { key, name: other.to_string() }),
    })
}

fn measured(c: &Irregularity) -> Result<MeasuredRoughness, IrregularityError> {
    let pairs: Vec<(f64, f64)> =
        c.measured_roughness.iter().map(|b| (b.wavelength_m, b.level_db)).collect();
    MeasuredRoughness::from_wavelengths_m(&pairs).map_err(|e| IrregularityError::Config {
        key: "model.irregularity.measured_roughness",
        reason: e.to_string(),
    })
}

impl TryFrom<&Irregularity> for SpectrumModel {
    type Error = IrregularityError;
    fn try_from(c: &Irregularity) -> Result<SpectrumModel, IrregularityError> {
        match c.spectrum.as_str() {
            "measured" => Ok(measured(c)?.into()),
            "combined" => {
                let long = analytic(
                    c,
                    "model.irregularity.long_wave",
                    c.long_wave.as_deref().unwrap_or("fra_vertical"),
                )?;
                let ls = c.switch_wavelength_m.ok_or(IrregularityError::Config {
                    key: "model.irregularity.switch_wavelength_m",
                    reason: "required by spectrum `combined`".into(),
                })?;
                Ok(Combined::new(long, measured(c)?.into(), ls)
                    .map_err(|e| IrregularityError::Config {
                        key: "model.irregularity.switch_wavelength_m",
                        reason: e.to_string(),
                    })?
                    .into())
            }
            name => analytic(c, "model.irregularity.spectrum", name),
        }
    }
}

/// Everything the synthesis needs from the configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthesisSettings {
    /// The selected spectrum.
    pub spectrum: SpectrumModel,
    /// Band and N_R.
    pub band: SynthesisBand,
    /// Phase model.
    pub phase_model: PhaseModel,
    /// ChaCha8 seed.
    pub seed: u64,
}

impl TryFrom<&Irregularity> for SynthesisSettings {
    type Error = IrregularityError;
    fn try_from(c: &Irregularity) -> Result<SynthesisSettings, IrregularityError> {
        Ok(SynthesisSettings {
            spectrum: SpectrumModel::try_from(c)?,
            band: SynthesisBand::try_from(c)?,
            phase_model: c.phase_model.into(),
            seed: c.seed,
        })
    }
}
