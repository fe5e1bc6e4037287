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
//! window ([`super::analysis::IntervalValue::restart_from`]). Blocks between the two are
//! re-analysed so that the pass-by is found whole, but what the previous run already stored is
//! not stored or alerted again: intervals ending at or before the resume point, the health
//! findings of those blocks, and events triggering before the end of the last stored event.

use super::analysis::{BlockOutput, EventValue, IntervalValue, SensorAnalyzer};
use super::config::ServeConfig;
use super::observe;
use super::recorder::{PendingFile, Recorder, StageCmd};
use super::replay_source::SourceItem;
use super::status::{BandValue, MarginValue, Shared};
use crate::alert::{rules, AlertEngine, EngineState, HealthObservation};
use crate::app::convert;
use crate::config::Site;
use crate::sample::SampleBlock;
use crate::sink::mcap_events::{BandLevel, EventRecording, EventStats};
use crate::sink::sqlite::writer::WriterCmd;
use crate::sink::sqlite::{Batch, EventRow, HealthRow, IntervalRow, Retention};
use crate::sink::Notification;
use crate::source::live::LiveEvent;
use crate::units::{Decibel, LevelRef, TimestampNs};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{mpsc, watch};
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

/// Longest time a batch without notifications waits before it is committed.
pub const COMMIT_EVERY: Duration = Duration::from_millis(250);

