//! The Prometheus Alertmanager sink: notifications become Alertmanager v2 alerts, posted to
//! `POST <url>/api/v2/alerts` as a JSON array.
//!
//! This file owns the mapping and the HTTP exchange:
//! * **Labels** (the alert's identity; a `Raised` and its `Cleared` produce the same set, so
//!   Alertmanager pairs them): `alertname` (`VibrationCriterionExceeded` for warning/alarm,
//!   `MetrovibHealth` for health alerts), `site`, `sensor`, `criterion`, `band` (only when the
//!   rule is per band), `severity` (`warning`, `alarm`, `health`), then the notification's extra
//!   labels (names sanitised to `[a-zA-Z_][a-zA-Z0-9_]*`; they never override the labels above).
//! * **Annotations**: `summary`, `description`, `value`, `limit`, `unit`, `key`.
//! * **Times**: `startsAt` = the raise time; `Cleared` sets `endsAt` = the clear time, which
//!   resolves the alert; RFC 3339 UTC with milliseconds ([`TimestampNs::to_utc_string`]).
//!   `generatorURL` comes from the configuration.
//! * **Errors**: connection failures, timeouts, 5xx, 408 and 429 are [`SinkError::Transient`]
//!   (retry later); any other 4xx (a payload Alertmanager rejects) is [`SinkError::Permanent`].
//! * **Re-sending firing alerts.** Alertmanager resolves a firing alert without `endsAt` by
//!   itself after its `resolve_timeout` (default 5 min) unless it is re-sent. The sink keeps the
//!   firing alerts it delivered and, when `resend_every_s > 0`, a thread of its own re-posts
//!   them every `resend_every_s` (default 60 s, as Prometheus does); the dispatcher need not do
//!   anything. [`AlertmanagerSink::resend_active`] does one such round on demand. Deliveries
//!   and re-sends are serialised, so a re-send can never overtake the `Cleared` that ended an
//!   alert. After a daemon restart the dispatcher's persisted active alerts are re-delivered
//!   through `deliver` as usual.
//!
//! Posting the same alert twice is harmless (Alertmanager merges by label set), so retries after
//! a transient failure are idempotent.

use super::{AlertSink, SinkError};
use crate::alert::{AlertStatus, Notification, Severity};
use crate::units::TimestampNs;
use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::Duration;

const NAME: &str = "alertmanager";

/// Alert name of warning and alarm notifications.
pub const ALERTNAME_CRITERION: &str = "VibrationCriterionExceeded";
/// Alert name of system-health notifications.
pub const ALERTNAME_HEALTH: &str = "MetrovibHealth";

/// Alertmanager sink configuration (a TOML table; unknown keys are errors).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlertmanagerConfig {
    /// Base URL of Alertmanager, e.g. `http://127.0.0.1:9093` (plain HTTP: no TLS is compiled
    /// in; put a local proxy in front of a remote TLS Alertmanager). `/api/v2/alerts` is appended.
    pub url: String,
    /// Whole-request timeout, ms. Default 5000: Alertmanager answers in milliseconds on a LAN;
    /// a longer hang means it is unwell and the delivery is retried later.
    #[serde(default = "default_timeout_ms")]
    pub timeout_ms: u64,
    /// `generatorURL` of every alert (e.g. the daemon's status page). Default none.
    #[serde(default)]
    pub generator_url: Option<String>,
    /// Re-send period of firing alerts, s; 0 disables re-sending. Default 60 s: well inside
    /// Alertmanager's default `resolve_timeout` of 5 min, like Prometheus' own 1 min re-send.
    #[serde(default = "default_resend_every_s")]
    pub resend_every_s: u64,
}

fn default_timeout_ms() -> u64 {
    5000
}

fn default_resend_every_s() -> u64 {
    60
}

impl AlertmanagerConfig {
    /// A configuration with the defaults for `url`.
    pub fn new(url: &str) -> AlertmanagerConfig {
        AlertmanagerConfig {
            url: url.to_string(),
            timeout_ms: default_timeout_ms(),
            generator_url: None,
            resend_every_s: default_resend_every_s(),
        }
    }

    /// Every problem, each prefixed with its key (`url: …`).
    pub fn validate(&self) -> Vec<String> {
        let mut out = Vec::new();
        match self.url.strip_prefix("http://") {
            Some(rest) if !rest.is_empty() && !rest.starts_with('/') => {}
            _ if self.url.starts_with("https://") => out.push(format!(
                "url: {:?}: https is not supported (no TLS compiled in); use http:// or a local proxy",
                self.url
            )),
            _ => out.push(format!("url: {:?} is not an http://host[:port] URL", self.url)),
        }
        if self.timeout_ms == 0 || self.timeout_ms > 60_000 {
            out.push(format!("timeout_ms: {} is outside 1..=60000 ms", self.timeout_ms));
        }
        if self.resend_every_s > 0 && self.resend_every_s < 5 {
            out.push(format!(
                "resend_every_s: {} s would flood Alertmanager; use 0 (off) or at least 5",
                self.resend_every_s
            ));
        }
        out
    }

