//! Alert sinks: everything that carries an alert notification out of the daemon (structured log,
//! zenoh publication, Prometheus Alertmanager, the SQLite history).
//!
//! This file owns the contract between the alert rule engine and the transports: the
//! [`Notification`] (one per alert state change, already deduplicated by the rule engine), the
//! [`AlertSink`] trait each transport implements, and [`SinkError`]. Sinks are blocking and run
//! on their own threads behind bounded queues owned by the dispatcher, so a slow or failing sink
//! never stalls the pipeline; `deliver` returning [`SinkError::Transient`] means "retry later
//! with backoff", [`SinkError::Permanent`] means "this notification can never be delivered
//! (logged and dropped)". Only this module knows alert transports.

pub mod alertmanager;
pub mod zenoh_pub;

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
    /// Stable identity of the alert, e.g. `tianjin-line3/p36/vc-d/8.0Hz/alarm`.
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

/// Why a delivery failed.
#[derive(Debug, thiserror::Error)]
pub enum SinkError {
    /// Worth retrying (connection refused, timeout, 5xx, disk busy).
    #[error("{sink}: transient failure: {reason}")]
    Transient { sink: String, reason: String },
    /// Never deliverable (4xx with a rejected payload, serialisation error).
    #[error("{sink}: permanent failure: {reason}")]
    Permanent { sink: String, reason: String },
}

/// One alert transport. Implementations block; the dispatcher runs each on its own thread.
pub trait AlertSink: Send {
    /// A short name for logs and metrics (`log`, `zenoh`, `alertmanager`, `sqlite`).
    fn name(&self) -> &str;
    /// Delivers one notification. Must be idempotent for the same `seq` where the transport
    /// allows (retries after a transient failure re-send the same notification).
    fn deliver(&mut self, n: &Notification) -> Result<(), SinkError>;
    /// Flushes buffered state on shutdown. Default: nothing to flush.
    fn flush(&mut self) -> Result<(), SinkError> {
        Ok(())
    }
}

pub mod dispatch;
pub mod log;
pub mod mcap_events;
pub mod sqlite;
