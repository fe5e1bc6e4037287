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

use super::ground::{self, RawFeModel, RawSoil, RawTunnel};
use super::irregularity::{self, RawIrregularity};
use super::piles::{self, RawPiles};
use super::problem::Checker;
use super::track::{self, RawFstVariant, RawTrack};
use super::train::{self, RawTrain};
use crate::model::site::ModelSite;
use serde::Deserialize;

/// `[model]` as written: everything the prediction model needs about the site, in SI units.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawModelSite {
    /// Layered soil (Table 1).
    pub soil: RawSoil,
    /// Twin shield tunnel (§2.2).
    pub tunnel: RawTunnel,
    /// FE model settings (§2.2, §3.1, Table 2).
    pub fe: RawFeModel,
    /// Train (Table 3).
    pub train: RawTrain,
    /// Ordinary track (Table 3).
    pub track: RawTrack,
    /// Track irregularity excitation (§2.1).
    pub irregularity: RawIrregularity,
    /// Floating-slab variants (Table 4), by id.
    pub fst: Vec<RawFstVariant>,
    /// Row piles (§4.2–4.3).
    pub piles: RawPiles,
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

impl From<RawModelSite> for ModelSite {
    fn from(r: RawModelSite) -> ModelSite {
        ModelSite {
            soil: r.soil.into(),
            tunnel: r.tunnel.into(),
            fe: r.fe.into(),
            train: r.train.into(),
            track: r.track.into(),
            irregularity: r.irregularity.into(),
            fst: r.fst.into_iter().map(Into::into).collect(),
            piles: r.piles.into(),
        }
    }
}
