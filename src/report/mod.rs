//! Report outputs.
pub mod plot;
