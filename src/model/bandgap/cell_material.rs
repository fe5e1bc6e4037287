//! A unit-cell material given as (E, ν, ρ), as (Vs, Vp, ρ) or both, and its resolution into the
//! [`Elastic`] constants the solver uses: the selected reading when it is complete, else the
//! other one; and, when both are given, a consistency check of the printed wave speeds against
//! the ones (E, ν, ρ) imply, with a warning that names the numbers (ground-and-piles §2.2, §4.2:
//! the paper's rubber and its soil layer 3 disagree).
//!
//! Reading rules (see also the `model::bandgap` documentation):
//! * `e_nu`: E and ν with ρ. If E or ν is missing, (Vs, Vp) are used instead.
//! * `velocities`: Vs and Vp with ρ. A missing Vp is taken from Vs and ν,
//!   Vp = Vs·√(2(1−ν)/(1−2ν)) (soil tables print Vs only); if Vs is missing, (E, ν) are used.
//! * Neither reading complete: an error naming the key.

use super::cell::Elastic;
use super::BandgapError;
use crate::model::site::piles::MaterialReading;
use serde::Deserialize;

/// Relative tolerance of the printed-vs-implied wave-speed check (ground-and-piles §2.2).
pub const CONSISTENCY_TOLERANCE: f64 = 0.02;

/// An isotropic material as a source may print it: any of (E, ν) and (Vs, Vp), with ρ.
#[derive(Debug, Clone, Copy, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Young's modulus E, Pa.
    #[serde(default)]
    pub youngs_modulus_pa: Option<f64>,
    /// Poisson's ratio ν.
    #[serde(default)]
    pub poisson_ratio: Option<f64>,
    /// Shear-wave speed Vs, m/s.
    #[serde(default)]
    pub shear_wave_velocity_m_s: Option<f64>,
    /// P-wave speed Vp, m/s.
    #[serde(default)]
    pub p_wave_velocity_m_s: Option<f64>,
    /// Density ρ, kg/m³.
    pub density_kg_m3: f64,
}

/// A printed wave speed that disagrees with the one (E, ν, ρ) imply.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialWarning {
    /// The key of the printed value, e.g. `model.piles.local_resonance.sleeve.shear_wave_velocity_m_s`.
    pub key: String,
    /// Printed value, m/s.
    pub given: f64,
    /// Value implied by (E, ν, ρ), m/s.
    pub implied: f64,
    /// The reading the solver used for this material.
    pub used: MaterialReading,
}

impl MaterialWarning {
    /// |given − implied| / implied.
    pub fn relative_difference(&self) -> f64 {
        (self.given - self.implied).abs() / self.implied
    }
}

impl std::fmt::Display for MaterialWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}: given {} m/s, (E, ν, ρ) imply {:.2} m/s ({:.1} % off); using {}",
            self.key,
            self.given,
            self.implied,
            100.0 * self.relative_difference(),
            reading_name(self.used)
        )
    }
}

/// `e_nu` or `velocities`.
pub fn reading_name(r: MaterialReading) -> &'static str {
    match r {
        MaterialReading::ENu => "(E, ν, ρ)",
        MaterialReading::Velocities => "(Vs, Vp, ρ)",
    }
}

/// The resolved constants, which reading produced them, and the consistency warnings.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    pub elastic: Elastic,
    pub used: MaterialReading,
    pub warnings: Vec<MaterialWarning>,
}

impl MaterialSpec {
    /// Both readings at once (a config material that also prints Vs, Vp).
    pub fn new(e: f64, nu: f64, rho: f64, vs: Option<f64>, vp: Option<f64>) -> MaterialSpec {
        MaterialSpec {
            youngs_modulus_pa: Some(e),
            poisson_ratio: Some(nu),
            shear_wave_velocity_m_s: vs,
            p_wave_velocity_m_s: vp,
            density_kg_m3: rho,
        }
    }

    /// Only (Vs, Vp, ρ).
    pub fn velocities(vs: f64, vp: f64, rho: f64) -> MaterialSpec {
        MaterialSpec {
            shear_wave_velocity_m_s: Some(vs),
            p_wave_velocity_m_s: Some(vp),
            density_kg_m3: rho,
            ..MaterialSpec::default()
        }
    }

    fn e_nu(&self) -> Option<Elastic> {
        let (e, nu) = (self.youngs_modulus_pa?, self.poisson_ratio?);
        Some(Elastic::from_e_nu(e, nu, self.density_kg_m3))
    }

    fn vel(&self) -> Option<Elastic> {
        let vs = self.shear_wave_velocity_m_s?;
        let vp = match (self.p_wave_velocity_m_s, self.poisson_ratio) {
            (Some(vp), _) => vp,
            (None, Some(nu)) => vs * (2.0 * (1.0 - nu) / (1.0 - 2.0 * nu)).sqrt(),
            (None, None) => return None,
        };
        Some(Elastic::from_velocities(vs, vp, self.density_kg_m3))
    }

    /// Resolves under `reading` (see the module doc); `key` names the material in errors and
    /// warnings; `tol` is the relative tolerance of the consistency check.
    pub fn resolve(
        &self,
        reading: MaterialReading,
        key: &str,
        tol: f64,
    ) -> Result<Resolved, BandgapError> {
        let (first, second) = match reading {
            MaterialReading::ENu => {
                ((self.e_nu(), MaterialReading::ENu), (self.vel(), MaterialReading::Velocities))
            }
            MaterialReading::Velocities => {
                ((self.vel(), MaterialReading::Velocities), (self.e_nu(), MaterialReading::ENu))
            }
        };
        let (elastic, used) = match (first, second) {
            ((Some(e), r), _) | ((None, _), (Some(e), r)) => (e, r),
            _ => {
                return Err(BandgapError::Invalid {
                    key: key.to_string(),
                    reason: format!(
                        "needs youngs_modulus_pa and poisson_ratio, or shear_wave_velocity_m_s \
                         and p_wave_velocity_m_s (or poisson_ratio), with density_kg_m3 = {}",
                        self.density_kg_m3
                    ),
                })
            }
        };
        let mut warnings = Vec::new();
        if let Some(en) = self.e_nu() {
            for (name, given, implied) in [
                ("shear_wave_velocity_m_s", self.shear_wave_velocity_m_s, en.vs()),
                ("p_wave_velocity_m_s", self.p_wave_velocity_m_s, en.vp()),
            ] {
                if let Some(g) = given {
                    let w =
                        MaterialWarning { key: format!("{key}.{name}"), given: g, implied, used };
                    if w.relative_difference() > tol {
                        warnings.push(w);
                    }
                }
            }
        }
        Ok(Resolved { elastic, used, warnings })
    }
}