/// Most source events taken from the queue for one analysis round. Only what is already
/// queued is taken (a live source delivers one block at a time and waits for nothing); a replay
/// running ahead fills rounds, whose sensors are analysed in parallel.
pub const ANALYSIS_BATCH: usize = 256;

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
    pub fn from_config(c: &ServeConfig) -> PipelineSettings {
        let day = 86_400e9;
        let state_dir = c.state_dir();
        PipelineSettings {
            interval_s: c.interval_s,
            events_dir: c.events.record_mcap.then(|| state_dir.join("events")),
            state_cap_bytes: c.health.state_cap_mb.map(|m| (m * 1048576.0) as u64),
            state_dir,
            retention: Retention {
                intervals_ns: (c.retention.intervals_days * day) as i64,
                events_ns: (c.retention.events_days * day) as i64,
                alerts_ns: (c.retention.alerts_days * day) as i64,
                health_ns: (c.retention.health_days * day) as i64,
            },
            check_every: Duration::from_secs_f64(c.health.check_every_s),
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

/// What a restarted daemon knows of the previous run, per sensor (read from the store).
#[derive(Debug, Clone, Default)]
pub struct ResumePoints {
    /// End of the last committed interval, ns.
    pub resume: BTreeMap<String, i64>,
    /// Where analysis restarts, ns (≤ the resume point; absent: the resume point).
    pub restart: BTreeMap<String, i64>,
    /// End of the latest stored event, ns.
    pub event_ends: BTreeMap<String, i64>,
}

impl ResumePoints {
    /// The sensors whose replay re-analyses a stretch before its resume point (a pass-by was
    /// being tracked when the previous run stopped), with the stretch, s.
    pub fn rewound(&self) -> Vec<(&str, f64)> {
        self.restart
            .iter()
            .filter_map(|(s, t)| {
                let r = self.resume.get(s)?;
                (t < r).then(|| (s.as_str(), (r - t) as f64 / 1e9))
            })
            .collect()
    }

    /// Whether a block starting at `t0` was analysed before and is not needed again.
    fn skip(&self, sensor: &str, t0: TimestampNs) -> bool {
        let r = self.restart.get(sensor).or(self.resume.get(sensor));
        r.is_some_and(|r| t0.0 < *r)
    }

    /// Whether a block starting at `t0` is re-analysed (after the restart point, before the
    /// resume point): its outputs are filtered by [`ResumePoints::filter`].
    fn reanalysing(&self, sensor: &str, t0: TimestampNs) -> bool {
        self.resume.get(sensor).is_some_and(|r| t0.0 < *r) && !self.skip(sensor, t0)
    }

    /// Drops from `out` what the previous run already stored.
    fn filter(&self, sensor: &str, t0: TimestampNs, out: &mut BlockOutput) {
        if self.reanalysing(sensor, t0) {
            out.health.clear();
        }
        if let Some(r) = self.resume.get(sensor) {
            out.intervals.retain(|iv| iv.end.0 > *r);
        }
        if let Some(e) = self.event_ends.get(sensor) {
            out.events.retain(|ev| ev.trigger.0 >= *e);
        }
    }
}

/// The pipeline state.
pub struct Pipeline {
    site: Arc<Site>,
    settings: PipelineSettings,
    analyzers: BTreeMap<String, SensorAnalyzer>,
    engine: AlertEngine,
    shared: Arc<Shared>,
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
    health_log: super::health_rows::HealthLog,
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
        cfg: &ServeConfig,
        engine_state: EngineState,
        resume: ResumePoints,
        shared: Arc<Shared>,
        writer: mpsc::Sender<WriterCmd>,
    ) -> std::io::Result<Pipeline> {
        let stage = Recorder::spawn(writer, shared.clone())?;
        let engine = AlertEngine::new(engine_state, cfg.level_rules(), cfg.health_rules());
        let site_ref = site.clone();
        let calibration = super::calibration::start_for(&site_ref, &cfg.calibration);
        if let (Some(c), Ok(mut slot)) = (&calibration, shared.calibration.lock()) {
            *slot = Some(c.status.clone());
        }
        {
            let mut st = shared.lock();
            st.active_alerts = engine.active().into_iter().cloned().collect();
        }
        Ok(Pipeline {
            site,
            settings: PipelineSettings::from_config(cfg),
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
            health_log: super::health_rows::HealthLog::new(super::health_rows::HEALTH_ROW_EVERY_S),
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
    pub fn reload(&mut self, cfg: &ServeConfig) {
        self.engine.set_rules(cfg.level_rules(), cfg.health_rules());
        let interval_s = self.settings.interval_s;
        self.settings = PipelineSettings { interval_s, ..PipelineSettings::from_config(cfg) };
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

    /// Applies one source event; `analysed` is its block's analysis (from
    /// [`analyse_blocks`](Self::analyse_blocks)).
    fn apply(&mut self, sent: Instant, event: Pending, analysed: Option<BlockOutput>) {
        let now = Instant::now();
        let lag = now.saturating_duration_since(sent).as_secs_f64();
        self.max_lag_since_check = self.max_lag_since_check.max(lag);
        let event = match event {
            Pending::Block(m) => {
                self.apply_block(m, lag, now, analysed);
                return;
            }
            Pending::Other(e) => e,
        };
        match event {
            LiveEvent::Block(_) => {
                // blocks arrive as Pending::Block (handle_many converts them)
                tracing::error!("unconverted block event (not analysed)");
            }
            LiveEvent::Presence { sensor, online, at } => {
                self.presence.insert(sensor.clone(), (online, at));
                self.shared.lock().sensors.entry(sensor.clone()).or_default().online = Some(online);
                if let Some(s) = self.shared.lock().sensors.get_mut(&sensor) {
                    if s.sensor.is_empty() {
                        s.sensor = sensor.clone();
                    }
                }
                tracing::info!(sensor, online, "sensor presence changed");
            }
            LiveEvent::Malformed { key, reason, at } => {
                self.malformed_since_check += 1;
                self.shared.lock().counters.malformed += 1;
                tracing::warn!(key, reason, "malformed input (counted, not analysed)");
                self.batch.health.push(HealthRow {
                    sensor: key.clone(),
                    condition: "malformed".into(),
                    at_ns: at.0,
                    count: 1,
                    detail: reason.clone(),
                });
                let site = self.site_id();
                let at = self.now_data(Instant::now()).unwrap_or(at);
                let n = self.engine.observe_health(&HealthObservation {
                    site: &site,
                    sensor: DAEMON,
                    condition: "malformed",
                    active: true,
                    value: 1.0,
                    limit: 0.0,
                    unit: "messages",
                    detail: &format!("{key}: {reason}"),
                    at,
                });
                self.push_notifications(n.into_iter().collect());
                self.mark();
            }
            LiveEvent::Train(t) => {
                if let Some(c) = &self.calibration {
                    c.offer_train(t);
                }
            }
            LiveEvent::Dropped { count, at } => {
                self.dropped_since_check += count;
                self.shared.lock().counters.dropped += count;
                tracing::error!(count, "samples dropped before analysis (data loss)");
                self.batch.health.push(HealthRow {
                    sensor: DAEMON.into(),
                    condition: "dropped".into(),
                    at_ns: at.0,
                    count,
                    detail: format!("{count} samples dropped by a live source"),
                });
                self.mark();
            }
        }
    }

    /// The bookkeeping of one block (counters, status, liveness) and its analysis output.
    fn apply_block(&mut self, m: BlockMeta, lag: f64, now: Instant, analysed: Option<BlockOutput>) {
        let Some(an) = self.analyzers.get(&m.channel) else {
            // analyse_blocks created it; only a logic error gets here
            tracing::error!(topic = m.channel, "block without an analyser (not analysed)");
            return;
        };
        let sensor = an.sensor.clone();
        let (topic, end, n) = (m.channel.clone(), m.end, m.n);
        let skip = self.resume.skip(&sensor, m.t0);
        let reanalysed = self.resume.reanalysing(&sensor, m.t0);
        {
            let mut st = self.shared.lock();
            st.counters.blocks += 1;
            st.counters.samples += n;
            st.lag_s = lag;
            st.max_lag_s = st.max_lag_s.max(lag);
            st.last_progress = Some(std::time::Instant::now());
            let s = st.sensors.entry(sensor.clone()).or_default();
            if s.sensor.is_empty() || s.curves.is_empty() {
                s.sensor = sensor.clone();
                s.topic = topic.clone();
                s.curves = convert::velocity_curves(an.criteria());
            }
            s.blocks += 1;
            s.samples += n;
            s.last_block_ns = Some(end.0);
            if skip {
                st.counters.blocks_resumed_skip += 1;
            }
            if reanalysed {
                st.counters.blocks_reanalysed += 1;
            }
        }
        if self.latest.is_none_or(|(t, _)| end > t) {
            self.latest = Some((end, now));
        }
        let seen = self.now_data(now).unwrap_or(end);
        self.seen_at.insert(sensor.clone(), seen);
        if let Some(mut out) = analysed {
            self.resume.filter(&sensor, m.t0, &mut out);
            self.absorb(&sensor, out);
        }
    }

    fn mark(&mut self) {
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
        self.mark();
    }

    fn absorb(&mut self, sensor: &str, out: BlockOutput) {
        let site = self.site_id();
        let mut notes = Vec::new();
        for h in &out.health {
            if let Some(row) = self.health_log.finding(
                &h.sensor,
                h.condition,
                h.active,
                h.at.0,
                h.count,
                &h.detail,
            ) {
                self.batch.health.push(row);
                self.mark();
            }
            if h.active {
                let mut st = self.shared.lock();
                if h.condition == "gap" {
                    st.counters.gaps += 1;
                    if let Some(s) = st.sensors.get_mut(sensor) {
                        s.gaps += 1;
                    }
                }
            }
            notes.extend(self.engine.observe_health(&HealthObservation {
                site: &site,
                sensor: &h.sensor,
                condition: h.condition,
                active: h.active,
                value: h.count as f64,
                limit: 0.0,
                unit: "samples",
                detail: &h.detail,
                at: h.at,
            }));
        }
        if !out.analysed {
            self.shared.lock().counters.blocks_excluded += 1;
        }
        for e in &out.errors {
            tracing::warn!(sensor, error = %e, "analysis error");
        }
        if !out.errors.is_empty() {
            self.shared.lock().counters.analysis_errors += out.errors.len() as u64;
        }
        for ev in out.events {
            let ns = if self.engine.level_rules().on_events {
                observe::on_event(&mut self.engine, &site, sensor, ev.end, &ev.doc.assessments)
            } else {
                Vec::new()
            };
            self.event(ev, &ns);
            notes.extend(ns);
        }
        for iv in out.intervals {
            if self.engine.level_rules().on_intervals {
                notes.extend(observe::on_interval(
                    &mut self.engine,
                    &site,
                    sensor,
                    iv.end,
                    &iv.assessments,
                ));
            }
            self.interval(iv);
        }
        self.push_notifications(notes);
        self.calibration_drift(Vec::new());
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
        let ns = super::calibration::observe_drift(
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

    fn interval(&mut self, iv: IntervalValue) {
        let bands: Vec<BandValue> = (0..iv.spectrum.bands.len())
            .map(|i| BandValue {
                nominal_hz: iv.spectrum.bands[i].nominal_hz,
                center_hz: iv.spectrum.bands[i].center_hz,
                velocity_rms: iv.spectrum.velocity_rms[i],
                accel_db: Decibel::from_rms(iv.spectrum.accel_rms[i], LevelRef::Accel1um).value,
                resolved: iv.spectrum.resolved[i],
            })
            .collect();
        let margins: Vec<MarginValue> = iv
            .assessments
            .iter()
            .map(|a| MarginValue {
                criterion: a.criterion_id.clone(),
                status: serde_json::to_value(a.status)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_string))
                    .unwrap_or_default(),
                worst_margin_db: a.worst_margin_db,
                worst_band_hz: a.worst_band_nominal_hz,
            })
            .collect();
        let worst = margins
            .iter()
            .filter_map(|m| m.worst_margin_db.map(|w| (w, m.criterion.clone())))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let bands_json = serde_json::json!({ "bands": bands, "assessments": margins }).to_string();
        self.batch.intervals.push(IntervalRow {
            sensor: iv.sensor.clone(),
            start_ns: iv.start.0,
            end_ns: iv.end.0,
            rms: iv.rms,
            peak: iv.peak,
            vlz_db: iv.vlz_db,
            worst_margin_db: worst.as_ref().map(|w| w.0),
            worst_criterion: worst.map(|w| w.1),
            bands_json,
        });
        self.batch.progress.push((iv.sensor.clone(), iv.end.0));
        self.batch.restart.push((iv.sensor.clone(), iv.restart_from.0));
        self.resume.resume.insert(iv.sensor.clone(), iv.end.0);
        self.mark();
        let mut st = self.shared.lock();
        st.counters.intervals += 1;
        let s = st.sensors.entry(iv.sensor.clone()).or_default();
        s.last_interval_end_ns = Some(iv.end.0);
        s.rms = Some(iv.rms);
        s.peak = Some(iv.peak);
        s.vlz_db = iv.vlz_db;
        s.bands = bands;
        s.margins = margins;
    }

    fn event(&mut self, mut ev: EventValue, alerts: &[Notification]) {
        if let (Some(c), Some(bands)) = (&self.calibration, &ev.calibration_bands) {
            c.offer(super::calibration::event_msg(
                &ev.sensor,
                ev.start,
                ev.end,
                bands,
                ev.background_bands.as_deref(),
                c.margin_db(),
                c.background(),
            ));
        }
        let worst = ev
            .doc
            .assessments
            .iter()
            .filter_map(|a| a.worst_margin_db.map(|m| (m, a.status.clone())))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let mut mcap_file = None;
        if let Some(dir) = &self.settings.events_dir {
            let (site, sensor) = topic_parts(&ev.blocks, &self.site.id, &ev.sensor);
            let file = EventRecording {
                site,
                sensor,
                start_ns: ev.start.0,
                blocks: std::mem::take(&mut ev.blocks),
                bands: ev
                    .spectrum
                    .as_ref()
                    .map(|s| {
                        (0..s.bands.len())
                            .map(|i| BandLevel {
                                nominal_hz: s.bands[i].nominal_hz,
                                center_hz: s.bands[i].center_hz,
                                velocity_um_s: s.velocity_rms[i] * 1e6,
                                accel_db: Decibel::from_rms(s.accel_rms[i], LevelRef::Accel1um)
                                    .value,
                            })
                            .collect()
                    })
                    .unwrap_or_default(),
                stats: EventStats {
                    rms: ev.doc.overall.accel_rms,
                    peak: ev.doc.overall.peak,
                    vlz_db: ev.doc.overall.vlz_db,
                    max_level_db: ev.doc.max_level_db,
                    worst_margin_db: worst.as_ref().map(|w| w.0),
                    class: ev.doc.class.clone(),
                },
                alerts: alerts.to_vec(),
            };
            // written by the stage before this batch reaches SQLite (see `recorder`)
            mcap_file = Some(file.file_name());
            let row = self.batch.events.len();
            self.pending_files.push(PendingFile { dir: dir.clone(), row, file });
        }
        self.batch.events.push(EventRow {
            sensor: ev.sensor.clone(),
            start_ns: ev.start.0,
            end_ns: ev.end.0,
            trigger_ns: ev.trigger.0,
            class: ev.doc.class.clone(),
            max_level_db: ev.doc.max_level_db,
            worst_status: worst.as_ref().map(|w| w.1.clone()),
            worst_margin_db: worst.map(|w| w.0),
            mcap_file,
            doc_json: serde_json::to_string(&ev.doc).unwrap_or_default(),
        });
        self.mark();
        let mut st = self.shared.lock();
        st.counters.events += 1;
        st.sensors.entry(ev.sensor.clone()).or_default().events += 1;
        tracing::info!(sensor = %ev.sensor, start = %ev.start.to_utc_string(),
            class = %ev.doc.class, max_level_db = ev.doc.max_level_db, "pass-by event");
    }

    /// The periodic checks: offline sensors, disk space, lag, malformed and dropped input.
    pub async fn check(&mut self) {
        self.calibration_drift(Vec::new());
        let now = Instant::now();
        self.checks += 1;
        let site = self.site_id();
        let rules = self.engine.health_rules().clone();
        let Some(t) = self.now_data(now) else {
            self.shared.lock().last_progress = Some(std::time::Instant::now());
            return;
        };
        let mut notes = Vec::new();
        // Once every (replay) source has ended, silence is expected: no offline alerts.
        let sources_done = self.shared.lock().sources_done;
        let mut sensors: Vec<String> =
            if sources_done { Vec::new() } else { self.seen_at.keys().cloned().collect() };
        if !sources_done {
            sensors.extend(self.presence.keys().cloned());
        }
        sensors.sort();
        sensors.dedup();
        for s in &sensors {
            let last = self.seen_at.get(s).copied();
            let p = self.presence.get(s);
            let (off, silent_s) =
                rules::offline(last, p.map(|p| p.0), p.map(|p| p.1), t, rules.offline_s);
            notes.extend(self.engine.observe_health(&HealthObservation {
                site: &site,
                sensor: s,
                condition: "offline",
                active: off,
                value: silent_s,
                limit: rules.offline_s,
                unit: "s",
                detail: &format!("no data for {silent_s:.1} s"),
                at: t,
            }));
        }
        let free =
            super::health::free_bytes(&self.settings.state_dir, self.settings.state_cap_bytes);
        match free {
            Ok(free) => {
                self.shared.lock().disk_free_bytes = Some(free);
                notes.extend(self.engine.observe_health(&HealthObservation {
                    site: &site,
                    sensor: DAEMON,
                    condition: "disk",
                    active: rules::disk_low(free, &rules),
                    value: free as f64,
                    limit: rules.disk_min_free_bytes as f64,
                    unit: "bytes",
                    detail: &format!(
                        "{:.1} MB free on {}",
                        free as f64 / 1048576.0,
                        self.settings.state_dir.display()
                    ),
                    at: t,
                }));
            }
            Err(e) => tracing::warn!(error = %e, "statvfs on the state directory failed"),
        }
        let lag = std::mem::take(&mut self.max_lag_since_check);
        notes.extend(self.engine.observe_health(&HealthObservation {
            site: &site,
            sensor: DAEMON,
            condition: "lag",
            active: rules::lag_high(lag, &rules),
            value: lag,
            limit: rules.lag_max_s,
            unit: "s",
            detail: &format!("analysis {lag:.2} s behind its input"),
            at: t,
        }));
        for (cond, n) in [
            ("malformed", std::mem::take(&mut self.malformed_since_check)),
            ("dropped", std::mem::take(&mut self.dropped_since_check)),
        ] {
            notes.extend(self.engine.observe_health(&HealthObservation {
                site: &site,
                sensor: DAEMON,
                condition: cond,
                active: n > 0,
                value: n as f64,
                limit: 0.0,
                unit: "count",
                detail: &format!("{n} since the last check"),
                at: t,
            }));
        }
        self.push_notifications(notes);
        if self.checks % 600 == 1 {
            let then = WriterCmd::Retention { now_ns: t.0, retention: self.settings.retention };
            let _ = self.stage.send(StageCmd { files: Vec::new(), then }).await;
        }
        self.shared.lock().last_progress = Some(std::time::Instant::now());
        self.maybe_commit().await;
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
        b.engine_state_json = serde_json::to_string(self.engine.state()).ok();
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
            self.absorb(&sensor, out);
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

/// Site and sensor parts of the event recording's topic: taken from the block's topic
/// `/vib/<site>/<sensor>/accel` when it has that shape.
fn topic_parts(
    blocks: &[crate::sample::SampleBlock],
    site: &str,
    sensor: &str,
) -> (String, String) {
    if let Some(b) = blocks.first() {
        let parts: Vec<&str> = b.channel.trim_matches('/').split('/').collect();
        if parts.len() == 4 && parts[0] == "vib" && parts[3] == "accel" {
            return (parts[1].to_string(), parts[2].to_string());
        }
    }
    (site.to_string(), sensor.replace('/', "_"))
}

/// Runs the pipeline until the source channel closes (all sources ended or were stopped),
/// then finishes it. Reloaded configs arrive on `reload`.
pub async fn run(
    mut p: Pipeline,
    mut rx: mpsc::Receiver<SourceItem>,
    mut reload: watch::Receiver<Arc<ServeConfig>>,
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
