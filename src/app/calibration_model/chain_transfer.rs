//! The transfer part of the calibration forward model from the full chain: the
//! committed transfer cache (`app::transfer_cache::load`, which refuses a stale cache) and
//! `model::chain::band_transfer_db` per tube and speed.

use super::TransferSource;
use crate::app::transfer_cache;
use crate::config::Site;
use crate::model::chain::{band_transfer_db, TableSpec, TransferTable};
use crate::model::passage::{PassageOptions, TrackVariant};
use anyhow::Result;

/// Band range of the committed default cache, Hz.
pub const DEFAULT_BAND_RANGE_HZ: (f64, f64) = (1.0, 50.0);

/// The loaded cache.
pub struct ChainTransfer {
    pub table: TransferTable,
}

impl ChainTransfer {
    /// Loads the site's cache for the band range (refusing a stale or missing one).
    pub fn load(site: &Site, band_lo_hz: f64, band_hi_hz: f64) -> Result<ChainTransfer> {
        let spec = TableSpec::new(band_lo_hz, band_hi_hz);
        Ok(ChainTransfer { table: transfer_cache::load(&site.dir, site, &spec)? })
    }
}

impl TransferSource for ChainTransfer {
    fn receivers_x_m(&self) -> Vec<f64> {
        self.table.receivers_x_m().to_vec()
    }
    fn tube_x_m(&self) -> Vec<f64> {
        // The table holds the section's tubes left to right; the chain numbers them from the
        // receivers' side (tube 0 = the near tube, `model::chain::couple` maps tube t to
        // section tube n − 1 − t), and so do the forward tables' distances r_j.
        self.table.tube_x_m.iter().rev().copied().collect()
    }
    fn hash(&self) -> String {
        self.table.input_hash().to_string()
    }
    fn band_range(&self) -> (f64, f64) {
        self.table.band_range()
    }
    fn band_transfer(
        &self,
        site: &Site,
        variant: TrackVariant,
        tube: usize,
        opts: &PassageOptions,
    ) -> Result<Vec<Vec<f64>>> {
        Ok(band_transfer_db(site.model()?, &self.table, variant, tube, opts)?)
    }
}
