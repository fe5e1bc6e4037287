//! `/metrics`: the Prometheus text exposition format (version 0.0.4), rendered by hand from
//! the shared status. Families are sorted by name, samples by their label set, every family
//! has `# HELP` and `# TYPE`, label values are escaped (`\\`, `\"`, `\n`). Deterministic output.

use super::status::DaemonStatus;
use crate::alert::Severity;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::sync::atomic::Ordering;

struct Family {
    help: &'static str,
    kind: &'static str,
    samples: BTreeMap<String, f64>,
}

#[derive(Default)]
struct Registry {
    families: BTreeMap<&'static str, Family>,
}

fn escape(v: &str) -> String {
    v.replace('\\', "\\\\").replace('"', "\\\"").replace('\n', "\\n")
}

fn labels(pairs: &[(&str, &str)]) -> String {
    if pairs.is_empty() {
        return String::new();
    }
    let mut sorted: Vec<&(&str, &str)> = pairs.iter().collect();
    sorted.sort();
    let inner: Vec<String> = sorted.iter().map(|(k, v)| format!("{k}=\"{}\"", escape(v))).collect();
    format!("{{{}}}", inner.join(","))
}

impl Registry {
    fn add(
        &mut self,
        name: &'static str,
        kind: &'static str,
        help: &'static str,
        l: &[(&str, &str)],
        v: f64,
    ) {
        self.families
            .entry(name)
            .or_insert_with(|| Family { help, kind, samples: BTreeMap::new() })
            .samples
            .insert(labels(l), v);
    }
    fn counter(&mut self, name: &'static str, help: &'static str, v: u64) {
        self.add(name, "counter", help, &[], v as f64);
    }
    /// A counter with labels (the name ends in `_total`).
    fn counter_l(&mut self, name: &'static str, help: &'static str, l: &[(&str, &str)], v: u64) {
        self.add(name, "counter", help, l, v as f64);
    }
    fn gauge(&mut self, name: &'static str, help: &'static str, l: &[(&str, &str)], v: f64) {
        self.add(name, "gauge", help, l, v);
    }
    fn render(&self) -> String {
        let mut out = String::new();
        for (name, f) in &self.families {
            let _ = writeln!(out, "# HELP {name} {}", f.help);
            let _ = writeln!(out, "# TYPE {name} {}", f.kind);
            for (l, v) in &f.samples {
                let v = if v.is_finite() {
                    format!("{v}")
                } else if v.is_nan() {
                    "NaN".into()
                } else if *v > 0.0 {
                    "+Inf".into()
                } else {
                    "-Inf".into()
                };
                let _ = writeln!(out, "{name}{l} {v}");
            }
        }
        out
    }
}

