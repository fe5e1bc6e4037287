//! The monitoring logic that the replay and the daemon share, as a library: no IO, no
//! `.await`, no clock (time is the data's own, `TimestampNs`). `app` reads files and sockets
//! and hands the data here; what comes back are documents, rows and alert observations.
//!
//! - `settings`: the site's analysis, detection and criteria settings in the analysis chain's
//!   own types.
//! - `clean_segments`: a sensor's decoded blocks → the clean contiguous runs of one axis that
//!   may be analysed, and the quality issues in document form (crate invariant 4 lives here).
//! - `whole_record`: the figures of several clean segments combined into whole-record ones.
//! - `event_analysis`: one pass-by window → its event document (the paper's one-window
//!   method) and band spectrum.
//! - `doc_forms`: analysis results → their form in the versioned documents of `doc`.
//! - `record_analysis`: a recording in memory → the `metrovib.analyze/1` document.
//! - `replay`: a recording in memory → the `metrovib.replay/1` document and report figures.
//! - `sensor_analysis`: the daemon's per-sensor streaming analysis: blocks in, interval values,
//!   events and per-block health findings out.
//! - `alert_observations`: assessments → the alert engine's observations.
//! - `health_rows`: per-block health findings → coalesced rows of the health history.
//! - `rows`: interval values and events → the rows the daemon stores.
//! - `resume`: what a restarted daemon skips, re-analyses and filters.
//! - `calibration_passages`: events of several sensors → measured passages for calibration,
//!   batch and daemon alike.
//! - `passage_assembly`: the daemon's stream of events → complete passages, matched against
//!   the train log.

pub mod alert_observations;
pub mod calibration_passages;
pub mod clean_segments;
pub mod doc_forms;
pub mod event_analysis;
pub mod health_rows;
pub mod passage_assembly;
pub mod record_analysis;
pub mod replay;
pub mod resume;
pub mod rows;
pub mod sensor_analysis;
pub mod settings;
pub mod whole_record;
