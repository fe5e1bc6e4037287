//! The analysis pipeline task: source events in, analysis, alerting and storage batches out.
//!
//! One task owns the per-sensor analysers ([`SensorAnalyzer`]), the alert engine and the batch
//! being built; it consumes [`SourceItem`]s (replay and live alike), runs the periodic health
//! checks (offline, disk, lag, malformed, dropped) every `check_every`, and hands committed work to
//! the SQLite writer. Commit policy: immediately when a batch holds notifications (alert latency),
//! else at the latest [`COMMIT_EVERY`] after its first row, so a `kill -9` loses at most that
//! much (less than one interval). Every batch carries the engine state and the per-sensor resume
//! points, so the engine, the outbox and the resume points are always consistent.
//!
//! On restart, blocks older than a sensor's restart point are skipped. The restart point is the
//! end of its last committed interval (the resume point), or, when a pass-by was being tracked
//! at that interval's end, an earlier interval boundary a detector warm-up before that pass-by's
//! window (`IntervalValue::restart_from`; the bookkeeping is `monitor::resume`). Blocks between the two are
//! re-analysed so that the pass-by is found whole, but what the previous run already stored is
//! not stored or alerted again: intervals ending at or before the resume point, the health
//! findings of those blocks, and events triggering before the end of the last stored event.
//!
//! # Pipeline
//!
//! Replay and live sources produce the same `LiveEvent`s, so both go through one pipeline. Per
//! sensor, every `interval_s` an interval value (1/3-octave band levels with the site's analysis
//! settings, RMS, peak, VLz) is computed and assessed against the sensor's criteria, and the
//! foundation's detector finds pass-by events, analysed with the replay's one-window method.
//! Gaps, overlaps, time jumps, NaN/Inf and the clipping / clock / self-test flags are never
//! analysed: they end the segment (detector and interval restart) and become health findings
//! (`HealthCondition::BLOCK`: `gap`, `non_finite`, `clipping`, `clock`, `selftest`).
//!
//! Sensors in parallel: the pipeline takes what is queued (up to 256 events), analyses each
//! sensor's blocks on the rayon pool, then applies the outputs in arrival order, so alerts and
//! their sequence numbers are those of one-by-one handling. The event spectrum is computed once;
//! inactive alert observations without state skip building the notification texts.
//!
//! # Offline rule
//!
//! `offline` is raised when there is no data, or the liveliness token is gone, for `offline_s`.
//! It is not evaluated once every replay source has ended. The silence is counted in the
//! daemon's data time from the moment the sensor's last block *arrived*, not from that block's
//! own timestamp, so a sensor whose clock runs behind the others but keeps delivering stays
//! online (test `serve_pipeline::a_sensor_with_a_lagging_clock_is_not_offline_while_it_delivers`,
//! 40 s behind). Tick conditions (`offline`, `disk`, `lag`) run every `check_every_s`.

use super::recorder::{PendingFile, Recorder, StageCmd};
use super::replay_source::SourceItem;
use super::settings::ServeSettings;
use super::status::DaemonStatus;
use crate::alert::{AlertEngine, EngineState, Notification};
use crate::config::Site;
use crate::monitor::health_rows::{HealthLog, HEALTH_ROW_EVERY_S};
use crate::monitor::resume::ResumePoints;
use crate::monitor::sensor_analysis::{BlockOutput, SensorAnalyzer};
use crate::sample::SampleBlock;
use crate::sink::sqlite::writer::WriterCmd;
use crate::sink::sqlite::{Batch, Retention};
use crate::source::live::LiveEvent;
use crate::units::TimestampNs;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{mpsc, watch};
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

mod apply;
mod checks;

/// Longest time a batch without notifications waits before it is committed.
pub const COMMIT_EVERY: Duration = Duration::from_millis(250);

/// Most source events taken from the queue for one analysis round. Only what is already
/// queued is taken (a live source delivers one block at a time and waits for nothing); a replay
/// running ahead fills rounds, whose sensors are analysed in parallel.
pub const ANALYSIS_BATCH: usize = 256;

/// Retention runs on the first periodic check and then every this many checks (with the
/// default `check_every_s` of 1 s, every ten minutes): deleting by age is cheap but not free,
/// and rows older than the retention by minutes do no harm.
pub const RETENTION_EVERY_CHECKS: u64 = 600;

/// The sensor name used for daemon-wide health conditions.
pub const DAEMON: &str = "daemon";

/// Settings the pipeline takes from the configuration (reloadable ones are re-read on SIGHUP).
#[derive(Debug, Clone)]
pub struct PipelineSettings {
    pub interval_s: f64,
    pub state_dir: PathBuf,
    pub state_cap_bytes: Option<u64>,
    pub events_dir: Option<PathBuf>,
    pub retention: Retention,
    pub check_every: Duration,
}