/// Renders every metric.
pub fn render(shared: &DaemonStatus) -> String {
    let mut r = Registry::default();
    calibration(&mut r, shared);
    let sinks = shared.sink_stats();
    {
        let st = shared.lock();
        let c = &st.counters;
        r.counter("metrovib_blocks_total", "Sample blocks received by the pipeline.", c.blocks);
        r.counter("metrovib_samples_total", "Samples received (per axis).", c.samples);
        r.counter(
            "metrovib_blocks_excluded_total",
            "Blocks excluded from analysis (NaN/Inf, clipping, clock, self-test flags).",
            c.blocks_excluded,
        );
        r.counter(
            "metrovib_blocks_resume_skipped_total",
            "Blocks skipped because a previous run already committed them.",
            c.blocks_resumed_skip,
        );
        r.counter(
            "metrovib_blocks_reanalysed_total",
            "Blocks analysed again after a restart so that a pass-by tracked at the stop is found whole.",
            c.blocks_reanalysed,
        );
        r.counter(
            "metrovib_dropped_samples_total",
            "Samples dropped before analysis (data loss).",
            c.dropped,
        );
        r.counter(
            "metrovib_gaps_total",
            "Gaps, overlaps and time jumps in sample continuity.",
            c.gaps,
        );
        r.counter(
            "metrovib_malformed_total",
            "Payloads or records that could not be decoded.",
            c.malformed,
        );
        r.counter("metrovib_intervals_total", "Interval values computed.", c.intervals);
        r.counter("metrovib_events_total", "Pass-by events detected.", c.events);
        r.counter("metrovib_notifications_total", "Alert notifications produced.", c.notifications);
        r.counter(
            "metrovib_analysis_errors_total",
            "Analysis steps that failed.",
            c.analysis_errors,
        );
        r.counter(
            "metrovib_event_recordings_total",
            "MCAP event recordings written.",
            c.event_recordings,
        );
        r.counter(
            "metrovib_event_recording_errors_total",
            "MCAP event recordings that failed.",
            c.event_recording_errors,
        );
        r.gauge(
            "metrovib_pipeline_lag_seconds",
            "Delay from source release to analysis of the last item.",
            &[],
            st.lag_s,
        );
        r.gauge(
            "metrovib_pipeline_max_lag_seconds",
            "Largest pipeline lag seen.",
            &[],
            st.max_lag_s,
        );
        r.gauge(
            "metrovib_source_queue_items",
            "Items waiting in the source channel.",
            &[],
            st.queue_len as f64,
        );
        r.gauge(
            "metrovib_sources_done",
            "1 when every replay source has ended.",
            &[],
            f64::from(u8::from(st.sources_done)),
        );
        r.counter(
            "metrovib_config_reloads_total",
            "Successful configuration reloads (SIGHUP).",
            st.reloads,
        );
        if let Some(f) = st.disk_free_bytes {
            r.gauge(
                "metrovib_disk_free_bytes",
                "Free space for the state directory.",
                &[],
                f as f64,
            );
        }
        for (id, s) in &st.sensors {
            r.counter_l(
                "metrovib_sensor_blocks_total",
                "Blocks received per sensor.",
                &[("sensor", id)],
                s.blocks,
            );
            r.counter_l(
                "metrovib_sensor_gaps_total",
                "Continuity breaks per sensor.",
                &[("sensor", id)],
                s.gaps,
            );
            r.counter_l(
                "metrovib_sensor_events_total",
                "Pass-by events per sensor.",
                &[("sensor", id)],
                s.events,
            );
            if let Some(online) = s.online {
                r.gauge(
                    "metrovib_sensor_online",
                    "Liveliness of the sensor (1 online).",
                    &[("sensor", id)],
                    f64::from(u8::from(online)),
                );
            }
            if let Some(v) = s.rms {
                r.gauge(
                    "metrovib_interval_rms_m_s2",
                    "RMS acceleration of the latest interval, m/s².",
                    &[("sensor", id)],
                    v,
                );
            }
            if let Some(v) = s.peak {
                r.gauge(
                    "metrovib_interval_peak_m_s2",
                    "Peak acceleration of the latest interval, m/s².",
                    &[("sensor", id)],
                    v,
                );
            }
            if let Some(v) = s.vlz_db {
                r.gauge(
                    "metrovib_interval_vlz_db",
                    "Max 1 s VLz of the latest interval, dB re 1e-6 m/s².",
                    &[("sensor", id)],
                    v,
                );
            }
            for b in &s.bands {
                let band = format!("{}", b.nominal_hz);
                r.gauge(
                    "metrovib_band_velocity_m_s",
                    "RMS velocity per 1/3-octave band of the latest interval, m/s.",
                    &[("sensor", id), ("band", &band)],
                    b.velocity_rms,
                );
                r.gauge(
                    "metrovib_band_accel_db",
                    "Acceleration level per 1/3-octave band of the latest interval, dB re 1e-6 m/s².",
                    &[("sensor", id), ("band", &band)],
                    b.accel_db,
                );
            }
            for m in &s.margins {
                if let Some(w) = m.worst_margin_db {
                    r.gauge(
                        "metrovib_margin_db",
                        "Worst margin (limit − level) of the latest interval per criterion, dB.",
                        &[("sensor", id), ("criterion", &m.criterion)],
                        w,
                    );
                }
            }
        }
        let mut by_sev: BTreeMap<&str, f64> =
            [Severity::Warning, Severity::Alarm, Severity::Health]
                .iter()
                .map(|s| (s.as_str(), 0.0))
                .collect();
        for a in &st.active_alerts {
            *by_sev.entry(a.severity.as_str()).or_insert(0.0) += 1.0;
            r.gauge(
                "metrovib_alert_active",
                "1 for every raised alert.",
                &[
                    ("sensor", &a.sensor),
                    ("criterion", &a.criterion.to_string()),
                    ("band", a.band.as_deref().unwrap_or("")),
                    ("severity", a.severity.as_str()),
                    ("basis", a.labels.get("basis").map(String::as_str).unwrap_or("")),
                ],
                1.0,
            );
        }
        for (sev, n) in by_sev {
            r.gauge(
                "metrovib_alerts_active",
                "Raised alerts by severity.",
                &[("severity", sev)],
                n,
            );
        }
    }
    for s in sinks {
        let l = [("sink", s.name.as_str())];
        r.gauge(
            "metrovib_sink_queued",
            "Notifications waiting in the sink's outbox.",
            &l,
            s.queued.load(Ordering::Relaxed) as f64,
        );
        r.add(
            "metrovib_sink_delivered_total",
            "counter",
            "Notifications delivered by the sink.",
            &l,
            s.delivered.load(Ordering::Relaxed) as f64,
        );
        r.add(
            "metrovib_sink_retries_total",
            "counter",
            "Transient delivery failures retried.",
            &l,
            s.retries.load(Ordering::Relaxed) as f64,
        );
        r.add(
            "metrovib_sink_failures_total",
            "counter",
            "Permanent delivery failures (dropped).",
            &l,
            s.failures.load(Ordering::Relaxed) as f64,
        );
    }
    let live = shared.live.lock().map(|l| l.clone()).unwrap_or_else(|p| p.into_inner().clone());
    if let Some(l) = live {
        let src = [("source", "zenoh")];
        for (name, help, v) in [
            (
                "metrovib_live_received_total",
                "Data samples (zenoh messages) received by the live source.",
                l.received,
            ),
            ("metrovib_live_decoded_total", "Blocks decoded by the live source.", l.decoded),
            (
                "metrovib_live_malformed_total",
                "Live payloads that could not be decoded.",
                l.malformed,
            ),
            (
                "metrovib_live_dropped_total",
                "Live data samples dropped by the source ring (data loss).",
                l.dropped,
            ),
            (
                "metrovib_live_presence_events_total",
                "Sensor liveliness changes received.",
                l.presence_events,
            ),
        ] {
            r.add(name, "counter", help, &src, v as f64);
        }
        r.gauge(
            "metrovib_live_queued",
            "Live data samples waiting in the source ring.",
            &src,
            l.queued as f64,
        );
    }
    r.counter(
        "metrovib_sqlite_commits_total",
        "SQLite transactions committed.",
        shared.writer.commits.load(Ordering::Relaxed),
    );
    r.counter(
        "metrovib_sqlite_errors_total",
        "SQLite writes that failed.",
        shared.writer.errors.load(Ordering::Relaxed),
    );
    r.gauge(
        "metrovib_uptime_seconds",
        "Seconds since the daemon started.",
        &[],
        shared.started.elapsed().as_secs_f64(),
    );
    if let Some(rss) = super::health::rss_bytes() {
        r.gauge(
            "metrovib_resident_memory_bytes",
            "Resident set size of the daemon.",
            &[],
            rss as f64,
        );
    }
    r.render()
}

