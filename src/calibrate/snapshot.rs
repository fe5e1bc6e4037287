//! The versioned calibration snapshot (`metrovib.calibration-snapshot/1`): θ with its
//! covariance, the data window,
//! the misfit, the code version and the inputs' hash, as a TOML document. Only the document
//! lives here; the app layer writes it atomically under `calibration/<site>/snapshots/`.
//!
//! Floats are written by the TOML serialiser in Rust's shortest round-trip form, so a snapshot
//! read back gives bit-identical parameters and predictions (tested).

use super::forward::ForwardModel;
use super::params::{ParamKind, Transform};
use super::CalibError;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Schema id and version of the snapshot document.
pub const SNAPSHOT_SCHEMA: &str = "metrovib.calibration-snapshot/1";

/// The data a snapshot's estimate rests on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DataWindow {
    pub first_utc: String,
    pub last_utc: String,
    pub passages: u64,
    pub rejected: u64,
    /// Passages (accepted or rejected) whose speed and tube came from the operator's train log
    /// rather than the site's defaults (absent in older snapshots: 0).
    #[serde(default)]
    pub train_log_passages: u64,
}

/// One parameter of a snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SnapParam {
    pub name: String,
    #[serde(flatten)]
    pub kind: ParamKind,
    pub unit: String,
    pub transform: Transform,
    /// Physical value.
    pub value: f64,
    /// Posterior std, physical units.
    pub std: f64,
    /// Internal coordinate (what the covariance refers to).
    pub internal: f64,
}

/// A calibration snapshot.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Snapshot {
    pub schema: String,
    pub created_utc: String,
    pub site_id: String,
    /// `batch` or `recursive`.
    pub estimator: String,
    pub code_version: String,
    /// Hash of the site file and the transfer cache the forward model was built from.
    pub inputs_hash: String,
    pub misfit_db: f64,
    pub condition_number: f64,
    pub window: DataWindow,
    pub parameters: Vec<SnapParam>,
    /// Posterior covariance in internal coordinates, one row per parameter.
    pub covariance: Vec<Vec<f64>>,
    /// The track variant the data were measured on (`ordinary`, an FST id): the track whose
    /// damping the snapshot's damping parameters describe. Absent in older snapshots.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
}

impl Snapshot {
    /// A snapshot of state `u` (internal) with covariance `p` of `model`.
    #[allow(clippy::too_many_arguments)]
    pub fn of(
        model: &ForwardModel,
        u: &[f64],
        p: &DMatrix<f64>,
        site_id: &str,
        estimator: &str,
        inputs_hash: &str,
        created_utc: &str,
        misfit_db: f64,
        condition_number: f64,
        window: DataWindow,
    ) -> Snapshot {
        Snapshot {
            schema: SNAPSHOT_SCHEMA.into(),
            created_utc: created_utc.into(),
            site_id: site_id.into(),
            estimator: estimator.into(),
            code_version: env!("CARGO_PKG_VERSION").into(),
            inputs_hash: inputs_hash.into(),
            misfit_db,
            condition_number,
            window,
            parameters: model
                .params
                .params
                .iter()
                .enumerate()
                .map(|(k, par)| SnapParam {
                    name: par.name.clone(),
                    kind: par.kind.clone(),
                    unit: par.unit.clone(),
                    transform: par.transform,
                    value: par.to_physical(u[k]),
                    std: par.physical_std(u[k], p[(k, k)].max(0.0).sqrt()),
                    internal: u[k],
                })
                .collect(),
            covariance: p.row_iter().map(|r| r.iter().copied().collect()).collect(),
            variant: None,
        }
    }

    pub fn to_toml(&self) -> Result<String, CalibError> {
        toml::to_string(self).map_err(|e| CalibError::Snapshot(format!("serialising: {e}")))
    }

    pub fn from_toml(text: &str) -> Result<Snapshot, CalibError> {
        let s: Snapshot =
            toml::from_str(text).map_err(|e| CalibError::Snapshot(format!("parsing: {e}")))?;
        if s.schema != SNAPSHOT_SCHEMA {
            return Err(CalibError::Snapshot(format!(
                "schema {:?}, expected {SNAPSHOT_SCHEMA:?}",
                s.schema
            )));
        }
        let n = s.parameters.len();
        if s.covariance.len() != n || s.covariance.iter().any(|r| r.len() != n) {
            return Err(CalibError::Snapshot(format!("covariance is not {n}×{n}")));
        }
        Ok(s)
    }

    /// The state (internal) and covariance for `model`'s parameters, matched by name; a
    /// parameter of the model missing from the snapshot keeps its prior (mean and variance).
    pub fn state_for(&self, model: &ForwardModel) -> Result<(Vec<f64>, DMatrix<f64>), CalibError> {
        let n = model.n_params();
        let mut u = model.params.prior_internal();
        let mut p = DMatrix::zeros(n, n);
        let idx: Vec<Option<usize>> = model
            .params
            .params
            .iter()
            .map(|par| self.parameters.iter().position(|s| s.name == par.name))
            .collect();
        for (k, par) in model.params.params.iter().enumerate() {
            match idx[k] {
                Some(i) => {
                    let sp = &self.parameters[i];
                    if sp.transform != par.transform || sp.unit != par.unit {
                        return Err(CalibError::Snapshot(format!(
                            "parameter {}: {} {:?} in the snapshot, {} {:?} in the model",
                            par.name, sp.unit, sp.transform, par.unit, par.transform
                        )));
                    }
                    u[k] = sp.internal;
                    for (l, j) in idx.iter().enumerate() {
                        if let Some(j) = j {
                            p[(k, l)] = self.covariance[i][*j];
                        }
                    }
                }
                None => p[(k, k)] = par.prior_std * par.prior_std,
            }
        }
        Ok((u, p))
    }
}
