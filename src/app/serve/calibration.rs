//! Continuous calibration in the daemon: every detected pass-by feeds the
//! recursive estimator, which runs on a dedicated thread off the async runtime.
//!
//! * **Channel policy.** The pipeline hands each analysed event to the worker with `try_send`
//!   on a bounded `std::sync::mpsc::sync_channel` of `queue` entries; when it is full the event
//!   is dropped and counted (`metrovib_calibration_dropped_total`): the analysis and alerting
//!   never wait for calibration. Drift results come back on a second bounded channel that
//!   the pipeline drains (non-blocking) after each analysis round and at every periodic check;
//!   if that one is full the worker drops the oldest drift status (the next one supersedes
//!   it).
//! * **Passages.** Events of different sensors whose windows overlap form one passage; a
//!   passage is complete when an event starts after its last end (or at flush/shutdown). Speed
//!   and tube come from the operator's train log when a source delivers one
//!   ([`LiveEvent::Train`](crate::source::live::LiveEvent): the replayed file's `/trains`
//!   topic, or zenoh `vib/<site>/trains`), matched as the batch does
//!   (`source::trains::match_passage`, [`TRAIN_MATCH_S`]); without an entry, the site's speed
//!   and tube 0 (`speed_source = site`). The worker keeps the last [`TRAIN_LOG_KEEP`] entries.
//! * **Bands.** As in the batch ingest (`monitor::calibration_passages::select_bands`): by default
//!   (`background = "model"`) every band the event reading resolves is used with the level of
//!   the equally long stretch before the event window attached, which the forward model adds
//!   to the train; with `background = "subtract"` a band must be `margin_db` above that
//!   stretch and is background-corrected.
//! * **Time limit.** Each update is timed; one that takes longer than `time_limit_ms` is
//!   discarded (the state before it is kept) and counted as an overrun, so a pathological
//!   passage cannot make the state depend on machine speed.
//! * **Snapshots.** The latest snapshot of the site is loaded at start; a snapshot is written
//!   every `snapshot_every` accepted passages and at shutdown.
//! * **Drift.** After every passage (accepted or rejected) the recovered irregularity per band (at the site
//!   speed) and the misfit go through [`DriftDetector`]; the pipeline turns each status into an
//!   alert observation, criterion `calibration_drift` (per band) or `calibration_misfit`, so
//!   they reach every sink through the outbox like any other alert.
//!
//! # Continuous calibration in the daemon
//!
//! Off by default. Each analysed event goes to a dedicated `calibration` thread through a bounded
//! `std::sync::mpsc::sync_channel` with `try_send` (full: the event is dropped and counted in
//! `metrovib_calibration_dropped_total`; the analysis never waits). The worker groups overlapping
//! events of different sensors into a passage, updates the filter, runs the drift detector and
//! writes snapshots; drift statuses come back on a second bounded channel that the pipeline drains
//! after every analysis round and periodic check. An update over `time_limit_ms` is discarded
//! (state kept) and counted. Speed and tube come from the operator's train log: a replay source
//! sends its file's `/vib/<site>/trains` messages (`source::trains`, `metrovib.train_passage`) as
//! `LiveEvent::Train` when it opens the file, the zenoh source subscribes to `vib/<site>/trains`,
//! and the worker matches each passage to the entry nearest its window within 20 s, as the batch
//! does (else the site speed and tube 0, `speed_source = site`). Bands are read exactly as in the
//! batch ingest (`monitor::calibration_passages::select_bands`, `monitor::calibration_passages::event_bands`, computed only when calibration is
//! on, `EventValue::calibration_bands`); with the Hann-windowed event spectrum of the criteria
//! the levels would be ≈ 1 dB too high. The event window is read with the equally long stretch
//! before it (the sample ring doubles when calibration is on). At shutdown (or the end of a
//! replay) the pipeline closes the queue and waits for the worker's last passage and final
//! snapshot (milliseconds). The forward tables come from `<site>/calibration-cache/` (the newest
//! of the variant whose site hash matches the current `site.toml`); without them the daemon logs
//! why ("run `metrovib calibrate` once") and runs on.
//!
//! The bundled `serve.toml` sets `q_roughness_db2 = 1.0`, `baseline_passages = 4`,
//! `recent_passages = 3` and `snapshot_every = 4` for the bundled file's compressed pace (with
//! 0.5 dB² the first drift alarm came only with the last passage).