impl PipelineSettings {
    pub fn from_settings(c: &ServeSettings) -> PipelineSettings {
        PipelineSettings {
            interval_s: c.interval_s(),
            events_dir: c.events_dir.clone(),
            state_cap_bytes: c.state_cap_bytes,
            state_dir: c.state_dir.clone(),
            retention: c.retention,
            check_every: c.check_every,
        }
    }
}

/// What the apply phase needs of a block once the block itself went to its analyser.
struct BlockMeta {
    channel: String,
    t0: TimestampNs,
    end: TimestampNs,
    n: u64,
}

/// One sensor's share of an analysis round: topic, its analyser, its blocks (item index, block).
type Group = (String, SensorAnalyzer, Vec<(usize, SampleBlock)>);

/// A source event waiting for the apply phase.
enum Pending {
    Block(BlockMeta),
    Other(LiveEvent),
}

/// The pipeline state.
pub struct Pipeline {
    site: Arc<Site>,
    settings: PipelineSettings,
    analyzers: BTreeMap<String, SensorAnalyzer>,
    engine: AlertEngine,
    shared: Arc<DaemonStatus>,
    /// Event files are written, and batches forwarded to the SQLite writer, by this stage.
    stage: Recorder,
    /// Event files of the current batch (written before the batch is committed).
    pending_files: Vec<PendingFile>,
    resume: ResumePoints,
    batch: Batch,
    batch_since: Option<Instant>,
    presence: BTreeMap<String, (bool, TimestampNs)>,
    /// Per sensor, the daemon's data-time "now" when its last block arrived: the offline rule
    /// measures silence from it, so a sensor whose clock runs behind the others (but keeps
    /// delivering) is not taken for silent.
    seen_at: BTreeMap<String, TimestampNs>,
    /// Coalesces the per-block health findings into history rows.
    health_log: HealthLog,
    latest: Option<(TimestampNs, Instant)>,
    malformed_since_check: u64,
    dropped_since_check: u64,
    max_lag_since_check: f64,
    checks: u64,
    /// Continuous calibration (`[calibration]`), if enabled and its tables exist.
    calibration: Option<super::calibration::Calibrator>,
    calibration_warning_db: f64,
}

impl Pipeline {
    /// A pipeline resuming from the persisted engine state and resume points. Errors only if
    /// the event-recording stage's thread cannot be started.
    pub fn new(
        site: Arc<Site>,
        cfg: &ServeSettings,
        engine_state: EngineState,
        resume: ResumePoints,
        shared: Arc<DaemonStatus>,
        writer: mpsc::Sender<WriterCmd>,
    ) -> std::io::Result<Pipeline> {
        let stage = Recorder::spawn(writer, shared.clone())?;
        let engine =
            AlertEngine::new(engine_state, cfg.level_rules.clone(), cfg.health_rules.clone());
        let site_ref = site.clone();
        let calibration =
            super::calibration::start_for(&site_ref, &cfg.calibration, &cfg.state_dir);
        if let (Some(c), Ok(mut slot)) = (&calibration, shared.calibration.lock()) {
            *slot = Some(c.status.clone());
        }
        {
            let mut st = shared.lock();
            st.active_alerts = engine.active().into_iter().cloned().collect();
        }
        Ok(Pipeline {
            site,
            settings: PipelineSettings::from_settings(cfg),
            analyzers: BTreeMap::new(),
            engine,
            shared,
            stage,
            pending_files: Vec::new(),
            resume,
            batch: Batch::default(),
            batch_since: None,
            presence: BTreeMap::new(),
            seen_at: BTreeMap::new(),
            health_log: HealthLog::new(HEALTH_ROW_EVERY_S),
            latest: None,
            malformed_since_check: 0,
            dropped_since_check: 0,
            max_lag_since_check: 0.0,
            checks: 0,
            calibration,
            calibration_warning_db: cfg.calibration.warning_margin_db,
        })
    }

    /// Applies a reloaded configuration: alert and health thresholds, retention, checks. The
    /// alert state, the analysers and the sources are kept.
    pub fn reload(&mut self, cfg: &ServeSettings) {
        self.engine.set_rules(cfg.level_rules.clone(), cfg.health_rules.clone());
        let interval_s = self.settings.interval_s;
        self.settings = PipelineSettings { interval_s, ..PipelineSettings::from_settings(cfg) };
        self.shared.lock().reloads += 1;
    }

    fn site_id(&self) -> String {
        self.site.id.clone()
    }

    /// Handles one source event.
    pub async fn handle(&mut self, item: SourceItem) {
        self.handle_many(vec![item]).await;
    }

