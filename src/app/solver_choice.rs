//! The `--solver reduced|full` choice of the commands that simulate train passages
//! (`predict ground`, `simulate`): which `model::passage::PassageSolver` they run.

use crate::model::passage::{PassageSolver, ReducedOptions};

/// Track solver of the passages. `reduced` (the default) is one β sweep per excitation line,
/// ≈ 10× faster than `full` with band levels within 0.03 dB of it (`tests/it/model_passage_reduced.rs`);
/// `full` is the reference, and what the recordings committed before 2026-12-24 were made with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum SolverChoice {
    #[default]
    Reduced,
    Full,
}

impl SolverChoice {
    /// The passage solver.
    pub fn solver(self) -> PassageSolver {
        match self {
            SolverChoice::Reduced => PassageSolver::Reduced(ReducedOptions::default()),
            SolverChoice::Full => PassageSolver::Full,
        }
    }
}
