//! What the alert engine emits: one [`Notification`] per alert state change, with its
//! [`Severity`] and [`AlertStatus`]. The engine owns the type; every sink in `sink` delivers it
//! as it is, and the SQLite outbox stores it, so its serde form is the alert document of the
//! zenoh sink and the `/api/alerts` answers.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How severe an alert is. Ordered: `Warning < Alarm`; `Health` is a system-health alert.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// Level above `limit − margin` (an early warning).
    Warning,
    /// Level above the limit.
    Alarm,
    /// A system-health condition (sensor offline, gaps, clipping, disk, lag …).
    Health,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Warning => "warning",
            Severity::Alarm => "alarm",
            Severity::Health => "health",
        }
    }
}

/// The state an alert changed to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AlertStatus {
    Raised,
    Cleared,
}

/// One alert state change, as delivered to every sink.
///
/// `key` identifies the alert (site/sensor/criterion/band/severity): a `Raised` and its later
/// `Cleared` share it, so transports can pair them (Alertmanager: same label set; SQLite: same
/// row). `seq` increases by one per notification over the daemon's life (persisted across
/// restarts), so sinks can detect duplicates after a crash.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Notification {
    pub seq: u64,
    /// Stable identity of the alert, e.g. `tianjin-line3/p36/vc-d/8Hz/interval/alarm` (site,
    /// sensor, criterion, band, basis, severity) or `tianjin-line3/p36/health/gap`.
    pub key: String,
    pub site: String,
    pub sensor: String,
    /// Criterion id (`vc-d`, `gb10070-…`) or, for health alerts, the condition (`offline`, `gap`,
    /// `clipping`, `clock`, `disk`, `lag`).
    pub criterion: String,
    /// Nominal 1/3-octave band (`"8"` Hz) where the rule is per band; `None` otherwise.
    pub band: Option<String>,
    pub severity: Severity,
    pub status: AlertStatus,
    /// The value that triggered the change and its limit, in `unit`.
    pub value: f64,
    pub limit: f64,
    pub unit: String,
    /// One-line human summary, and a longer description.
    pub summary: String,
    pub description: String,
    /// When the alert was raised (ns since the Unix epoch, data time).
    pub starts_at_ns: i64,
    /// When it cleared (`Some` only for `Cleared`).
    pub ends_at_ns: Option<i64>,
    /// Extra labels (sorted, so every transport's output is deterministic).
    pub labels: BTreeMap<String, String>,
}
