//! Errors of the full chain: each names the field or object and the value.

use crate::model::bandgap::BandgapError;
use crate::model::ground::GroundError;
use crate::model::passage::PassageError;
use thiserror::Error;

/// Errors of the table builder, the synthesis and the coupling.
#[derive(Debug, Error)]
pub enum ChainError {
    /// The ground model failed (mesh, solve).
    #[error("ground model: {0}")]
    Ground(#[from] GroundError),
    /// The passage (train–track model) failed.
    #[error("passage: {0}")]
    Passage(#[from] PassageError),
    /// A specification value out of range.
    #[error("{field} = {value}: {expected}")]
    BadSpec { field: &'static str, value: String, expected: String },
    /// A receiver index not in the table.
    #[error("receiver {index} is not in the transfer table ({n} receivers: {available})")]
    UnknownReceiver { index: usize, n: usize, available: String },
    /// A support the table has no load point for.
    #[error(
        "support at x = {x_m} m (tube {tube}) has no load point in the transfer table \
         (load offsets: {available}); rebuild the table for this track"
    )]
    NoLoadPoint { tube: usize, x_m: f64, available: String },
    /// The passage's band range is not covered by the table.
    #[error("passage bands {lo}–{hi} Hz are outside the table's {table_lo}–{table_hi} Hz")]
    BandsNotCovered { lo: f64, hi: f64, table_lo: f64, table_hi: f64 },
    /// The 2D pile-barrier model failed (mesh, solve).
    #[error("pile barrier: {0}")]
    Barrier(#[from] BandgapError),
    /// An inconsistent table (from a corrupt cache or a bug).
    #[error("transfer table: {0}")]
    BadTable(String),
}
