//! The physical description of a site as the prediction model takes it: soil, tunnel, FE
//! settings, train, track, floating-slab variants, track irregularity and piles, in SI units.
//!
//! The model owns these types; they carry no serde schema. `config` reads the site file into its
//! raw twins (`config::model::RawModelSite`, …), checks them and converts them into these, once,
//! at load. Their `Debug` form is part of the transfer tables' input hash
//! (`model::chain::table::hash_input`): renaming a type or a field here invalidates every
//! committed table.

pub mod ground;
pub mod irregularity;
pub mod material;
pub mod piles;
pub mod track;
pub mod train;

pub use ground::{
    Boundary, BoundaryCoefficients, DepthReference, FeModel, Rayleigh, Soil, SoilLayer, Tunnel,
};
pub use irregularity::{Irregularity, PhaseModel, RoughnessBand};
pub use material::Material;
pub use piles::{LocalResonancePile, MaterialReading, Piles, PipePile};
pub use track::{FstVariant, Track};
pub use train::{InertiaLabelReading, Train};

/// Everything the model needs about the site, in SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSite {
    /// Layered soil (Table 1).
    pub soil: Soil,
    /// Twin shield tunnel (§2.2).
    pub tunnel: Tunnel,
    /// FE model settings (§2.2, §3.1, Table 2).
    pub fe: FeModel,
    /// Train (Table 3).
    pub train: Train,
    /// Ordinary track (Table 3).
    pub track: Track,
    /// Track irregularity excitation (§2.1).
    pub irregularity: Irregularity,
    /// Floating-slab variants (Table 4), by id.
    pub fst: Vec<FstVariant>,
    /// Row piles (§4.2–4.3).
    pub piles: Piles,
}

impl ModelSite {
    /// The FST variant with this id.
    pub fn fst_variant(&self, id: &str) -> Option<&FstVariant> {
        self.fst.iter().find(|v| v.id == id)
    }
}
