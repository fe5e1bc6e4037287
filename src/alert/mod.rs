//! The alert rule engine: turns level observations (interval values and pass-by events assessed
//! against a sensor's criteria) and system-health observations into deduplicated
//! [`Notification`]s, exactly one per alert state change.
//!
//! Pure, like `dsp` and `detect`: no IO, no `.await`, no clock. Every observation carries its
//! data time ([`TimestampNs`](crate::units::TimestampNs)); hold times are measured in that time.
//! The whole engine state ([`EngineState`]: every raised or pending alert and the next `seq`) is
//! serde-serialisable so the daemon persists it (SQLite `alert_state`) in the same transaction as
//! the notifications it produced, and restores it on restart: no duplicate alerts after a crash.
//!
//! * `rules`: the thresholds (hysteresis, hold, health limits) and the pure health predicates.
//! * `engine`: the state machine per alert key and the notification builder.
//! * `notification`: the engine's output type, which every sink delivers.
//!
//! # Alert engine
//!
//! Per sensor × criterion × band (per-band criteria; or the worst band with `per_band = false`)
//! and basis (interval or event): a warning below the criterion's warning margin and an alarm
//! above the limit; clear only `hysteresis_db` above the threshold; interval alerts must persist
//! and clear for `hold_s`; events raise at once and clear on a compliant event. Health alerts
//! clear after `clear_after_s` without the condition. Exactly one notification per state change,
//! `seq` increasing by one over the daemon's life. Keys `site/sensor/criterion/<band>Hz/basis/severity`
//! and `site/sensor/health/condition`.
//! Calibration drift enters as observations of criterion `calibration_drift` (band = nominal Hz)
//! and `calibration_misfit`, sensor `calibration`, margin = threshold − rise.

pub mod engine;
pub mod health;
pub mod notification;
pub mod rules;

pub use engine::{AlertEngine, Basis, EngineState, HealthObservation, KeyState, LevelObservation};
pub use health::HealthCondition;
pub use notification::{AlertStatus, AlertSubject, Notification, Severity};
pub use rules::{HealthRules, LevelRules};
