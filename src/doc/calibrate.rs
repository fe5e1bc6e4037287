//! The `metrovib.calibrate/1` document of `metrovib calibrate`: the fitted parameters with
//! their posterior spread and priors, the misfit before and after, the identifiability
//! diagnostics, the passages used and the recovered irregularity per band.

use serde::Serialize;

/// Schema id of the `metrovib calibrate --json` document.
pub const CALIBRATE_SCHEMA: &str = "metrovib.calibrate/1";

/// One parameter in the JSON document.
#[derive(Debug, Clone, Serialize)]
pub struct ParamDoc {
    pub name: String,
    pub value: f64,
    pub std: f64,
    pub unit: String,
    pub prior: f64,
    /// Prior std in the estimator's coordinate (dB, or ln units for positive parameters).
    pub prior_std_internal: f64,
}

/// One passage in the JSON document.
#[derive(Debug, Clone, Serialize)]
pub struct PassageDoc {
    pub id: String,
    pub time_utc: String,
    pub speed_m_s: f64,
    pub speed_source: crate::calibrate::SpeedSource,
    pub tube: usize,
    pub observations: usize,
    pub event_correction_db: f64,
    pub offset_db: f64,
}

/// Recovered irregularity per band at the reference speed.
#[derive(Debug, Clone, Serialize)]
pub struct RoughnessDoc {
    pub nominal_hz: f64,
    pub wavelength_m: f64,
    pub site_db: f64,
    pub recovered_db: f64,
    pub fra_class6_db: f64,
}

/// The `metrovib.calibrate/1` document.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrateDoc {
    pub schema: &'static str,
    pub metrovib_version: &'static str,
    pub site_id: String,
    pub variant: String,
    pub recordings: Vec<String>,
    pub transfer_cache_hash: String,
    pub inputs_hash: String,
    pub c_m_s: f64,
    pub eta0: f64,
    pub reference_speed_m_s: f64,
    pub parameters: Vec<ParamDoc>,
    pub misfit_db_before: f64,
    pub misfit_db_after: f64,
    pub condition_number: f64,
    pub identifiable: bool,
    pub confounded: Vec<Vec<String>>,
    pub warnings: Vec<String>,
    pub iterations: usize,
    pub converged: bool,
    pub sigma_db: Vec<(f64, f64)>,
    pub passages: Vec<PassageDoc>,
    pub roughness: Vec<RoughnessDoc>,
    pub notes: Vec<String>,
    pub snapshot: Option<String>,
}