pub use super::calibration_config::CalibrationConfig;
use crate::calibrate::{
    DataWindow, DriftAlert, DriftDetector, DriftOptions, ForwardModel, Kalman, KalmanOptions,
    NoiseModel, Snapshot, SpeedSource, UpdateOutcome,
};
use crate::monitor::calibration_passages::BackgroundMode;
use crate::monitor::passage_assembly::{passage_of, PassageAssembler, PassageContext};
pub use crate::monitor::passage_assembly::{EventMsg, TRAIN_LOG_KEEP};
use crate::units::TimestampNs;
use std::path::PathBuf;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

pub use crate::monitor::calibration_passages::TRAIN_MATCH_S;

/// Worker settings (from `[calibration]`).
#[derive(Debug, Clone)]
pub struct WorkerSettings {
    pub site_id: String,
    /// The track variant of the forward tables (recorded in the snapshots).
    pub variant: String,
    /// Where snapshots go (the site directory).
    pub site_dir: PathBuf,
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
        let before = self.kf.clone();
        let t0 = Instant::now();
        let outcome = self.kf.update(&self.model, &p, &self.settings.noise);
        let took = t0.elapsed();
        lock(&self.status).last_update_ms = took.as_secs_f64() * 1e3;
        let outcome = match outcome {
            Ok(o) if took <= self.settings.time_limit => o,
            Ok(_) => {
                self.kf = before;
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
            Err(e) => {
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

    /// Writes a snapshot of the current state.
    pub fn snapshot(&mut self, misfit_db: f64) {
        self.since_snapshot = 0;
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos() as i64)
            .unwrap_or(0);
        let mut snap = Snapshot::of(
            &self.model,
            &self.kf.state,
            &self.kf.covariance,
            &self.settings.site_id,
            "recursive",
            &self.settings.inputs_hash,
            &TimestampNs(now).to_utc_string(),
            misfit_db,
            0.0,
            DataWindow {
                first_utc: TimestampNs(self.first_ns.unwrap_or(0)).to_utc_string(),
                last_utc: TimestampNs(self.last_ns).to_utc_string(),
                passages: self.kf.accepted,
                rejected: self.kf.rejected,
                train_log_passages: self.train_log_passages,
            },
        );
        snap.variant = Some(self.settings.variant.clone());
        match crate::app::calibration_model::snapshot_files::write(&self.settings.site_dir, &snap) {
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
}

fn lock(m: &Mutex<CalibrationStatus>) -> std::sync::MutexGuard<'_, CalibrationStatus> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

enum ToWorker {
    Event(EventMsg),
    Train(crate::source::trains::TrainLog),
    Flush,
}

/// The pipeline's handle on the worker thread.
pub struct Calibrator {
    tx: Option<SyncSender<ToWorker>>,
    drift: Receiver<Vec<DriftAlert>>,
    pub status: Arc<Mutex<CalibrationStatus>>,
    join: Option<std::thread::JoinHandle<()>>,
    margin_db: f64,
    background: BackgroundMode,
}

impl Calibrator {
    /// Starts the worker thread.
    pub fn start(worker: Worker) -> std::io::Result<Calibrator> {
        let (tx, rx) = sync_channel::<ToWorker>(worker.settings.queue.max(1));
        let (dtx, drx) = sync_channel::<Vec<DriftAlert>>(64);
        let status = worker.status.clone();
        let (w_margin, w_background) = (worker.settings.margin_db, worker.settings.background);
        let join = std::thread::Builder::new().name("calibration".into()).spawn(move || {
            let mut w = worker;
            let send = |d: Vec<DriftAlert>| {
                if !d.is_empty() {
                    // full: the pipeline is behind; this status supersedes older ones anyway
                    let _ = dtx.try_send(d);
                }
            };
            while let Ok(msg) = rx.recv() {
                match msg {
                    ToWorker::Event(e) => send(w.on_event(e)),
                    ToWorker::Train(t) => w.on_train(t),
                    ToWorker::Flush => send(w.flush()),
                }
            }
            send(w.flush());
            let misfit = lock(&w.status).misfit_db;
            w.snapshot(misfit);
        })?;
        Ok(Calibrator {
            tx: Some(tx),
            drift: drx,
            status,
            join: Some(join),
            margin_db: w_margin,
            background: w_background,
        })
    }

    /// Offers an event; drops it (counted) when the queue is full.
    pub fn offer(&self, ev: EventMsg) {
        if let Some(tx) = &self.tx {
            if let Err(TrySendError::Full(_)) = tx.try_send(ToWorker::Event(ev)) {
                lock(&self.status).dropped += 1;
            }
        }
    }

    /// Offers a train log entry; dropped (counted with the events) when the queue is full.
    pub fn offer_train(&self, t: crate::source::trains::TrainLog) {
        if let Some(tx) = &self.tx {
            if let Err(TrySendError::Full(_)) = tx.try_send(ToWorker::Train(t)) {
                lock(&self.status).dropped += 1;
            }
        }
    }

    /// The band-selection margin over the background (`subtract` mode), dB.
    pub fn margin_db(&self) -> f64 {
        self.margin_db
    }

    /// How the background enters the calibration.
    pub fn background(&self) -> BackgroundMode {
        self.background
    }

    /// Completes the pending passage (end of a replay).
    pub fn flush(&self) {
        if let Some(tx) = &self.tx {
            let _ = tx.try_send(ToWorker::Flush);
        }
    }

    /// Drift statuses produced since the last call.
    pub fn drain(&self) -> Vec<DriftAlert> {
        let mut out = Vec::new();
        while let Ok(d) = self.drift.try_recv() {
            out.extend(d);
        }
        out
    }

    /// Closes the queue, waits for the worker (final passage and snapshot), returns the drift
    /// statuses still pending.
    pub fn shutdown(&mut self) -> Vec<DriftAlert> {
        self.tx.take();
        if let Some(j) = self.join.take() {
            let _ = j.join();
        }
        self.drain()
    }
}

/// Starts continuous calibration for the site, or says why not (logged; the daemon runs on).
pub fn start_for(site: &crate::config::Site, cfg: &CalibrationConfig) -> Option<Calibrator> {
    if !cfg.enabled {
        return None;
    }
    match build_worker(site, cfg) {
        Ok(w) => match Calibrator::start(w) {
            Ok(c) => Some(c),
            Err(e) => {
                tracing::error!(error = %e, "calibration thread not started");
                None
            }
        },
        Err(e) => {
            tracing::warn!(error = %format!("{e:#}"), "continuous calibration disabled");
            None
        }
    }
}

fn build_worker(site: &crate::config::Site, cfg: &CalibrationConfig) -> anyhow::Result<Worker> {
    use anyhow::Context;
    let (path, cached) = crate::app::calibration_model::latest_forward_cache(&site.dir, &cfg.variant)?
        .ok_or_else(|| anyhow::anyhow!("no forward tables for variant {:?} under {}/calibration-cache (run `metrovib calibrate` once)", cfg.variant, site.dir.display()))?;
    let t = cached.tables;
    let nominal = crate::calibrate::Nominal {
        eta0: t.eta0,
        fst_damping_n_s_m: t.fst_damping0,
        fastener_damping_n_s_m: t.fastener_damping0,
    };
    let (v0, v1) = t.source.range(0);
    let params = crate::app::calibration_model::params_with(
        &t.bands,
        &nominal,
        (v0 / 0.97, v1 / 1.03),
        // the daemon tracks one-third-octave bands (the drift alerts are per band)
        crate::app::calibration_model::RoughnessChoice::Bands { per_octave: 3 },
        cached.free_eta,
        cached.free_fst,
        cached.free_fastener,
    )?;
    let receiver_of = site
        .sensors
        .iter()
        .filter_map(|s| {
            t.receivers_x_m
                .iter()
                .position(|x| (x - s.distance_from_centreline_m).abs() <= 0.5)
                .map(|r| (s.id.clone(), r))
        })
        .collect();
    let nb = t.bands.len();
    let model = ForwardModel::new(t, params)
        .with_context(|| format!("forward tables {}", path.display()))?;
    let snapshot = crate::app::calibration_model::snapshot_files::latest(&site.dir)?
        .map(|(p, s)| (p.display().to_string(), s));
    let s = WorkerSettings {
        site_id: site.id.clone(),
        variant: cfg.variant.clone(),
        site_dir: site.dir.clone(),
        inputs_hash: cached.key,
        receiver_of,
        site_speed_m_s: site.model.train.speed_m_s(),
        record_s: 32.0,
        background: cfg.background,
        margin_db: cfg.margin_db,
        noise: NoiseModel::uniform(nb, cfg.sigma_db, cfg.sigma_offset_db),
        kalman: cfg.kalman(),
        drift: cfg.drift(),
        time_limit: Duration::from_secs_f64(cfg.time_limit_ms / 1e3),
        snapshot_every: cfg.snapshot_every,
        queue: cfg.queue,
    };
    tracing::info!(tables = %path.display(), snapshot = ?snapshot.as_ref().map(|s| &s.0), "continuous calibration on");
    Ok(Worker::new(model, snapshot, s, Arc::new(Mutex::new(CalibrationStatus::default()))))
}
