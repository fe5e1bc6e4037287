//! Continuous calibration in the daemon: every detected pass-by feeds the recursive estimator
//! (`calibrate::Kalman`), which runs on a dedicated `calibration` thread off the async runtime.
//! Off by default (`[calibration] enabled`).
//!
//! Who owns what: the pipeline task owns the [`Calibrator`] (the queue's sender, the drift
//! receiver and the thread's join handle); the thread owns the [`Worker`] (forward model,
//! filter, drift detector, passage assembler). Files: `worker` (passages → updates → drift),
//! `time_limit` (the timed update and its rollback), `snapshot_writer` (snapshot documents with
//! the wall clock), `thread` (the thread, its two bounded channels and their policies); this
//! file starts it all from the site's forward tables and latest snapshot.
//!
//! * **Channels.** The pipeline hands each analysed event to the worker with `try_send` on a
//!   bounded `std::sync::mpsc::sync_channel` of `queue` entries; when it is full the event is
//!   dropped and counted (`metrovib_calibration_dropped_total`): the analysis and alerting never
//!   wait for calibration. Drift statuses come back on a second bounded channel (64) that the
//!   pipeline drains (non-blocking) after each analysis round and at every periodic check; if
//!   that one is full the worker drops the status (the next one supersedes it).
//! * **Passages.** Events of different sensors whose windows overlap form one passage
//!   (`monitor::passage_assembly`); a passage is complete when an event starts after its last
//!   end (or at flush/shutdown). Speed and tube come from the operator's train log when a source
//!   delivers one ([`LiveEvent::Train`](crate::source::live::LiveEvent): the replayed file's
//!   `/vib/<site>/trains` topic, or zenoh `vib/<site>/trains`), matched as the batch does
//!   (`source::trains::match_passage`, [`TRAIN_MATCH_S`]); without an entry, the site's speed
//!   and tube 0 (`speed_source = site`). The worker keeps the last [`TRAIN_LOG_KEEP`] entries.
//! * **Bands.** As in the batch ingest (`monitor::calibration_passages::select_bands` and
//!   `event_bands`, computed only when calibration is on, `EventValue::calibration_bands`): by
//!   default (`background = "model"`) every band the event reading resolves is used with the
//!   level of the equally long stretch before the event window attached, which the forward
//!   model adds to the train; with `background = "subtract"` a band must be `margin_db` above
//!   that stretch and is background-corrected. (With the Hann-windowed event spectrum of the
//!   criteria the levels would be ≈ 1 dB too high.) The sample ring doubles when calibration is
//!   on, so the stretch before the window is still there.
//! * **Time limit.** Each update is timed; one that takes longer than `time_limit_ms` is
//!   discarded (the state before it is kept) and counted as an overrun, so a pathological
//!   passage cannot make the state depend on machine speed.
//! * **Snapshots.** At start the newest snapshot of `<state_dir>/snapshots/` (the daemon's
//!   own) and `<site>/snapshots/` (committed or written by the batch `calibrate`) is loaded; a
//!   snapshot is written into `<state_dir>/snapshots/` (never into the site, which the unit's
//!   `ProtectSystem=strict` keeps read-only) every `snapshot_every` accepted passages and at
//!   shutdown, when the pipeline closes the
//!   queue and waits for the worker's last passage and final snapshot (milliseconds).
//! * **Drift.** After every passage (accepted or rejected) the recovered irregularity per band
//!   (at the site speed) and the misfit go through `calibrate::DriftDetector`; the pipeline
//!   turns each status into an alert observation, criterion `calibration_drift` (per band) or
//!   `calibration_misfit`, so they reach every sink through the outbox like any other alert.
//! * **Tables.** The forward tables come from `<site>/calibration-cache/` (the newest of the
//!   variant whose site hash matches the current `site.toml`); without them the daemon logs why
//!   ("run `metrovib calibrate` once") and runs on.
//!
//! The bundled `serve.toml` sets `q_roughness_db2 = 1.0`, `baseline_passages = 4`,
//! `recent_passages = 3` and `snapshot_every = 4` for the bundled file's compressed pace (with
//! 0.5 dB² the first drift alarm came only with the last passage).

mod snapshot_writer;
mod thread;
mod time_limit;
mod worker;

pub use super::calibration_config::CalibrationConfig;
pub use crate::monitor::calibration_passages::TRAIN_MATCH_S;
pub use crate::monitor::passage_assembly::{EventMsg, TRAIN_LOG_KEEP};
pub use thread::Calibrator;
pub use worker::{CalibrationStatus, Worker, WorkerSettings};

use crate::calibrate::{ForwardModel, NoiseModel};
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Starts continuous calibration for the site, or says why not (logged; the daemon runs on).
pub fn start_for(
    site: &crate::config::Site,
    cfg: &CalibrationConfig,
    state_dir: &Path,
) -> Option<Calibrator> {
    if !cfg.enabled {
        return None;
    }
    match build_worker(site, cfg, state_dir) {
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

fn build_worker(
    site: &crate::config::Site,
    cfg: &CalibrationConfig,
    state_dir: &Path,
) -> anyhow::Result<Worker> {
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
    // The daemon's own snapshots (state) and the site's committed or batch ones: the newest.
    let snapshot_dir = state_dir.join("snapshots");
    let dirs = [
        snapshot_dir.clone(),
        crate::app::calibration_model::snapshot_files::snapshot_dir(&site.dir),
    ];
    let snapshot = crate::app::calibration_model::snapshot_files::latest_in(&dirs)?
        .map(|(p, s)| (p.display().to_string(), s));
    let s = WorkerSettings {
        site_id: site.id.clone(),
        variant: cfg.variant.clone(),
        snapshot_dir,
        inputs_hash: cached.key,
        receiver_of,
        site_speed_m_s: site.model()?.train.speed_m_s(),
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