    /// Handles a run of source events in their order. The blocks among them are analysed first,
    /// sensors in parallel (each sensor's blocks in order, on the rayon pool); then every event
    /// is applied in arrival order, so alerts, rows and their sequence numbers are exactly those
    /// of one-by-one handling. Valid because a sensor's analysis depends only on its own blocks.
    pub async fn handle_many(&mut self, items: Vec<SourceItem>) {
        let mut pending = Vec::with_capacity(items.len());
        let mut blocks = Vec::new();
        for (i, item) in items.into_iter().enumerate() {
            match item.event {
                LiveEvent::Block(b) => {
                    let meta = BlockMeta {
                        channel: b.channel.clone(),
                        t0: b.t0,
                        end: b.t0.add_seconds(b.duration_s()),
                        n: b.len() as u64,
                    };
                    blocks.push((i, b));
                    pending.push((item.sent, Pending::Block(meta)));
                }
                other => pending.push((item.sent, Pending::Other(other))),
            }
        }
        let mut outputs = self.analyse_blocks(blocks, pending.len());
        for (i, (sent, p)) in pending.into_iter().enumerate() {
            let out = outputs.get_mut(i).and_then(Option::take);
            self.apply(sent, p, out);
        }
        // one commit per round: the notifications of a burst (every sensor closing its interval
        // at the same block boundary) go to SQLite and the sinks together
        self.maybe_commit().await;
    }

    /// Runs the analysers on `blocks` (item index, block), creating analysers on first sight;
    /// one output per item index (of `n_items`), `None` for non-blocks and skipped blocks.
    fn analyse_blocks(
        &mut self,
        blocks: Vec<(usize, SampleBlock)>,
        n_items: usize,
    ) -> Vec<Option<BlockOutput>> {
        let mut jobs: BTreeMap<String, Vec<(usize, SampleBlock)>> = BTreeMap::new();
        for (i, b) in blocks {
            let site = self.site.clone();
            let interval_s = self.settings.interval_s;
            let calibrating = self.calibration.is_some();
            let an = self.analyzers.entry(b.channel.clone()).or_insert_with(|| {
                let mut a = SensorAnalyzer::new(&site, &b.channel, &b.sensor_id, interval_s);
                if calibrating {
                    a.enable_calibration_spectra();
                }
                a
            });
            let sensor = an.sensor.clone();
            if !self.resume.skip(&sensor, b.t0) {
                jobs.entry(b.channel.clone()).or_default().push((i, b));
            }
        }
        let mut groups: Vec<Group> = jobs
            .into_iter()
            .filter_map(|(topic, blocks)| {
                let an = self.analyzers.remove(&topic)?;
                Some((topic, an, blocks))
            })
            .collect();
        let run = |g: &mut Group| {
            std::mem::take(&mut g.2)
                .into_iter()
                .map(|(i, b)| (i, g.1.push(b)))
                .collect::<Vec<(usize, BlockOutput)>>()
        };
        let results: Vec<Vec<(usize, BlockOutput)>> = if groups.len() > 1 {
            use rayon::prelude::*;
            let mut par = || groups.par_iter_mut().map(run).collect();
            // On the multi-thread runtime, tell tokio this worker is busy for a while.
            if tokio::runtime::Handle::try_current()
                .is_ok_and(|h| h.runtime_flavor() == tokio::runtime::RuntimeFlavor::MultiThread)
            {
                tokio::task::block_in_place(par)
            } else {
                par()
            }
        } else {
            groups.iter_mut().map(run).collect()
        };
        for (topic, an, _) in groups {
            self.analyzers.insert(topic, an);
        }
        let mut out: Vec<Option<BlockOutput>> = (0..n_items).map(|_| None).collect();
        for (i, o) in results.into_iter().flatten() {
            out[i] = Some(o);
        }
        out
    }

    /// Starts the batch's commit clock (`COMMIT_EVERY`) unless it is already running.
    fn start_commit_clock(&mut self) {
        self.batch_since.get_or_insert_with(Instant::now);
    }

    /// Data time "now": the latest data time plus the wall time since it arrived.
    fn now_data(&self, now: Instant) -> Option<TimestampNs> {
        self.latest.map(|(t, at)| t.add_seconds(now.saturating_duration_since(at).as_secs_f64()))
    }

    fn push_notifications(&mut self, ns: Vec<Notification>) {
        if ns.is_empty() {
            return;
        }
        {
            let mut st = self.shared.lock();
            st.counters.notifications += ns.len() as u64;
            st.active_alerts = self.engine.active().into_iter().cloned().collect();
        }
        self.batch.notifications.extend(ns);
        self.start_commit_clock();
    }

