//! Applying a round: each source event in arrival order (a block's bookkeeping and analysis
//! output, presence, malformed input, train log entries, dropped samples) into the batch and
//! the shared status, and each analysis output (health findings, events, intervals) through
//! the alert engine into rows and notifications.

use super::{BlockMeta, Pending, Pipeline, DAEMON};
use crate::alert::{HealthCondition, HealthObservation, Notification};
use crate::app::serve::recorder::PendingFile;
use crate::monitor::alert_observations as observe;
use crate::monitor::doc_forms;
use crate::monitor::rows::{self, HealthRow};
use crate::monitor::sensor_analysis::{BlockOutput, EventValue, IntervalValue};
use crate::sink::mcap_events::{BandLevel, EventRecording, EventStats};
use crate::source::live::LiveEvent;
use crate::units::{Decibel, LevelRef};
use tokio::time::Instant;

impl Pipeline {
    /// Applies one source event; `analysed` is its block's analysis (from
    /// [`analyse_blocks`](Self::analyse_blocks)).
    pub(super) fn apply(&mut self, sent: Instant, event: Pending, analysed: Option<BlockOutput>) {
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
                    condition: HealthCondition::Malformed,
                    at_ns: at.0,
                    count: 1,
                    detail: reason.clone(),
                });
                let site = self.site_id();
                let at = self.now_data(Instant::now()).unwrap_or(at);
                let n = self.engine.observe_health(&HealthObservation {
                    site: &site,
                    sensor: DAEMON,
                    condition: HealthCondition::Malformed,
                    active: true,
                    value: 1.0,
                    limit: 0.0,
                    unit: "messages",
                    detail: &format!("{key}: {reason}"),
                    at,
                });
                self.push_notifications(n.into_iter().collect());
                self.start_commit_clock();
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
                    condition: HealthCondition::Dropped,
                    at_ns: at.0,
                    count,
                    detail: format!("{count} samples dropped by a live source"),
                });
                self.start_commit_clock();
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
                s.curves = doc_forms::velocity_curves(an.criteria());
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
            self.apply_output(&sensor, out);
        }
    }

    pub(super) fn apply_output(&mut self, sensor: &str, out: BlockOutput) {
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
                self.start_commit_clock();
            }
            if h.active {
                let mut st = self.shared.lock();
                if h.condition == HealthCondition::Gap {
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

    fn interval(&mut self, iv: IntervalValue) {
        let stored = match rows::interval_row(&iv) {
            Ok(s) => s,
            Err(e) => {
                // Band values and margins are plain numbers and strings: only a logic error
                // gets here. The interval is counted as an analysis error, never stored empty.
                tracing::error!(sensor = %iv.sensor, error = %e, "interval not stored (data loss)");
                self.shared.lock().counters.analysis_errors += 1;
                return;
            }
        };
        self.batch.intervals.push(stored.row);
        self.batch.progress.push((iv.sensor.clone(), iv.end.0));
        self.batch.restart.push((iv.sensor.clone(), iv.restart_from.0));
        self.resume.resume.insert(iv.sensor.clone(), iv.end.0);
        self.start_commit_clock();
        let mut st = self.shared.lock();
        st.counters.intervals += 1;
        let s = st.sensors.entry(iv.sensor.clone()).or_default();
        s.last_interval_end_ns = Some(iv.end.0);
        s.rms = Some(iv.rms);
        s.peak = Some(iv.peak);
        s.vlz_db = iv.vlz_db;
        s.bands = stored.bands;
        s.margins = stored.margins;
    }

    fn event(&mut self, mut ev: EventValue, alerts: &[Notification]) {
        if let (Some(c), Some(bands)) = (&self.calibration, &ev.calibration_bands) {
            c.offer(crate::monitor::passage_assembly::event_msg(
                &ev.sensor,
                ev.start,
                ev.end,
                bands,
                ev.background_bands.as_deref(),
                c.margin_db(),
                c.background(),
            ));
        }
        let worst = rows::event_worst(&ev);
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
        match rows::event_row(&ev, mcap_file) {
            Ok(row) => self.batch.events.push(row),
            Err(e) => {
                // The event document is plain numbers and strings: only a logic error gets
                // here. The event is counted as an analysis error, never stored empty.
                tracing::error!(sensor = %ev.sensor, error = %e, "event not stored (data loss)");
                self.shared.lock().counters.analysis_errors += 1;
                if self.pending_files.last().is_some_and(|p| p.row == self.batch.events.len()) {
                    self.pending_files.pop();
                }
                return;
            }
        }
        self.start_commit_clock();
        let mut st = self.shared.lock();
        st.counters.events += 1;
        st.sensors.entry(ev.sensor.clone()).or_default().events += 1;
        tracing::info!(sensor = %ev.sensor, start = %ev.start.to_utc_string(),
            class = %ev.doc.class, max_level_db = ev.doc.max_level_db, "pass-by event");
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
