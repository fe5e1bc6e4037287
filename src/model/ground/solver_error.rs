//! Why a sparse solve of the ground model failed: the errors of the symbolic analysis, the
//! numeric factorisation and the backward-error check of the solvers in `factor` and `ldlt`.
//! `GroundError::Factorisation` carries one with the (ω, k_y) it happened at.

/// A failed symbolic analysis, factorisation or solve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolverError {
    /// faer's symbolic analysis or numeric factorisation failed (its error, as faer words it).
    #[error("{0}")]
    Faer(String),
    /// The scratch memory of a factorisation or solve could not be allocated.
    #[error("scratch: {0}")]
    Scratch(String),
    /// faer returned a simplicial structure where the supernodal one was forced.
    #[error("faer returned a simplicial structure")]
    Simplicial,
    /// An entry of the values lies outside the symbolic pattern (an assembly bug).
    #[error("value ({row}, {col}) outside the symbolic pattern of supernode {supernode}")]
    OutsidePattern { row: usize, col: usize, supernode: usize },
    /// The values or the right-hand sides do not fit the analysed pattern.
    #[error(
        "dimension mismatch: {values} values for {stored} stored entries, {rhs_rows} rhs rows for n = {n}"
    )]
    Dimensions { values: usize, stored: usize, rhs_rows: usize, n: usize },
    /// A zero or non-finite pivot (the LDLᵀ does not pivot).
    #[error("zero or non-finite pivot at column {column}")]
    Pivot { column: usize },
    /// The solution's normwise backward error stayed above the limit after refinement.
    #[error(
        "unstable LDLᵀ: backward error {backward_error:.2e} after {refinements} refinements (limit {limit:.0e})"
    )]
    Unstable { backward_error: f64, refinements: usize, limit: f64 },
    /// The solution holds NaN or infinity (a singular matrix the checks did not catch).
    #[error("non-finite solution (singular matrix?)")]
    NonFinite,
}
