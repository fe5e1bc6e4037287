//! The calibration's forward model of a site, shared by `calibrate` (batch), `serve`
//! (continuous calibration) and `predict_ground` (predictions with a snapshot's θ): the
//! transfer it uses (`chain_transfer`: the chain's transfer cache), its tables (`tables`, built
//! from the site or read from the site's `calibration-cache/`), the parameter set for a speed
//! range, and the snapshot files (`snapshot_files`). This is file IO and wiring; the estimators
//! themselves are the pure `calibrate`.

pub mod chain_transfer;
pub mod snapshot_files;
pub mod tables;

use crate::calibrate::{default_params, Nominal, RoughnessSpec, Tables};
use crate::config::Site;
use anyhow::{anyhow, Context, Result};
use std::path::{Path, PathBuf};

/// The transfer part of the forward model (the chain's transfer cache in the CLI and the
/// daemon; tests supply analytic ones).
pub trait TransferSource: Send + Sync {
    /// Receivers, lateral from the line centreline, m.
    fn receivers_x_m(&self) -> Vec<f64>;
    /// Tube axes, lateral, m, indexed as `band_transfer`'s `tube` (tube 0 = the near tube of
    /// the chain).
    fn tube_x_m(&self) -> Vec<f64>;
    /// Hash of everything the transfer was computed from.
    fn hash(&self) -> String;
    /// Nominal band range covered, Hz.
    fn band_range(&self) -> (f64, f64);
    /// Tr \[receiver\]\[band\], dB re (1 µm/s²)/N, for a passage in `tube` described by `opts`.
    fn band_transfer(
        &self,
        site: &Site,
        variant: crate::model::passage::TrackVariant,
        tube: usize,
        opts: &crate::model::passage::PassageOptions,
    ) -> Result<Vec<Vec<f64>>>;
}

/// How the irregularity correction is parametrised on the CLI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoughnessChoice {
    /// One offset per 1/`per_octave`-octave wavelength band: 3 gives the one-third-octave
    /// bands of roughness practice (EN 15610), 1 octave bands, each with three times the data
    /// of a third-octave node (the per-band scatter of a fit falls as 1/√data).
    Bands { per_octave: u32 },
    /// Level + short-wave slope.
    Parametric,
}

/// FNV-1a 64 of the text, hex.
pub fn fnv64_hex(text: &str) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for b in text.as_bytes() {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

/// The site and the loaded transfer cache.
pub struct SiteModel {
    pub site: Site,
    pub site_dir: PathBuf,
    pub transfer: Box<dyn TransferSource>,
    pub band_lo_hz: f64,
    pub band_hi_hz: f64,
}

impl SiteModel {
    /// The site with its transfer; the fit's band range is the requested one within the
    /// transfer's.
    pub fn new(
        site: Site,
        transfer: Box<dyn TransferSource>,
        band_lo: Option<f64>,
        band_hi: Option<f64>,
    ) -> Result<SiteModel> {
        let site_dir = site.dir.clone();
        let (tlo, thi) = transfer.band_range();
        Ok(SiteModel {
            site,
            site_dir,
            transfer,
            band_lo_hz: band_lo.unwrap_or(tlo).max(tlo),
            band_hi_hz: band_hi.unwrap_or(thi).min(thi),
        })
    }

    /// Receiver index of a sensor: the transfer cache's receiver at the sensor's distance from
    /// the centreline (within 0.5 m).
    pub fn receiver_of(&self, sensor_id: &str) -> Option<usize> {
        let s = self.site.sensors.iter().find(|s| s.id == sensor_id)?;
        let x = s.distance_from_centreline_m;
        self.transfer.receivers_x_m().iter().position(|r| (r - x).abs() <= 0.5)
    }

    /// The forward tables for `req`, from the cache file when its key matches, else built and
    /// cached (or, with `cached_only`, an error naming the file that was looked for). Returns
    /// the tables and the inputs' hash.
    pub fn tables(
        &self,
        req: &tables::TableRequest,
        free_eta: bool,
        progress: bool,
        cached_only: bool,
    ) -> Result<(Tables, String)> {
        // The key hashes the site text: a site file that cannot be read is an error, never the
        // hash of an empty text (which would match tables of any unreadable site).
        let site_text = std::fs::read_to_string(&self.site.file).with_context(|| {
            format!("reading {} for the forward tables' key", self.site.file.display())
        })?;
        let site_hash = fnv64_hex(&site_text);
        let key = fnv64_hex(&format!(
            "{site_text}\n{}\n{}",
            self.transfer.hash(),
            serde_json::to_string(req)?
        ));
        let dir = self.site_dir.join("calibration-cache");
        let path = dir.join(format!("forward-{}-{key}.json", req.variant));
        if let Ok(text) = std::fs::read_to_string(&path) {
            match serde_json::from_str::<ForwardCache>(&text) {
                Ok(c) if c.key == key => return Ok((c.tables, key)),
                _ => eprintln!(
                    "calibrate: forward cache {} unreadable or stale; rebuilding",
                    path.display()
                ),
            }
        }
        if cached_only {
            return Err(anyhow!(
                "forward tables {} are not cached (or stale) and --cached-tables-only was given",
                path.display()
            ));
        }
        let variant = tables::variant_of(self.site.model()?, &req.variant)?;
        let t = tables::build(
            &self.site,
            req,
            &mut |tube, o| self.transfer.band_transfer(&self.site, variant, tube, o),
            progress,
        )?;
        let cache = ForwardCache {
            key: key.clone(),
            site_hash,
            transfer_hash: self.transfer.hash(),
            variant: req.variant.clone(),
            free_eta,
            free_fst: req.free_fst,
            free_fastener: req.free_fastener,
            tables: t,
        };
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        let tmp = dir.join(format!(".forward-{key}.tmp"));
        std::fs::write(&tmp, serde_json::to_vec(&cache)?)
            .with_context(|| format!("writing {}", tmp.display()))?;
        std::fs::rename(&tmp, &path).with_context(|| format!("renaming to {}", path.display()))?;
        Ok((cache.tables, key))
    }
}

/// The forward-table cache file (`<site>/calibration-cache/forward-<variant>-<key>.json`).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ForwardCache {
    /// Hash of the site file, the transfer cache's hash and the table request.
    pub key: String,
    /// Hash of the site file alone (the daemon refuses tables of another site text).
    pub site_hash: String,
    pub transfer_hash: String,
    pub variant: String,
    pub free_eta: bool,
    pub free_fst: bool,
    pub free_fastener: bool,
    pub tables: Tables,
}

