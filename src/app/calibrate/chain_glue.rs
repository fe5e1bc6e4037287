//! The transfer part of the calibration forward model from the full chain (issue 5): the
//! committed transfer cache (`app::transfer_cache::load`, which refuses a stale cache) and
//! `model::chain::band_transfer_db` per tube and speed.

use crate::app::transfer_cache;
use crate::config::Site;
use crate::model::chain::{band_transfer_db, TableSpec, TransferTable};
use crate::model::passage::{PassageOptions, TrackVariant};
use anyhow::Result;
use std::path::Path;

/// The loaded cache and what the calibration needs of it.
pub struct Transfer {
    pub table: TransferTable,
}

impl Transfer {
    pub fn load(site_dir: &Path, site: &Site, band_lo_hz: f64, band_hi_hz: f64) -> Result<Transfer> {
        let spec = TableSpec::new(band_lo_hz, band_hi_hz);
        Ok(Transfer { table: transfer_cache::load(site_dir, site, &spec)? })
    }
    pub fn receivers_x_m(&self) -> Vec<f64> {
        self.table.receivers_x_m().to_vec()
    }
    pub fn tube_x_m(&self) -> Vec<f64> {
        self.table.tube_x_m.clone()
    }
    pub fn hash(&self) -> String {
        self.table.input_hash().to_string()
    }
    pub fn band_range(&self) -> (f64, f64) {
        self.table.band_range()
    }
    /// Tr [receiver][band] for a passage in `tube` described by `opts`.
    pub fn band_transfer(&self, site: &Site, variant: TrackVariant, tube: usize, opts: &PassageOptions) -> Result<Vec<Vec<f64>>> {
        Ok(band_transfer_db(&site.model, &self.table, variant, tube, opts)?)
    }
}