    /// The alerts endpoint.
    pub fn alerts_url(&self) -> String {
        format!("{}/api/v2/alerts", self.url.trim_end_matches('/'))
    }
}

/// A label name Alertmanager accepts (`[a-zA-Z_][a-zA-Z0-9_]*`).
fn label_name(s: &str) -> String {
    let mut out: String =
        s.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, '_');
    }
    out
}

/// The label set of a notification (see the file documentation).
pub fn labels(n: &Notification) -> BTreeMap<String, String> {
    let mut l = BTreeMap::new();
    let alertname =
        if n.severity == Severity::Health { ALERTNAME_HEALTH } else { ALERTNAME_CRITERION };
    l.insert("alertname".to_string(), alertname.to_string());
    l.insert("site".into(), n.site.clone());
    l.insert("sensor".into(), n.sensor.clone());
    l.insert("criterion".into(), n.criterion.to_string());
    if let Some(b) = &n.band {
        l.insert("band".into(), b.clone());
    }
    l.insert("severity".into(), n.severity.as_str().to_string());
    for (k, v) in &n.labels {
        l.entry(label_name(k)).or_insert_with(|| v.clone());
    }
    l
}

/// The Alertmanager v2 alert object of a notification. `now` is used as `endsAt` of a
/// `Cleared` that lacks `ends_at_ns`.
pub fn alert_json(n: &Notification, generator_url: Option<&str>, now: TimestampNs) -> Value {
    let mut a = Map::new();
    a.insert("labels".into(), json!(labels(n)));
    a.insert(
        "annotations".into(),
        json!({
            "summary": n.summary,
            "description": n.description,
            "value": n.value.to_string(),
            "limit": n.limit.to_string(),
            "unit": n.unit,
            "key": n.key,
        }),
    );
    a.insert("startsAt".into(), json!(TimestampNs(n.starts_at_ns).to_utc_string()));
    if n.status == AlertStatus::Cleared {
        let end = n.ends_at_ns.map(TimestampNs).unwrap_or(now);
        a.insert("endsAt".into(), json!(end.to_utc_string()));
    }
    if let Some(g) = generator_url {
        a.insert("generatorURL".into(), json!(g));
    }
    Value::Object(a)
}

