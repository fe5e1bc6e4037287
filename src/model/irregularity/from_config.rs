//! Conversions from the `[model.irregularity]` configuration (`config::irregularity`) into
//! this module's types. The FRA constants written in the configuration must agree with the
//! class table (0.1 %), so that `fra_class` and `a_v_m2_rad_m` cannot silently diverge; k is
//! taken from the configuration.

use super::error::IrregularityError;
use super::fra::FraVertical;
use super::synthesis::{PhaseModel, SynthesisBand};
use crate::config::irregularity::{Irregularity, PhaseModel as ConfigPhaseModel};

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
        if c.spectrum != "fra_vertical" {
            return Err(IrregularityError::UnknownSpectrum { name: c.spectrum.clone() });
        }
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

/// Everything the synthesis needs from the configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthesisSettings {
    /// The FRA spectrum.
    pub spectrum: FraVertical,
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
            spectrum: FraVertical::try_from(c)?,
            band: SynthesisBand::try_from(c)?,
            phase_model: c.phase_model.into(),
            seed: c.seed,
        })
    }
}