    /// Drift statuses of the calibration worker (and `extra`) into the alert engine.
    fn calibration_drift(&mut self, extra: Vec<crate::calibrate::DriftAlert>) {
        let Some(c) = &self.calibration else { return };
        let mut d = c.drain();
        d.extend(extra);
        if d.is_empty() {
            return;
        }
        let site = self.site_id();
        let ns = crate::monitor::alert_observations::observe_drift(
            &mut self.engine,
            &site,
            &d,
            self.calibration_warning_db,
        );
        self.push_notifications(ns);
    }

    /// The calibration worker's status (metrics, tests).
    pub fn calibration_status(&self) -> Option<super::calibration::CalibrationStatus> {
        self.calibration
            .as_ref()
            .map(|c| c.status.lock().unwrap_or_else(|e| e.into_inner()).clone())
    }

    async fn maybe_commit(&mut self) {
        let due = !self.batch.notifications.is_empty()
            || self.batch_since.is_some_and(|s| s.elapsed() >= COMMIT_EVERY);
        if due {
            self.commit().await;
        }
    }

    /// Commits the current batch (with the engine state) now.
    pub async fn commit(&mut self) {
        if self.batch.is_empty() {
            return;
        }
        let mut b = std::mem::take(&mut self.batch);
        self.batch_since = None;
        b.engine_state_json = match serde_json::to_string(self.engine.state()) {
            Ok(json) => Some(json),
            Err(e) => {
                // The state is strings, numbers and string-keyed maps: only a logic error gets
                // here. The stored state stays the previous batch's, so a restart may repeat
                // this batch's alert state changes (sinks de-duplicate by seq).
                tracing::error!(error = %e, "alert engine state not serialisable; not stored");
                None
            }
        };
        let files = std::mem::take(&mut self.pending_files);
        if self.stage.send(StageCmd { files, then: WriterCmd::Batch(Box::new(b)) }).await.is_err() {
            tracing::error!("event-recording stage is gone; batch lost");
        }
    }

    /// Ends the streams (shutdown or end of replay): running events are reported, the last
    /// batch is committed.
    pub async fn finish(&mut self) {
        let topics: Vec<String> = self.analyzers.keys().cloned().collect();
        for t in topics {
            let Some(an) = self.analyzers.get_mut(&t) else { continue };
            let sensor = an.sensor.clone();
            let out = an.finish();
            self.apply_output(&sensor, out);
        }
        if let Some(c) = self.calibration.as_mut() {
            // The worker completes its last passage and writes its snapshot; waiting for it
            // blocks this task for that long (milliseconds: one update and one file), once,
            // on the shutdown path.
            let rest = c.shutdown();
            self.calibration_drift(rest);
        }
        self.commit().await;
        // everything queued is written and handed to the SQLite writer before this returns
        self.stage.finish().await;
    }

    /// The engine's state (tests).
    pub fn engine(&self) -> &AlertEngine {
        &self.engine
    }
}

/// Runs the pipeline until the source channel closes (all sources ended or were stopped),
/// then finishes it. Reloaded configs arrive on `reload`.
pub async fn run(
    mut p: Pipeline,
    mut rx: mpsc::Receiver<SourceItem>,
    mut reload: watch::Receiver<Arc<ServeSettings>>,
    cancel: CancellationToken,
) -> Pipeline {
    let mut tick = tokio::time::interval(p.settings.check_every);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut reload_open = true;
    let mut commit_tick = tokio::time::interval(COMMIT_EVERY);
    commit_tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    loop {
        tokio::select! {
            item = rx.recv() => match item {
                Some(item) => {
                    // take what is already queued (up to ANALYSIS_BATCH) so the blocks of
                    // different sensors can be analysed in parallel
                    let mut items = vec![item];
                    while items.len() < ANALYSIS_BATCH {
                        match rx.try_recv() {
                            Ok(i) => items.push(i),
                            Err(_) => break,
                        }
                    }
                    p.handle_many(items).await;
                    p.shared.lock().queue_len = rx.len();
                }
                None => break,
            },
            _ = tick.tick() => p.check().await,
            _ = commit_tick.tick() => p.maybe_commit().await,
            r = reload.changed(), if reload_open => match r {
                Ok(()) => {
                    let cfg = reload.borrow_and_update().clone();
                    p.reload(&cfg);
                    tracing::info!("configuration reloaded (alert, health, retention settings)");
                }
                // The reload sender is gone (tests, or shutdown): no more reloads.
                Err(_) => reload_open = false,
            },
            // Shutdown: sources stop and drop their senders; keep draining until the channel
            // is closed, so nothing already read is lost.
            _ = cancel.cancelled(), if !rx.is_closed() => rx.close(),
        }
    }
    p.finish().await;
    p
}
