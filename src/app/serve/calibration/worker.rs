//! The calibration worker: the state the `calibration` thread owns (forward model, filter,
//! drift detector, passage assembler) and what it does with each event and train log entry:
//! assemble passages, update the filter within its time limit, feed the drift detector, write
//! a snapshot every `snapshot_every` accepted passages.

use super::snapshot_writer::{self, Covered};
use super::time_limit::{update_within, Timed};
use crate::calibrate::{
    DriftAlert, DriftDetector, DriftOptions, ForwardModel, Kalman, KalmanOptions, NoiseModel,
    Snapshot, SpeedSource, UpdateOutcome,
};
use crate::monitor::calibration_passages::BackgroundMode;
use crate::monitor::passage_assembly::{passage_of, EventMsg, PassageAssembler, PassageContext};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Worker settings (from `[calibration]`).
#[derive(Debug, Clone)]
pub struct WorkerSettings {
    pub site_id: String,
    /// The track variant of the forward tables (recorded in the snapshots).
    pub variant: String,
    /// Where snapshots go (`<state_dir>/snapshots`: never the site, which may be read-only).
    pub snapshot_dir: PathBuf,
    pub inputs_hash: String,
    pub receiver_of: Vec<(String, usize)>,
    pub site_speed_m_s: f64,
    pub record_s: f64,
    /// How the background before the event enters ([`BackgroundMode`]).
    pub background: BackgroundMode,
    /// `subtract` mode: a band is used when this far above the background, dB.
    pub margin_db: f64,
    pub noise: NoiseModel,
    pub kalman: KalmanOptions,
    pub drift: DriftOptions,
    pub time_limit: Duration,
    pub snapshot_every: u64,
    pub queue: usize,
}

/// What the metrics and the status page show.
#[derive(Debug, Clone, Default)]
pub struct CalibrationStatus {
    /// (name, value, std, unit)
    pub parameters: Vec<(String, f64, f64, String)>,
    pub misfit_db: f64,
    pub accepted: u64,
    pub rejected: u64,
    pub dropped: u64,
    pub overruns: u64,
    pub snapshots: u64,
    pub snapshot_errors: u64,
    pub last_update_ms: f64,
    pub last_rejection: Option<String>,
    pub snapshot_loaded: Option<String>,
}

/// The estimator state the worker thread owns.
pub struct Worker {
    pub model: ForwardModel,
    pub kf: Kalman,
    pub drift: DriftDetector,
    pub settings: WorkerSettings,
    /// The events of the passage being assembled and the operator's train log.
    passages: PassageAssembler,
    /// Passages so far whose speed and tube came from the train log.
    train_log_passages: u64,
    first_ns: Option<i64>,
    last_ns: i64,
    since_snapshot: u64,
    status: Arc<Mutex<CalibrationStatus>>,
}

impl Worker {
    pub fn new(
        model: ForwardModel,
        snapshot: Option<(String, Snapshot)>,
        s: WorkerSettings,
        status: Arc<Mutex<CalibrationStatus>>,
    ) -> Worker {
        let state = snapshot.as_ref().and_then(|(path, sn)| match sn.state_for(&model) {
            Ok(st) => Some(st),
            Err(e) => {
                // The estimator starts from the priors instead; said once, at start.
                tracing::warn!(snapshot = %path, error = %e, "calibration snapshot does not fit the forward model; starting from the priors");
                None
            }
        });
        let kf = Kalman::new(&model, state, s.kalman.clone());
        let bands_hz = model.tables.bands.iter().map(|b| b.nominal_hz).collect();
        if let Some((p, _)) = &snapshot {
            lock(&status).snapshot_loaded = Some(p.clone());
        }
        let w = Worker {
            drift: DriftDetector::new(s.drift.clone(), bands_hz),
            model,
            kf,
            settings: s,
            passages: PassageAssembler::default(),
            train_log_passages: 0,
            first_ns: None,
            last_ns: 0,
            since_snapshot: 0,
            status,
        };
        w.publish(None);
        w
    }

    fn publish(&self, misfit: Option<f64>) {
        let mut st = lock(&self.status);
        let sd = self.kf.std_internal();
        st.parameters = self
            .model
            .params
            .params
            .iter()
            .enumerate()
            .map(|(k, p)| {
                (
                    p.name.clone(),
                    p.to_physical(self.kf.state[k]),
                    p.physical_std(self.kf.state[k], sd[k]),
                    p.unit.clone(),
                )
            })
            .collect();
        if let Some(m) = misfit {
            st.misfit_db = m;
        }
        st.accepted = self.kf.accepted;
    }

