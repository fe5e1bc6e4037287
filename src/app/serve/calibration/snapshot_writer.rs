//! Snapshot documents of the running filter, stamped with the wall clock, written with
//! `app::calibration_model::snapshot_files` (the one writer of snapshot files).

use super::worker::WorkerSettings;
use crate::calibrate::{DataWindow, ForwardModel, Kalman, Snapshot};
use crate::units::TimestampNs;
use std::path::PathBuf;
use std::time::{SystemTime, UNIX_EPOCH};

/// The data the snapshot covers: data times of the first and last passage, and the count of
/// passages whose speed came from the train log.
pub struct Covered {
    pub first_ns: Option<i64>,
    pub last_ns: i64,
    pub train_log_passages: u64,
}

/// Writes a snapshot of `kf` now; returns the file written.
pub fn write(
    model: &ForwardModel,
    kf: &Kalman,
    settings: &WorkerSettings,
    covered: &Covered,
    misfit_db: f64,
) -> anyhow::Result<PathBuf> {
    let now = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_err(|e| anyhow::anyhow!("the system clock is before 1970: {e}"))?;
    let mut snap = Snapshot::of(
        model,
        &kf.state,
        &kf.covariance,
        &settings.site_id,
        "recursive",
        &settings.inputs_hash,
        &TimestampNs(now.as_nanos() as i64).to_utc_string(),
        misfit_db,
        0.0,
        DataWindow {
            first_utc: TimestampNs(covered.first_ns.unwrap_or(covered.last_ns)).to_utc_string(),
            last_utc: TimestampNs(covered.last_ns).to_utc_string(),
            passages: kf.accepted,
            rejected: kf.rejected,
            train_log_passages: covered.train_log_passages,
        },
    );
    snap.variant = Some(settings.variant.clone());
    crate::app::calibration_model::snapshot_files::write_to(&settings.snapshot_dir, &snap)
}
