//! The calibration parameters θ: what each one is, its unit, its transform to the internal
//! (unbounded or log) coordinate the estimators work in, its prior and its bounds.
//!
//! Internal coordinates: dB parameters are used as they are; positive physical parameters
//! (loss factor, damping coefficients) are estimated as p = ln x (bounds by transformation,
//! ground-and-piles §5.4), so their prior standard deviation is in ln units (ln 2 = "a factor
//! of 2"). Box bounds are enforced in the internal coordinate by projection after every step.
//! Only free parameters are in a [`ParamSet`]; a parameter that is not free keeps its nominal
//! value in the forward model.

use super::{invalid, CalibError};
use serde::{Deserialize, Serialize};

/// Map from the physical value to the estimator's coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Transform {
    /// u = x (dB quantities).
    Identity,
    /// u = ln x (positive quantities).
    Log,
}

/// What a parameter is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ParamKind {
    /// Irregularity correction ΔL_R at a wavelength node, dB (linear in ln λ between nodes,
    /// constant beyond the end nodes).
    RoughnessNode { wavelength_m: f64 },
    /// Parametric irregularity level ΔL = 10·lg(A_v / A_v,site), dB, at all wavelengths.
    RoughnessLevel,
    /// Parametric short-wave term: ΔL += s·max(0, log2(λ_s/λ)), s in dB per octave of
    /// wavelength below the switch wavelength λ_s.
    RoughnessShortWave { switch_wavelength_m: f64 },
    /// Global soil hysteretic loss factor η (= 2ζ), entering as ΔL_η = −27.29·f·(η − η0)·r/c.
    SoilLossFactor,
    /// Damping of one FST steel spring, N·s/m (through the source-term table).
    FstSpringDamping,
    /// Fastener damping, N·s/m (through the source-term table).
    FastenerDamping,
}

/// One free parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Param {
    pub name: String,
    pub kind: ParamKind,
    pub unit: String,
    pub transform: Transform,
    /// Prior mean, physical units.
    pub prior: f64,
    /// Prior standard deviation in the internal coordinate (dB, or ln units for `Log`).
    pub prior_std: f64,
    /// Bounds, physical units.
    pub lower: f64,
    pub upper: f64,
}

impl Param {
    /// Internal coordinate of a physical value.
    pub fn to_internal(&self, x: f64) -> f64 {
        match self.transform {
            Transform::Identity => x,
            Transform::Log => x.max(1e-300).ln(),
        }
    }
    /// Physical value of an internal coordinate.
    pub fn to_physical(&self, u: f64) -> f64 {
        match self.transform {
            Transform::Identity => u,
            Transform::Log => u.exp(),
        }
    }
    /// Projects an internal value into the bounds.
    pub fn clamp_internal(&self, u: f64) -> f64 {
        u.clamp(self.to_internal(self.lower), self.to_internal(self.upper))
    }
    /// Physical standard deviation from an internal one (delta method: x·σ_u for `Log`).
    pub fn physical_std(&self, u: f64, std_internal: f64) -> f64 {
        match self.transform {
            Transform::Identity => std_internal,
            Transform::Log => self.to_physical(u) * std_internal,
        }
    }
}

/// The free parameters, in estimator order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParamSet {
    pub params: Vec<Param>,
}

/// How the irregularity correction is parametrised.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum RoughnessSpec {
    /// Per wavelength band: one offset per node (m, ascending), prior N(0, prior_std_db²).
    Bands { nodes_m: Vec<f64>, prior_std_db: f64 },
    /// Level and short-wave slope below `switch_wavelength_m`.
    Parametric { switch_wavelength_m: f64, prior_std_db: f64, slope_prior_std_db: f64 },
    /// No roughness correction is estimated.
    Fixed,
}

impl RoughnessSpec {
    /// Per-band nodes on a 1/`per_octave`-octave wavelength grid covering [λ_min, λ_max]
    /// (anchored at λ_max, so data at one speed sit on the nodes). A shortest node more than
    /// half a step below λ_min is left out, since the correction is constant beyond the end
    /// nodes: a node that far outside the data would be informed by the few observations next
    /// to it only (with octave nodes it could lie almost an octave below the shortest measured
    /// wavelength).
    pub fn bands_covering(
        lambda_min_m: f64,
        lambda_max_m: f64,
        per_octave: f64,
        prior_std_db: f64,
    ) -> Result<RoughnessSpec, CalibError> {
        if !(lambda_min_m > 0.0 && lambda_max_m >= lambda_min_m && per_octave > 0.0) {
            return Err(invalid(
                "roughness.nodes",
                format!("λ range {lambda_min_m}–{lambda_max_m} m, {per_octave} per octave"),
            ));
        }
        let step = 2f64.powf(1.0 / per_octave);
        let n = ((lambda_max_m / lambda_min_m).ln() / step.ln() - 1e-9).ceil().max(0.0) as i32;
        let mut nodes: Vec<f64> = (0..=n).map(|k| lambda_max_m / step.powi(k)).collect();
        if n > 0 && nodes.last().is_some_and(|l| *l < lambda_min_m / step.sqrt()) {
            nodes.pop();
        }
        nodes.reverse();
        Ok(RoughnessSpec::Bands { nodes_m: nodes, prior_std_db })
    }
}

/// Nominal values and the selection of free parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Nominal {
    pub eta0: f64,
    pub fst_damping_n_s_m: f64,
    pub fastener_damping_n_s_m: f64,
}

