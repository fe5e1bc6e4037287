//! Continuous model calibration (issue 6; ground-and-piles §5): the parameters θ with priors and
//! bounds, the band-wise forward model in dB with analytic Jacobians, the batch MAP
//! Levenberg–Marquardt fit with its identifiability diagnostics, the recursive (extended Kalman)
//! estimator with innovation gating, drift detection and the versioned snapshot documents.
//!
//! Pure like `model`: no IO, no clock, no async. Time comes in as `TimestampNs` values with the
//! data; snapshots are (de)serialised to and from TOML strings, the app layer writes the files.
//!
//! Files, one concept each:
//! * `params`: [`Param`], [`ParamSet`], transforms (η = exp(p)), priors and bounds.
//! * `grid`: [`GridTable`], a per-band multilinear table with its axis derivatives.
//! * `forward`: [`ForwardModel`] and the measured [`PassageObs`]; predictions and Jacobians.
//! * `normal`: accumulation of the marginalised normal equations (per-passage offset o_p).
//! * `linalg`: the few dense symmetric operations (faer eigen/Cholesky).
//! * `lm`: the batch MAP Levenberg–Marquardt fit ([`fit_batch`]).
//! * `diagnostics`: posterior covariance, correlations, cond(JᵀWJ), identifiability warnings.
//! * `kalman`: the recursive estimator ([`Kalman`]) with gating and change handling.
//! * `drift`: drift detection on the recursive history ([`DriftDetector`]).
//! * `snapshot`: the versioned snapshot document ([`Snapshot`]).

mod diagnostics;
mod drift;
mod forward;
mod grid;
mod kalman;
mod linalg;
mod lm;
mod normal;
mod params;
mod snapshot;

pub use diagnostics::{diagnose, Diagnostics, DiagnosticsOptions};
pub use drift::{DriftAlert, DriftDetector, DriftKind, DriftOptions};
pub use forward::{
    eta_attenuation_db, BandInfo, ForwardModel, Obs, PassageObs, SpeedSource, Tables,
    ATTENUATION_DB,
};
pub use grid::GridTable;
pub use kalman::{Kalman, KalmanOptions, UpdateOutcome};
pub use lm::{estimate_noise, fit_batch, FitOptions, FitResult};
pub use normal::{passage_covariance, NoiseModel, Normal, PassageFit};
pub use params::{default_params, Nominal, Param, ParamKind, ParamSet, RoughnessSpec, Transform};
pub use snapshot::{DataWindow, SnapParam, Snapshot, SNAPSHOT_SCHEMA};

/// Errors of the calibration core; each names the field or value at fault.
#[derive(Debug, thiserror::Error)]
pub enum CalibError {
    #[error("{key}: {reason}")]
    Invalid { key: String, reason: String },
    #[error("no usable observations: {0}")]
    NoData(String),
    #[error("linear algebra: {0}")]
    Numerical(String),
    #[error("snapshot: {0}")]
    Snapshot(String),
}

pub(crate) fn invalid(key: impl Into<String>, reason: impl Into<String>) -> CalibError {
    CalibError::Invalid { key: key.into(), reason: reason.into() }
}
