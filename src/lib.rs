//! metrovib: a monitoring and model-calibration daemon for metro-induced vibration.
//!
//! (Architecture overview: see ARCHITECTURE section below, filled in as modules land.)

pub mod config;
pub mod criteria;
pub mod detect;
pub mod dsp;
pub mod report;
pub mod sample;
pub mod source;
pub mod units;
