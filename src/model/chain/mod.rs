//! The full chain (issue 5 items 4–5): the support forces of the train–track model
//! (`model::passage`) carried through the 2.5D ground model (`model::ground`) to surface
//! receivers. Pure (no IO, no clock); the on-disk cache of the transfer table lives in
//! `app::transfer_cache`.
//!
//! * `table`: [`TransferTable`] (G(x_r; x_p, k_y, ω) samples per band) and its [`TableSpec`].
//! * `grid`: the (ω, k_y) grid rules (solve frequencies per band, k_max(ω), Δk_y(ω)).
//! * `build`: the table builder (adaptive k_y refinement, rayon over pairs via the ground
//!   model, progress callback).
//! * `synth`: k_y → Δy synthesis H(x_r, Δy; x_p, ω) (exact integral of the piecewise-linear
//!   k_y interpolant, cosine taper at k_max, even/odd symmetry).
//! * `barrier`: a row-pile barrier's transmission applied to the waves crossing it
//!   ([`barrier::BarrierFactors`], a documented 2D approximation).
//! * `couple`: [`predict_passage`], [`band_transfer_db`]: U_r(ω) = Σ_p H_p(ω)·F_p(ω).
//!
//! Conventions: the ground model's (x lateral from the line centreline, z depth down,
//! û(k_y) = ∫u e^{+ik_y y}dy); support forces push down on the invert (+z); outputs are
//! vertical **up** positive and lateral towards the receivers (+x) positive.

pub mod barrier;
pub mod build;
pub mod couple;
pub mod error;
pub mod grid;
pub mod synth;
pub mod table;

pub use build::{build_table, BuildProgress};
pub use couple::{
    band_transfer_db, predict_passage, predict_through, predict_with_passage, receiver_spectra,
    receiver_spectra_through, BandLevel, PathGainDb, ReceiverPrediction, ReceiverSpectra,
    ScenarioPrediction,
};
pub use error::ChainError;
pub use grid::{GridRules, KyGrid};
pub use table::{BandBlock, FrequencyBlock, LoadPoint, TableSpec, TransferTable};
