//! The structured-log alert sink: one `tracing` event per notification on target
//! `metrovib::alert`, with every identifying field as a key=value pair (journald-friendly: the
//! default formatter prints `seq=12 key=… status=raised …`, and under systemd `JOURNAL_STREAM`
//! the daemon's log output goes to the journal). Raised alarms log at WARN, the rest at INFO.

use super::{AlertSink, SinkError};
use crate::alert::{AlertStatus, Notification, Severity};

/// Logs notifications; never fails.
#[derive(Debug, Default)]
pub struct LogSink {
    delivered: u64,
}

impl LogSink {
    pub fn new() -> LogSink {
        LogSink::default()
    }
    /// Notifications logged so far.
    pub fn delivered(&self) -> u64 {
        self.delivered
    }
}

impl AlertSink for LogSink {
    fn name(&self) -> &str {
        "log"
    }

    fn deliver(&mut self, n: &Notification) -> Result<(), SinkError> {
        let status = match n.status {
            AlertStatus::Raised => "raised",
            AlertStatus::Cleared => "cleared",
        };
        let band = n.band.as_deref().unwrap_or("");
        if n.status == AlertStatus::Raised && n.severity != Severity::Warning {
            tracing::warn!(target: "metrovib::alert", seq = n.seq, key = %n.key, status,
                severity = n.severity.as_str(), site = %n.site, sensor = %n.sensor,
                criterion = %n.criterion, band, value = n.value, limit = n.limit,
                unit = %n.unit, starts_at_ns = n.starts_at_ns, "{}", n.summary);
        } else {
            tracing::info!(target: "metrovib::alert", seq = n.seq, key = %n.key, status,
                severity = n.severity.as_str(), site = %n.site, sensor = %n.sensor,
                criterion = %n.criterion, band, value = n.value, limit = n.limit,
                unit = %n.unit, starts_at_ns = n.starts_at_ns, "{}", n.summary);
        }
        self.delivered += 1;
        Ok(())
    }
}