fn now_ns() -> TimestampNs {
    let d = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    TimestampNs(i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
}

/// Shared between `deliver` and the re-send thread. The `active` lock is held for the whole
/// POST so that deliveries and re-sends never interleave.
struct Inner {
    agent: ureq::Agent,
    alerts_url: String,
    /// Firing alerts by notification key, as last delivered.
    active: Mutex<BTreeMap<String, Value>>,
}

impl Inner {
    fn post(&self, alerts: &[&Value]) -> Result<(), SinkError> {
        let body = serde_json::to_string(alerts).map_err(|e| SinkError::Permanent {
            sink: NAME.into(),
            reason: format!("serialising alerts: {e}"),
        })?;
        let resp = self
            .agent
            .post(&self.alerts_url)
            .set("Content-Type", "application/json")
            .send_string(&body);
        match resp {
            Ok(_) => Ok(()),
            Err(ureq::Error::Status(code, r)) => {
                let mut text = r.into_string().unwrap_or_default();
                text.truncate(300);
                let reason =
                    format!("POST {} returned HTTP {code}: {}", self.alerts_url, text.trim());
                if code >= 500 || code == 408 || code == 429 {
                    Err(SinkError::Transient { sink: NAME.into(), reason })
                } else {
                    Err(SinkError::Permanent { sink: NAME.into(), reason })
                }
            }
            Err(ureq::Error::Transport(t)) => Err(SinkError::Transient {
                sink: NAME.into(),
                reason: format!("POST {}: {t}", self.alerts_url),
            }),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, BTreeMap<String, Value>> {
        // The map stays consistent if a holder panicked (whole-value inserts and removes).
        self.active.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn resend(&self) -> Result<usize, SinkError> {
        let active = self.lock();
        if active.is_empty() {
            return Ok(0);
        }
        let all: Vec<&Value> = active.values().collect();
        self.post(&all)?;
        Ok(all.len())
    }
}

/// Posts notifications to Alertmanager; see the file documentation.
pub struct AlertmanagerSink {
    inner: Arc<Inner>,
    generator_url: Option<String>,
    stop: Option<mpsc::Sender<()>>,
    resender: Option<JoinHandle<()>>,
}

impl AlertmanagerSink {
    /// Builds the HTTP client and, if `resend_every_s > 0`, starts the re-send thread. Does not
    /// contact Alertmanager (it may be down at start; deliveries then fail as transient).
    pub fn new(cfg: &AlertmanagerConfig) -> Result<Self, SinkError> {
        let problems = cfg.validate();
        if !problems.is_empty() {
            return Err(SinkError::Permanent { sink: NAME.into(), reason: problems.join("; ") });
        }
        let agent =
            ureq::AgentBuilder::new().timeout(Duration::from_millis(cfg.timeout_ms)).build();
        let inner = Arc::new(Inner {
            agent,
            alerts_url: cfg.alerts_url(),
            active: Mutex::new(BTreeMap::new()),
        });
        let (mut stop, mut resender) = (None, None);
        if cfg.resend_every_s > 0 {
            let (tx, rx) = mpsc::channel::<()>();
            let period = Duration::from_secs(cfg.resend_every_s);
            let worker = inner.clone();
            let handle = std::thread::Builder::new()
                .name("alertmanager-resend".into())
                .spawn(move || {
                    // Stops when the sink drops its sender (or sends on it).
                    while let Err(RecvTimeoutError::Timeout) = rx.recv_timeout(period) {
                        if let Err(e) = worker.resend() {
                            tracing::warn!(error = %e, "alertmanager: re-sending firing alerts failed");
                        }
                    }
                })
                .map_err(|e| SinkError::Permanent {
                    sink: NAME.into(),
                    reason: format!("starting the re-send thread: {e}"),
                })?;
            stop = Some(tx);
            resender = Some(handle);
        }
        Ok(AlertmanagerSink { inner, generator_url: cfg.generator_url.clone(), stop, resender })
    }

    /// Re-posts every firing alert now; returns how many. The re-send thread calls this every
    /// `resend_every_s`.
    pub fn resend_active(&self) -> Result<usize, SinkError> {
        self.inner.resend()
    }

    /// Keys of the firing alerts this sink delivered (sorted).
    pub fn active_keys(&self) -> Vec<String> {
        self.inner.lock().keys().cloned().collect()
    }
}

impl AlertSink for AlertmanagerSink {
    fn name(&self) -> &str {
        NAME
    }

    fn deliver(&mut self, n: &Notification) -> Result<(), SinkError> {
        let alert = alert_json(n, self.generator_url.as_deref(), now_ns());
        let mut active = self.inner.lock();
        self.inner.post(&[&alert])?;
        match n.status {
            AlertStatus::Raised => {
                active.insert(n.key.clone(), alert);
            }
            AlertStatus::Cleared => {
                active.remove(&n.key);
            }
        }
        Ok(())
    }
}

impl Drop for AlertmanagerSink {
    fn drop(&mut self) {
        self.stop.take();
        if let Some(h) = self.resender.take() {
            let _ = h.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::alert::AlertSubject;

    fn n(status: AlertStatus) -> Notification {
        let mut labels = BTreeMap::new();
        labels.insert("line".into(), "3".into());
        labels.insert("site".into(), "spoof".into());
        labels.insert("9-bad name".into(), "x".into());
        Notification {
            seq: 7,
            key: "s1/p36/vc-d/8/alarm".into(),
            site: "s1".into(),
            sensor: "p36".into(),
            criterion: AlertSubject::Criterion("vc-d".into()),
            band: Some("8".into()),
            severity: Severity::Alarm,
            status,
            value: 12.5,
            limit: 6.25,
            unit: "µm/s".into(),
            summary: "p36 above VC-D at 8 Hz".into(),
            description: "long".into(),
            starts_at_ns: 1_700_000_000_123_000_000,
            ends_at_ns: (status == AlertStatus::Cleared).then_some(1_700_000_060_000_000_000),
            labels,
        }
    }

    #[test]
    fn raised_and_cleared_share_labels_and_cleared_has_ends_at() {
        let r = alert_json(&n(AlertStatus::Raised), Some("http://x/"), TimestampNs(0));
        let c = alert_json(&n(AlertStatus::Cleared), None, TimestampNs(0));
        assert_eq!(r["labels"], c["labels"]);
        assert_eq!(r["labels"]["site"], "s1");
        assert_eq!(r["labels"]["line"], "3");
        assert_eq!(r["labels"]["_9_bad_name"], "x");
        assert_eq!(r["labels"]["alertname"], ALERTNAME_CRITERION);
        assert_eq!(r["startsAt"], "2023-11-14T22:13:20.123Z");
        assert!(r.get("endsAt").is_none());
        assert_eq!(c["endsAt"], "2023-11-14T22:14:20.000Z");
        assert_eq!(r["generatorURL"], "http://x/");
        assert_eq!(r["annotations"]["value"], "12.5");
    }

    #[test]
    fn config_validation_and_defaults() {
        let c: AlertmanagerConfig = toml::from_str("url = \"http://127.0.0.1:9093/\"").unwrap();
        assert_eq!((c.timeout_ms, c.resend_every_s), (5000, 60));
        assert_eq!(c.alerts_url(), "http://127.0.0.1:9093/api/v2/alerts");
        assert!(c.validate().is_empty());
        let bad = AlertmanagerConfig { url: "https://h".into(), timeout_ms: 0, ..c };
        let p = bad.validate();
        assert!(p[0].starts_with("url:") && p[1].starts_with("timeout_ms:"), "{p:?}");
        assert!(AlertmanagerSink::new(&bad).is_err());
    }
}