/// Builds the parameter set: the roughness correction per `spec`, then the soil loss factor,
/// FST spring damping and fastener damping when free. Priors: soil η ±ln 2 (a factor of 2),
/// damping ±ln 3; bounds η ∈ [0.002, 0.5], damping within ×/÷ 30 of nominal.
pub fn default_params(
    spec: &RoughnessSpec,
    nominal: &Nominal,
    free_eta: bool,
    free_fst: bool,
    free_fastener: bool,
) -> ParamSet {
    let mut params = Vec::new();
    // An irregularity parameter in dB (identity transform, prior mean 0).
    let db = |name: String, kind: ParamKind, unit: &str, prior_std: f64, bound: f64| Param {
        name,
        kind,
        unit: unit.into(),
        transform: Transform::Identity,
        prior: 0.0,
        prior_std,
        lower: -bound,
        upper: bound,
    };
    match spec {
        RoughnessSpec::Bands { nodes_m, prior_std_db } => {
            for &l in nodes_m {
                params.push(db(
                    format!("roughness[{l:.3} m]"),
                    ParamKind::RoughnessNode { wavelength_m: l },
                    "dB",
                    *prior_std_db,
                    40.0,
                ));
            }
        }
        RoughnessSpec::Parametric { switch_wavelength_m, prior_std_db, slope_prior_std_db } => {
            params.push(db(
                "roughness_level".into(),
                ParamKind::RoughnessLevel,
                "dB",
                *prior_std_db,
                40.0,
            ));
            params.push(db(
                "roughness_short_wave".into(),
                ParamKind::RoughnessShortWave { switch_wavelength_m: *switch_wavelength_m },
                "dB/octave",
                *slope_prior_std_db,
                20.0,
            ));
        }
        RoughnessSpec::Fixed => {}
    }
    if free_eta {
        params.push(Param {
            name: "soil_loss_factor".into(),
            kind: ParamKind::SoilLossFactor,
            unit: "1".into(),
            transform: Transform::Log,
            prior: nominal.eta0,
            prior_std: std::f64::consts::LN_2,
            lower: 0.002,
            upper: 0.5,
        });
    }
    let damping = |name: &str, kind: ParamKind, c0: f64| Param {
        name: name.into(),
        kind,
        unit: "N·s/m".into(),
        transform: Transform::Log,
        prior: c0,
        prior_std: 3f64.ln(),
        lower: c0 / 30.0,
        upper: c0 * 30.0,
    };
    if free_fst {
        params.push(damping(
            "fst_spring_damping",
            ParamKind::FstSpringDamping,
            nominal.fst_damping_n_s_m,
        ));
    }
    if free_fastener {
        params.push(damping(
            "fastener_damping",
            ParamKind::FastenerDamping,
            nominal.fastener_damping_n_s_m,
        ));
    }
    ParamSet { params }
}

impl ParamSet {
    pub fn len(&self) -> usize {
        self.params.len()
    }
    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }
    /// Prior means in the internal coordinate.
    pub fn prior_internal(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.to_internal(p.prior)).collect()
    }
    /// Physical values of an internal vector.
    pub fn physical(&self, u: &[f64]) -> Vec<f64> {
        self.params.iter().zip(u).map(|(p, &x)| p.to_physical(x)).collect()
    }
    /// Index of the first parameter of a kind (by variant, ignoring its data).
    pub fn index_of(&self, pred: impl Fn(&ParamKind) -> bool) -> Option<usize> {
        self.params.iter().position(|p| pred(&p.kind))
    }
    /// Checks priors and bounds.
    pub fn validate(&self) -> Result<(), CalibError> {
        for p in &self.params {
            let ok = p.prior_std > 0.0
                && p.prior_std.is_finite()
                && p.lower < p.upper
                && p.prior >= p.lower
                && p.prior <= p.upper;
            let bad = !ok || (p.transform == Transform::Log && p.lower <= 0.0);
            if bad {
                return Err(invalid(
                    format!("parameter {}", p.name),
                    format!(
                        "prior {} ± {} within [{}, {}] ({:?}) is not valid",
                        p.prior, p.prior_std, p.lower, p.upper, p.transform
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nodes(lo: f64, hi: f64, per_octave: f64) -> Vec<f64> {
        match RoughnessSpec::bands_covering(lo, hi, per_octave, 10.0) {
            Ok(RoughnessSpec::Bands { nodes_m, .. }) => nodes_m,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn node_grids_are_anchored_at_the_longest_wavelength_and_end_near_the_shortest() {
        // one-third octaves from 2.554 m: the shortest node, 0.253 m, is 0.11 octave below
        // λ_min = 0.273 m (less than half a step) and stays
        let n3 = nodes(0.2732, 2.554, 3.0);
        assert_eq!(n3.len(), 11);
        assert!((n3[0] - 2.554 / 2f64.powf(10.0 / 3.0)).abs() < 1e-9, "{n3:?}");
        assert!((n3[10] - 2.554).abs() < 1e-12);
        // octaves: 0.160 m would be 0.77 octave below λ_min; it is left out (the correction
        // is constant below 0.319 m)
        let n1 = nodes(0.2732, 2.554, 1.0);
        assert_eq!(n1.len(), 4, "{n1:?}");
        assert!((n1[0] - 2.554 / 8.0).abs() < 1e-12, "{n1:?}");
        // strictly increasing in both
        assert!(n1.windows(2).all(|w| w[0] < w[1]) && n3.windows(2).all(|w| w[0] < w[1]));
    }
}
