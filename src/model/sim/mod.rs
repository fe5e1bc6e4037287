//! Pure generators of the site simulator (`metrovib simulate`, issue 5 item 7): everything the
//! simulator needs besides the full-chain model itself, seeded and deterministic (ChaCha8
//! streams derived from one user seed; no IO, no clock).
//!
//! * [`rng`]: seed derivation (SplitMix64) and standard normal samples (Box–Muller).
//! * [`timetable`]: the passages to simulate: times (fixed headway with jitter, or given
//!   offsets), tubes and directions alternating, speed scatter, per-passage irregularity seeds
//!   and the roughness trend.
//! * [`ambient`]: the ambient ground background: a documented 1/3-octave target shape plus a
//!   sensor noise floor, synthesised as stationary Gaussian noise continuous over any length.
//! * [`resample`]: the model's band-limited periodic record → the sensor rate by spectral
//!   zero-padding, with an exact sub-sample time shift, and the end taper.
//! * [`mix`]: placing the resampled passages into one continuous signal with the ambient.
//!
//! The simulator composes these with `model::chain::predict_passage` in `app::simulate`.

pub mod ambient;
pub mod mix;
pub mod resample;
pub mod rng;
pub mod timetable;

/// Errors of the simulator's generators; each names the option (CLI flag) at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    #[error("{option}: {reason}")]
    Invalid { option: &'static str, reason: String },
}

pub(crate) fn invalid(option: &'static str, reason: impl Into<String>) -> SimError {
    SimError::Invalid { option, reason: reason.into() }
}
