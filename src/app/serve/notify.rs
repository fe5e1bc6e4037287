//! systemd integration: `READY=1` once the sources are up, `STOPPING=1` on shutdown, and the
//! watchdog. Watchdog pings are tied to pipeline progress, not to a timer: every half watchdog
//! period the task pings only if the pipeline made progress (processed an item or ran its
//! periodic check, which it does every `health.check_every_s` even when idle) within the last
//! watchdog period (so `check_every_s` must stay below `WatchdogSec`/2). A stuck analysis therefore stops the pings and systemd restarts the service.
//! Without `NOTIFY_SOCKET` every call is a no-op; without `WATCHDOG_USEC` there is no watchdog.
//!
//! # systemd
//!
//! `Type=notify` (READY once HTTP is bound and the sources are running), `WatchdogSec=30` with
//! pings only while the pipeline makes progress, `ExecStartPre=metrovib check-config`,
//! `ExecReload=kill -HUP`, `DynamicUser=yes`, `StateDirectory=metrovib`,
//! `ConfigurationDirectory=metrovib` and full hardening: exposure 1.1 by `systemd-analyze
//! security --offline=true`; `tests/it/systemd.rs` also runs `verify`. `health.check_every_s` must
//! stay below `WatchdogSec/2`.

use super::status::DaemonStatus;
use sd_notify::NotifyState;
use std::sync::Arc;
use tokio_util::sync::CancellationToken;

/// `READY=1` with a status line.
pub fn ready(status: &str) {
    if let Err(e) = sd_notify::notify(&[NotifyState::Ready, NotifyState::Status(status)]) {
        tracing::warn!(error = %e, "sd_notify READY failed");
    }
}

/// `STOPPING=1`.
pub fn stopping() {
    if let Err(e) = sd_notify::notify(&[NotifyState::Stopping]) {
        tracing::warn!(error = %e, "sd_notify STOPPING failed");
    }
}

/// `RELOADING=1` is deliberately not sent (Debian 12's systemd 252 lacks notify-reload);
/// a reload is reported in the status line instead.
pub fn status(line: &str) {
    let _ = sd_notify::notify(&[NotifyState::Status(line)]);
}

/// The watchdog task (returns at once when the watchdog is not enabled).
pub async fn watchdog(shared: Arc<DaemonStatus>, cancel: CancellationToken) {
    let Some(period) = sd_notify::watchdog_enabled() else { return };
    let half = period / 2;
    tracing::info!(watchdog_ms = period.as_millis() as u64, "systemd watchdog enabled");
    loop {
        tokio::select! {
            _ = tokio::time::sleep(half) => {}
            _ = cancel.cancelled() => return,
        }
        let fresh = shared.lock().last_progress.is_some_and(|t| t.elapsed() < period);
        if fresh {
            if let Err(e) = sd_notify::notify(&[NotifyState::Watchdog]) {
                tracing::warn!(error = %e, "watchdog ping failed");
            }
        } else {
            tracing::warn!("pipeline made no progress for half a watchdog period; no ping");
        }
    }
}
