//! The system-health conditions the daemon alerts on: the per-block data conditions that a
//! sensor's analysis finds (`gap`, `non_finite`, `clipping`, `clock`, `selftest`) and the
//! conditions of the periodic checks (`offline`, `disk`, `lag`, `malformed`, `dropped`). A
//! closed set: the name is the alert key's last part, the `criterion` of the notification, the
//! `condition` column of the health history and the `condition` label of the metrics.

use serde::{Deserialize, Serialize};

/// One system-health condition.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HealthCondition {
    /// No data (or the liveliness token gone) for `offline_s`.
    Offline,
    /// A break in continuity: gap, overlap, time jump or rate change.
    Gap,
    /// NaN/Inf samples or a malformed block shape.
    NonFinite,
    /// Samples flagged as clipped.
    Clipping,
    /// The sensor's clock is flagged as not synchronised.
    Clock,
    /// The sensor's self-test flag is set.
    Selftest,
    /// Free space on the state directory below its limit.
    Disk,
    /// The analysis is behind its input by more than its limit.
    Lag,
    /// Input that could not be decoded (counted, not analysed).
    Malformed,
    /// Samples dropped by a live source before analysis.
    Dropped,
}

impl HealthCondition {
    /// The per-block data conditions, in the order a block's findings are reported.
    pub const BLOCK: [HealthCondition; 5] = [
        HealthCondition::Gap,
        HealthCondition::NonFinite,
        HealthCondition::Clipping,
        HealthCondition::Clock,
        HealthCondition::Selftest,
    ];

    /// The name (its serde form).
    pub fn as_str(self) -> &'static str {
        match self {
            HealthCondition::Offline => "offline",
            HealthCondition::Gap => "gap",
            HealthCondition::NonFinite => "non_finite",
            HealthCondition::Clipping => "clipping",
            HealthCondition::Clock => "clock",
            HealthCondition::Selftest => "selftest",
            HealthCondition::Disk => "disk",
            HealthCondition::Lag => "lag",
            HealthCondition::Malformed => "malformed",
            HealthCondition::Dropped => "dropped",
        }
    }

    /// The condition named `name` (its serde form), if any.
    pub fn from_name(name: &str) -> Option<HealthCondition> {
        use HealthCondition::*;
        [Offline, Gap, NonFinite, Clipping, Clock, Selftest, Disk, Lag, Malformed, Dropped]
            .into_iter()
            .find(|c| c.as_str() == name)
    }

    /// Whether the periodic check evaluates it (once per check, not per block or message).
    pub fn is_tick(self) -> bool {
        matches!(self, HealthCondition::Offline | HealthCondition::Disk | HealthCondition::Lag)
    }
}

impl std::fmt::Display for HealthCondition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_serde_names() {
        use HealthCondition::*;
        for c in [Offline, Gap, NonFinite, Clipping, Clock, Selftest, Disk, Lag, Malformed, Dropped]
        {
            assert_eq!(serde_json::to_string(&c).unwrap(), format!("\"{}\"", c.as_str()));
        }
    }
}
