//! The alert rule engine: turns level observations (interval values and pass-by events assessed
//! against a sensor's criteria) and system-health observations into deduplicated
//! [`Notification`](crate::sink::Notification)s, exactly one per alert state change.
//!
//! Pure, like `dsp` and `detect`: no IO, no `.await`, no clock. Every observation carries its
//! data time ([`TimestampNs`](crate::units::TimestampNs)); hold times are measured in that time.
//! The whole engine state ([`EngineState`]: every raised or pending alert and the next `seq`) is
//! serde-serialisable so the daemon persists it (SQLite `alert_state`) in the same transaction as
//! the notifications it produced, and restores it on restart: no duplicate alerts after a crash.
//!
//! * `rules`: the thresholds (hysteresis, hold, health limits) and the pure health predicates.
//! * `engine`: the state machine per alert key and the notification builder.

pub mod engine;
pub mod rules;

pub use engine::{AlertEngine, Basis, EngineState, HealthObservation, KeyState, LevelObservation};
pub use rules::{HealthRules, LevelRules};
