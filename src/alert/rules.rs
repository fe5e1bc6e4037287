//! Alert thresholds and the pure health predicates (offline, disk space, lag).
//!
//! Level alerts per sensor × criterion (× band for per-band criteria) have two severities: a
//! warning when the margin (limit − level, dB) drops below the criterion's warning margin, an
//! alarm when it drops below 0 (the level exceeds the limit). A raised alert clears only when the
//! margin is back above its threshold + `hysteresis_db`. On interval values both the raise and the
//! clear must persist for `hold_s` of data time; a pass-by event is one discrete observation, so
//! event alerts raise on the first exceeding event and clear on the first compliant one.
//! Health alerts raise at once and clear after the condition has been absent for
//! `clear_after_s`.

use crate::units::TimestampNs;
use serde::{Deserialize, Serialize};

/// Thresholds of the level (criteria) alerts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LevelRules {
    /// Clear only when the margin is this many dB above the raise threshold.
    pub hysteresis_db: f64,
    /// Interval alerts: the exceedance (and its end) must persist this long, s.
    pub hold_s: f64,
    /// Evaluate interval values.
    pub on_intervals: bool,
    /// Evaluate pass-by events.
    pub on_events: bool,
    /// One alert per band for per-band criteria (else one per criterion on its worst band).
    pub per_band: bool,
}

impl Default for LevelRules {
    fn default() -> Self {
        LevelRules {
            hysteresis_db: 1.0,
            hold_s: 0.0,
            on_intervals: true,
            on_events: true,
            per_band: true,
        }
    }
}

/// Thresholds of the system-health alerts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HealthRules {
    /// A sensor is offline after this long without data (or after its liveliness token left), s.
    pub offline_s: f64,
    /// A health alert clears after its condition has been absent this long, s.
    pub clear_after_s: f64,
    /// Disk-space alert below this much free space on the state directory, bytes.
    pub disk_min_free_bytes: u64,
    /// Lag alert when the analysis runs this far behind its input, s.
    pub lag_max_s: f64,
}

impl Default for HealthRules {
    fn default() -> Self {
        HealthRules {
            offline_s: 30.0,
            clear_after_s: 30.0,
            disk_min_free_bytes: 100 << 20,
            lag_max_s: 10.0,
        }
    }
}

/// Whether a sensor counts as offline at `now`: its liveliness token is gone, or it delivered
/// nothing for more than `offline_s` since `last_data` (never counted before its first block
/// unless presence said it was online). Returns the seconds since the last data, if any.
pub fn offline(
    last_data: Option<TimestampNs>,
    presence_online: Option<bool>,
    presence_at: Option<TimestampNs>,
    now: TimestampNs,
    offline_s: f64,
) -> (bool, f64) {
    let since = last_data.or(presence_at);
    let silent_s = since.map(|t| now.seconds_since(t)).unwrap_or(0.0);
    let token_gone = presence_online == Some(false)
        && presence_at.is_some_and(|t| now.seconds_since(t) >= offline_s);
    let silent = since.is_some() && silent_s > offline_s;
    (token_gone || silent, silent_s)
}

/// Whether the free space is below the limit.
pub fn disk_low(free_bytes: u64, rules: &HealthRules) -> bool {
    free_bytes < rules.disk_min_free_bytes
}

/// Whether the pipeline lag exceeds the limit.
pub fn lag_high(lag_s: f64, rules: &HealthRules) -> bool {
    lag_s > rules.lag_max_s
}