/// The continuous-calibration families (present only while calibration runs).
fn calibration(r: &mut Registry, shared: &DaemonStatus) {
    let Some(st) = shared.calibration.lock().ok().and_then(|c| c.clone()) else { return };
    let st = st.lock().unwrap_or_else(|e| e.into_inner()).clone();
    for (name, value, std, unit) in &st.parameters {
        let l = [("parameter", name.as_str()), ("unit", unit.as_str())];
        r.gauge(
            "metrovib_calibration_parameter",
            "Current estimate of a calibration parameter.",
            &l,
            *value,
        );
        r.gauge(
            "metrovib_calibration_parameter_std",
            "Posterior standard deviation of a calibration parameter.",
            &l,
            *std,
        );
    }
    r.gauge(
        "metrovib_calibration_misfit_db",
        "Model misfit (RMS innovation after the passage offset) of the last accepted passage, dB.",
        &[],
        st.misfit_db,
    );
    r.gauge(
        "metrovib_calibration_update_seconds",
        "Duration of the last recursive update, s.",
        &[],
        st.last_update_ms / 1e3,
    );
    r.counter(
        "metrovib_calibration_accepted_total",
        "Passages accepted by the recursive estimator.",
        st.accepted,
    );
    r.counter(
        "metrovib_calibration_rejected_total",
        "Passages rejected by the innovation gates.",
        st.rejected,
    );
    r.counter(
        "metrovib_calibration_dropped_total",
        "Events dropped because the calibration queue was full.",
        st.dropped,
    );
    r.counter(
        "metrovib_calibration_overruns_total",
        "Updates discarded for exceeding the time limit.",
        st.overruns,
    );
    r.counter(
        "metrovib_calibration_snapshots_total",
        "Calibration snapshots written.",
        st.snapshots,
    );
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::serve::status::SensorStatus;
    use std::sync::Arc;

    /// Prometheus naming: every counter ends in `_total`, and units are base units (no `_ms`).
    #[test]
    fn counters_end_in_total_and_units_are_base_units() {
        let stats = Arc::new(crate::sink::sqlite::writer::WriterStats::default());
        let shared = DaemonStatus::new("db".into(), "site".into(), stats);
        shared.lock().sensors.insert(
            "p36".into(),
            SensorStatus {
                sensor: "p36".into(),
                blocks: 3,
                gaps: 1,
                events: 2,
                ..Default::default()
            },
        );
        let text = render(&shared);
        let mut counters = 0;
        for line in text.lines().filter_map(|l| l.strip_prefix("# TYPE ")) {
            let (name, kind) = line.split_once(' ').unwrap();
            assert!(!name.ends_with("_ms"), "{name}: not a base unit");
            if kind == "counter" {
                counters += 1;
                assert!(name.ends_with("_total"), "counter {name} does not end in _total");
            }
        }
        assert!(counters >= 10, "{counters} counters in\n{text}");
        assert!(text.contains("metrovib_sensor_blocks_total{sensor=\"p36\"} 3"), "{text}");
        assert!(text.contains("# TYPE metrovib_sensor_events_total counter"), "{text}");
    }
}
