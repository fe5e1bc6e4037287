//! Pass-by event detection: a streaming state machine on a running level against an adaptive
//! background estimate, with hysteresis, minimum/maximum duration and pre-/post-roll.
//!
//! This module owns *when* an event happened (sample indices and the detector's levels). It does
//! not analyse the event window: that is `dsp` (spectra) and `criteria` (margins), composed by the
//! caller. Pure: no IO, no `.await`, no clock; time is the sample index of the stream.
//!
//! The detector works on one channel of acceleration (m/s²):
//! 1. a first-order DC blocker (high-pass, `highpass_hz`) removes gravity and offsets;
//! 2. an exponential running mean square with time constant `level_tau_s` and the exact discrete
//!    coefficient a = e^(−1/(fs·τ)) gives the running level L(t) in dB re 1e-6 m/s²;
//! 3. the background B(t) follows L in the dB domain with time constant `background_tau_s`, only
//!    while no event is active (so a pass-by does not raise its own threshold), and is robust
//!    against short spikes because it moves at most ΔL/(fs_tick·τ) per tick;
//! 4. an event starts when L > B + `threshold_db` and ends when L < B + threshold − `hysteresis_db`;
//!    a new trigger within the post-roll extends the event rather than starting another;
//! 5. the reported window is [start − pre_roll, end + post_roll], clamped to the stream.
//!
//! Events that are shorter than `min_duration_s` or longer than `max_duration_s` are reported with
//! their [`EventClass`], never dropped. An event still active when the stream ends is `Truncated`.
//!
//! Defaults (site `[detection]`): `level_tau_s` 1 s, `background_tau_s` 30 s, `threshold_db`
//! 10 dB (TB/T 3152 requires train − background ≥ 10 dB), `hysteresis_db` 3 dB, pre- and
//! post-roll 2 s each, `min_duration_s` 3 s, `max_duration_s` 60 s (events beyond it are cut and
//! `too_long`). On the bundled Munich bridge recording all seven load steps are found; on the
//! bundled synthetic recording all 16 passages.

mod machine;

pub use machine::{Detection, Detector, DetectorConfig, EventClass};
