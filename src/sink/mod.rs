//! Alert sinks: everything that carries an alert notification out of the daemon (structured log,
//! zenoh publication, Prometheus Alertmanager, the SQLite history).
//!
//! This file owns the contract between the alert rule engine and the transports: the
//! [`AlertSink`] trait each transport implements to deliver the engine's
//! `alert::Notification` (one per alert state change, already deduplicated by the engine), and
//! [`SinkError`]. Sinks are blocking and run
//! on their own threads behind bounded queues owned by the dispatcher, so a slow or failing sink
//! never stalls the pipeline; `deliver` returning [`SinkError::Transient`] means "retry later
//! with backoff", [`SinkError::Permanent`] means "this notification can never be delivered
//! (logged and dropped)". Only this module knows alert transports.
//!
//! # Sinks
//!
//! `ZenohAlertSink` publishes each `Notification` as JSON on `vib/<site>/alerts` (congestion
//! control Block) through the source's session; without a zenoh source it needs its own
//! `connect`/`listen`, else check-config fails with `sinks.zenoh: …`.
//!
//! `AlertmanagerSink` posts Alertmanager v2 alerts (`POST /api/v2/alerts`) with labels
//! `alertname` (`VibrationCriterionExceeded` / `MetrovibHealth`), `site`, `sensor`, `criterion`,
//! `band`, `severity` plus extra labels, annotations `summary`, `description`, `value`, `limit`,
//! `unit`; a `Cleared` resolves the alert through `endsAt`. Connection errors, timeouts and 5xx
//! are transient (retried by the dispatcher), other 4xx permanent. Firing alerts are re-posted
//! every `resend_every_s` (default 60 s) so Alertmanager's `resolve_timeout` never expires them.
//! Plain HTTP only (no TLS compiled in). Tests: `cargo test --test it -- zenoh_source sink_zenoh
//! sink_alertmanager rolling_recorder` (ports 18210–18252; the Alertmanager tests
//! skip with a message only when the binary is absent).

pub mod alertmanager;
pub mod zenoh_pub;

use crate::alert::Notification;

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