/// The newest forward cache of a variant whose site hash matches the site file now.
pub fn latest_forward_cache(
    site_dir: &Path,
    variant: &str,
) -> Result<Option<(PathBuf, ForwardCache)>> {
    let dir = site_dir.join("calibration-cache");
    let Ok(rd) = std::fs::read_dir(&dir) else { return Ok(None) };
    let site_file = site_dir.join("site.toml");
    let site_text = std::fs::read_to_string(&site_file)
        .with_context(|| format!("reading {} for the forward tables' key", site_file.display()))?;
    let site_hash = fnv64_hex(&site_text);
    let prefix = format!("forward-{variant}-");
    let mut files: Vec<(std::time::SystemTime, PathBuf)> = rd
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name().to_str().is_some_and(|n| n.starts_with(&prefix) && n.ends_with(".json"))
        })
        .filter_map(|e| Some((e.metadata().ok()?.modified().ok()?, e.path())))
        .collect();
    files.sort();
    for (_, p) in files.into_iter().rev() {
        let text =
            std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
        match serde_json::from_str::<ForwardCache>(&text) {
            Ok(c) if c.site_hash == site_hash => return Ok(Some((p, c))),
            Ok(_) => {
                tracing::warn!(file = %p.display(), "forward tables of another site.toml text; skipped")
            }
            Err(e) => {
                tracing::warn!(file = %p.display(), error = %e, "forward tables unreadable; skipped")
            }
        }
    }
    Ok(None)
}

/// The parameter set for passages at these speeds (irregularity nodes cover their λ range at
/// the choice's nodes per octave, prior 0 ± 10 dB).
pub fn params_with(
    model_bands: &[crate::calibrate::BandInfo],
    nominal: &Nominal,
    speeds: (f64, f64),
    roughness: RoughnessChoice,
    free_eta: bool,
    free_fst: bool,
    free_fastener: bool,
) -> Result<crate::calibrate::ParamSet> {
    let f_lo = model_bands.first().map(|b| b.center_hz).ok_or_else(|| anyhow!("no bands"))?;
    let f_hi = model_bands.last().map(|b| b.center_hz).unwrap_or(f_lo);
    let spec = match roughness {
        RoughnessChoice::Bands { per_octave } => RoughnessSpec::bands_covering(
            speeds.0 / f_hi,
            speeds.1 / f_lo,
            per_octave as f64,
            10.0,
        )?,
        RoughnessChoice::Parametric => RoughnessSpec::Parametric {
            switch_wavelength_m: 1.0,
            prior_std_db: 10.0,
            slope_prior_std_db: 5.0,
        },
    };
    Ok(default_params(&spec, nominal, free_eta, free_fst, free_fastener))
}

/// The site's transfer source: the committed transfer cache of the full chain,
/// default band range 1–50 Hz.
pub fn load_transfer(site: &Site) -> Result<Box<dyn TransferSource>> {
    site.model()?;
    let (lo, hi) = chain_transfer::DEFAULT_BAND_RANGE_HZ;
    Ok(Box::new(chain_transfer::ChainTransfer::load(site, lo, hi)?))
}