    /// One train log entry (kept for matching the passages to come).
    pub fn on_train(&mut self, t: crate::source::trains::TrainLog) {
        self.passages.on_train(t);
    }

    /// One event; returns the drift statuses of the passage it completed, if any.
    pub fn on_event(&mut self, ev: EventMsg) -> Vec<DriftAlert> {
        match self.passages.on_event(ev) {
            Some(done) => self.complete(&done),
            None => Vec::new(),
        }
    }

    /// Completes the pending passage: update, drift, periodic snapshot.
    pub fn flush(&mut self) -> Vec<DriftAlert> {
        let events = self.passages.take();
        self.complete(&events)
    }

    /// Calibrates on the passage `events` form: update, drift, periodic snapshot.
    fn complete(&mut self, events: &[EventMsg]) -> Vec<DriftAlert> {
        let ctx = PassageContext {
            bands: &self.model.tables.bands,
            receiver_of: &self.settings.receiver_of,
            record_s: self.settings.record_s,
            site_speed_m_s: self.settings.site_speed_m_s,
        };
        let Some(p) = passage_of(events, self.passages.trains(), &ctx) else { return Vec::new() };
        if p.obs.is_empty() {
            return Vec::new();
        }
        let (timed, took) = update_within(
            &mut self.kf,
            &self.model,
            &p,
            &self.settings.noise,
            self.settings.time_limit,
        );
        lock(&self.status).last_update_ms = took.as_secs_f64() * 1e3;
        let outcome = match timed {
            Timed::Done(o) => o,
            Timed::Overrun => {
                let mut st = lock(&self.status);
                st.overruns += 1;
                st.last_rejection = Some(format!(
                    "update took {:.0} ms > limit {:.0} ms; discarded",
                    took.as_secs_f64() * 1e3,
                    self.settings.time_limit.as_secs_f64() * 1e3
                ));
                tracing::warn!(passage = %p.id, ms = took.as_secs_f64() * 1e3, "calibration update over its time limit; discarded");
                return Vec::new();
            }
            Timed::Failed(e) => {
                tracing::warn!(passage = %p.id, error = %e, "calibration update failed");
                return Vec::new();
            }
        };
        self.first_ns.get_or_insert(p.time_ns);
        self.last_ns = p.time_ns;
        if p.speed_source == SpeedSource::TrainsTopic {
            self.train_log_passages += 1;
        }
        match outcome {
            UpdateOutcome::Rejected { reason, misfit_db, .. } => {
                tracing::info!(passage = %p.id, %reason, "calibration: passage rejected");
                {
                    let mut st = lock(&self.status);
                    st.rejected += 1;
                    st.last_rejection = Some(reason);
                }
                // the misfit of rejected passages counts too: a model that no longer fits gets
                // its passages rejected
                let rough =
                    self.model.recovered_roughness_db(&self.kf.state, self.settings.site_speed_m_s);
                self.drift.observe(p.time_ns, &rough, misfit_db)
            }
            UpdateOutcome::Accepted { misfit_db, change_assumed, .. } => {
                if change_assumed {
                    tracing::info!(passage = %p.id, "calibration: track change assumed (irregularity covariance raised)");
                }
                self.publish(Some(misfit_db));
                let rough =
                    self.model.recovered_roughness_db(&self.kf.state, self.settings.site_speed_m_s);
                let st = self.drift.observe(p.time_ns, &rough, misfit_db);
                self.since_snapshot += 1;
                if self.settings.snapshot_every > 0
                    && self.since_snapshot >= self.settings.snapshot_every
                {
                    self.snapshot(misfit_db);
                }
                st
            }
        }
    }

    /// Writes a snapshot of the current state (counted; a failure is logged and counted).
    pub fn snapshot(&mut self, misfit_db: f64) {
        self.since_snapshot = 0;
        let covered = Covered {
            first_ns: self.first_ns,
            last_ns: self.last_ns,
            train_log_passages: self.train_log_passages,
        };
        match snapshot_writer::write(&self.model, &self.kf, &self.settings, &covered, misfit_db) {
            Ok(p) => {
                lock(&self.status).snapshots += 1;
                tracing::info!(file = %p.display(), "calibration snapshot written");
            }
            Err(e) => {
                lock(&self.status).snapshot_errors += 1;
                tracing::error!(error = %format!("{e:#}"), "calibration snapshot failed");
            }
        }
    }

    /// The status the metrics and the status page read.
    pub fn status(&self) -> &Arc<Mutex<CalibrationStatus>> {
        &self.status
    }
}

/// The status, also after a thread panicked while holding it (the counters stay readable).
pub(super) fn lock(m: &Mutex<CalibrationStatus>) -> std::sync::MutexGuard<'_, CalibrationStatus> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}
