//! The physical description of the site that the prediction model and calibration will use:
//! soil, tunnel, FE settings, train, track, floating-slab variants and piles.
//!
//! Owns only the aggregate [`ModelSite`] and the order of its checks; each part lives in its
//! own file.
//!
//! There is no `[model.modes]` (the paper's "rail 10 modes, plate 20 × 10", §4.1): the rails use
//! the closed-form quasi-periodic Green's function, which needs no modes (track-model §4), and
//! the slab's Legendre Ritz basis (28 × 5) and mode cut-off (800 Hz) are numerical settings of
//! `model::track::SlabParams`, fixed by a convergence test (`tests/it/model_track.rs`:
//! `plate_basis_converged_for_slab_on_springs`), not site data. A site that still has the
//! section is rejected as an unknown key.

use super::ground::{self, FeModel, Soil, Tunnel};
use super::irregularity::{self, Irregularity};
use super::piles::{self, Piles};
use super::problem::Checker;
use super::track::{self, FstVariant, Track};
use super::train::{self, Train};
use serde::{Deserialize, Serialize};

/// Everything the model needs about the site, in SI units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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

pub(crate) fn check_model(m: &ModelSite, ck: &mut Checker) {
    ground::check_soil(&m.soil, ck);
    ground::check_tunnel(&m.tunnel, ck);
    ground::check_fe(&m.fe, &m.soil, &m.tunnel, ck);
    train::check_train(&m.train, ck);
    track::check_track(&m.track, ck);
    track::check_fst(&m.fst, ck);
    irregularity::check_irregularity(&m.irregularity, ck);
    let vs1 = m.soil.layers.first().map(|l| l.material().vs_m_s());
    piles::check_piles(&m.piles, vs1, ck);
    if let Some(i) = m.piles.matrix_layer {
        if i >= m.soil.layers.len() {
            ck.err(
                "model.piles.matrix_layer",
                format!("{i} is not a soil layer index (the site has {})", m.soil.layers.len()),
            );
        }
    }
}
