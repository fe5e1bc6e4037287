//! The periodic checks of the pipeline (every `health.check_every_s`): offline sensors, free
//! space on the state directory, analysis lag, malformed and dropped input since the last check,
//! and retention every [`RETENTION_EVERY_CHECKS`] checks.

use super::{Pipeline, DAEMON, RETENTION_EVERY_CHECKS};
use crate::alert::{rules, HealthCondition, HealthObservation};
use crate::app::serve::recorder::StageCmd;
use crate::sink::sqlite::writer::WriterCmd;
use tokio::time::Instant;

impl Pipeline {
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
                condition: HealthCondition::Offline,
                active: off,
                value: silent_s,
                limit: rules.offline_s,
                unit: "s",
                detail: &format!("no data for {silent_s:.1} s"),
                at: t,
            }));
        }
        let free = crate::app::serve::health::free_bytes(
            &self.settings.state_dir,
            self.settings.state_cap_bytes,
        );
        match free {
            Ok(free) => {
                self.shared.lock().disk_free_bytes = Some(free);
                notes.extend(self.engine.observe_health(&HealthObservation {
                    site: &site,
                    sensor: DAEMON,
                    condition: HealthCondition::Disk,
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
            condition: HealthCondition::Lag,
            active: rules::lag_high(lag, &rules),
            value: lag,
            limit: rules.lag_max_s,
            unit: "s",
            detail: &format!("analysis {lag:.2} s behind its input"),
            at: t,
        }));
        for (cond, n) in [
            (HealthCondition::Malformed, std::mem::take(&mut self.malformed_since_check)),
            (HealthCondition::Dropped, std::mem::take(&mut self.dropped_since_check)),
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
        if self.checks % RETENTION_EVERY_CHECKS == 1 {
            let then = WriterCmd::Retention { now_ns: t.0, retention: self.settings.retention };
            if self.stage.send(StageCmd { files: Vec::new(), then }).await.is_err() {
                tracing::error!("event-recording stage is gone; retention not applied");
            }
        }
        self.shared.lock().last_progress = Some(std::time::Instant::now());
        self.maybe_commit().await;
    }
}
