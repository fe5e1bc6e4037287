//! `metrovib calibrate`: the batch calibration of the site model on recordings (issue 6 item 6),
//! and `metrovib calibrate history`. Loads the site and the committed transfer cache, reads
//! each recording's passages (`ingest`), builds (or loads from its cache) the forward model's
//! tables (`tables`), fits θ by MAP Levenberg–Marquardt twice (the second pass with the per-band
//! scatter estimated from the first pass's residuals), and writes the JSON document
//! (`metrovib.calibrate/1`), the HTML report (`report`) and a snapshot (`snapshots`).

pub mod chain_glue;
mod doc;
use doc::document;
pub use doc::summary;
pub mod ingest;
mod report;
pub mod snapshots;
pub mod tables;

use crate::calibrate::{
    default_params, estimate_noise, fit_batch, FitOptions, FitResult, ForwardModel, NoiseModel,
    Nominal, PassageObs, RoughnessSpec, Snapshot, Tables,
};
use crate::config::Site;
use crate::source::mcap_read::read_recording;
use crate::units::TimestampNs;
use anyhow::{anyhow, Context, Result};
use serde::Serialize;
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
    /// Tr [receiver][band], dB re (1 µm/s²)/N, for a passage in `tube` described by `opts`.
    fn band_transfer(
        &self,
        site: &Site,
        variant: crate::model::passage::TrackVariant,
        tube: usize,
        opts: &crate::model::passage::PassageOptions,
    ) -> Result<Vec<Vec<f64>>>;
}

/// Schema id of the JSON document.
pub const CALIBRATE_SCHEMA: &str = "metrovib.calibrate/1";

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

/// Options of one batch calibration.
#[derive(Debug, Clone)]
pub struct CalibrateOptions {
    pub site: PathBuf,
    pub recordings: Vec<PathBuf>,
    /// `ordinary`, `cfst`, `sfst`.
    pub variant: String,
    pub roughness: RoughnessChoice,
    pub free_eta: bool,
    pub free_fst: bool,
    pub free_fastener: bool,
    /// Initial per-band scatter σ_b, dB (re-estimated from the residuals).
    pub sigma_db: f64,
    /// Per-passage offset σ_o, dB.
    pub sigma_offset_db: f64,
    /// How the background before each pass-by enters (`ingest::BackgroundMode`).
    pub background: ingest::BackgroundMode,
    /// `subtract` mode: band selection margin over the background, dB.
    pub margin_db: f64,
    /// Band range of the fit (None: the transfer cache's).
    pub band_lo_hz: Option<f64>,
    pub band_hi_hz: Option<f64>,
    /// Write a snapshot under the site's `snapshots/`.
    pub write_snapshot: bool,
    pub progress: bool,
    /// Irregularity realisations of the forward tables' ensemble
    /// (`tables::DEFAULT_ENSEMBLE_SEEDS`).
    pub ensemble_seeds: usize,
    /// Excitation lines per band of the forward tables' passages (`TableRequest::lines_per_band`).
    pub table_lines_per_band: usize,
    /// Fail instead of building forward tables that are not cached.
    pub cached_tables_only: bool,
}

/// One parameter in the JSON document.
#[derive(Debug, Clone, Serialize)]
pub struct ParamDoc {
    pub name: String,
    pub value: f64,
    pub std: f64,
    pub unit: String,
    pub prior: f64,
    /// Prior std in the estimator's coordinate (dB, or ln units for positive parameters).
    pub prior_std_internal: f64,
}

/// One passage in the JSON document.
#[derive(Debug, Clone, Serialize)]
pub struct PassageDoc {
    pub id: String,
    pub time_utc: String,
    pub speed_m_s: f64,
    pub speed_source: crate::calibrate::SpeedSource,
    pub tube: usize,
    pub observations: usize,
    pub event_correction_db: f64,
    pub offset_db: f64,
}

/// Recovered irregularity per band at the reference speed.
#[derive(Debug, Clone, Serialize)]
pub struct RoughnessDoc {
    pub nominal_hz: f64,
    pub wavelength_m: f64,
    pub site_db: f64,
    pub recovered_db: f64,
    pub fra_class6_db: f64,
}

/// The `metrovib.calibrate/1` document.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrateDoc {
    pub schema: &'static str,
    pub metrovib_version: &'static str,
    pub site_id: String,
    pub variant: String,
    pub recordings: Vec<String>,
    pub transfer_cache_hash: String,
    pub inputs_hash: String,
    pub c_m_s: f64,
    pub eta0: f64,
    pub reference_speed_m_s: f64,
    pub parameters: Vec<ParamDoc>,
    pub misfit_db_before: f64,
    pub misfit_db_after: f64,
    pub condition_number: f64,
    pub identifiable: bool,
    pub confounded: Vec<Vec<String>>,
    pub warnings: Vec<String>,
    pub iterations: usize,
    pub converged: bool,
    pub sigma_db: Vec<(f64, f64)>,
    pub passages: Vec<PassageDoc>,
    pub roughness: Vec<RoughnessDoc>,
    pub notes: Vec<String>,
    pub snapshot: Option<String>,
}

/// Everything a batch run produced.
pub struct CalibrateOutcome {
    pub doc: CalibrateDoc,
    pub model: ForwardModel,
    pub fit: FitResult,
    pub passages: Vec<PassageObs>,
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

/// The lowest band of a batch fit unless `--band-lo` says otherwise, Hz. The forward model's
/// source term is dynamic-only (it scales with the irregularity), while a measured passage
/// also carries the quasi-static moving axle loads, which dominate the 1–5 Hz bands at 36 m:
/// in the closed loop on the bundled synthetic recording, fitting from 1 Hz put +18–21 dB of
/// spurious irregularity at the 1.6–5 Hz wavelengths (README "Calibration").
pub const DEFAULT_BAND_LO_HZ: f64 = 6.3;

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
        let site_text = std::fs::read_to_string(&self.site.file).unwrap_or_default();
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
        let variant = tables::variant_of(&self.site.model, &req.variant)?;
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
    let site_text = std::fs::read_to_string(site_dir.join("site.toml")).unwrap_or_default();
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

/// Reads the passages of the recordings.
pub fn read_passages(
    sm: &SiteModel,
    recordings: &[PathBuf],
    bands: &[crate::calibrate::BandInfo],
    background: ingest::BackgroundMode,
    margin_db: f64,
    notes: &mut Vec<String>,
) -> Result<Vec<PassageObs>> {
    let mut all = Vec::new();
    for path in recordings {
        let (rec, errors) = read_recording(path);
        for e in errors {
            notes.push(format!("{}: {e}", path.display()));
        }
        let trains = ingest::read_trains(path, &mut *notes);
        let got = ingest::passages_of(
            &sm.site,
            &rec,
            bands,
            &|id| sm.receiver_of(id),
            &trains,
            &ingest::IngestOptions {
                background,
                margin_db,
                record_s: 32.0,
                match_s: ingest::TRAIN_MATCH_S,
                site_speed_m_s: sm.site.model.train.speed_m_s(),
            },
        );
        notes.extend(got.notes);
        all.extend(got.passages.into_iter().filter(|p| !p.obs.is_empty()));
    }
    Ok(all)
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

/// Runs a batch calibration of `site` with `transfer`.
pub fn run(
    o: &CalibrateOptions,
    site: Site,
    transfer: Box<dyn TransferSource>,
) -> Result<CalibrateOutcome> {
    let sm = SiteModel::new(
        site,
        transfer,
        Some(o.band_lo_hz.unwrap_or(DEFAULT_BAND_LO_HZ)),
        o.band_hi_hz,
    )?;
    let (lo, hi) = crate::dsp::octave::band_range(sm.band_lo_hz, sm.band_hi_hz)
        .ok_or_else(|| anyhow!("band range {}–{} Hz", sm.band_lo_hz, sm.band_hi_hz))?;
    let mut notes = Vec::new();
    // Ordinary track has no FST springs: their damping cannot be a parameter there.
    let free_fst = o.free_fst && o.variant != "ordinary";
    if o.free_fst && !free_fst {
        notes.push("ordinary track: the FST spring damping is not a parameter".to_string());
    }
    let bands: Vec<crate::calibrate::BandInfo> = crate::dsp::octave::bands(lo, hi)
        .iter()
        .map(|b| crate::calibrate::BandInfo { nominal_hz: b.nominal_hz, center_hz: b.center_hz })
        .collect();
    let passages =
        read_passages(&sm, &o.recordings, &bands, o.background, o.margin_db, &mut notes)?;
    if passages.is_empty() {
        return Err(anyhow!(
            "no passages with usable band levels in {} recording(s); notes: {}",
            o.recordings.len(),
            notes.join("; ")
        ));
    }
    let vmin = passages.iter().map(|p| p.speed_m_s).fold(f64::INFINITY, f64::min);
    let vmax = passages.iter().map(|p| p.speed_m_s).fold(0.0, f64::max);
    let req = tables::TableRequest {
        variant: o.variant.clone(),
        band_lo_hz: sm.band_lo_hz,
        band_hi_hz: sm.band_hi_hz,
        speed_min_m_s: vmin,
        speed_max_m_s: vmax,
        free_fst,
        free_fastener: o.free_fastener,
        receivers_x_m: sm.transfer.receivers_x_m(),
        tube_x_m: sm.transfer.tube_x_m(),
        ensemble_seeds: o.ensemble_seeds,
        lines_per_band: o.table_lines_per_band,
    };
    let (t, inputs_hash) = sm.tables(&req, o.free_eta, o.progress, o.cached_tables_only)?;
    let nominal = Nominal {
        eta0: t.eta0,
        fst_damping_n_s_m: t.fst_damping0,
        fastener_damping_n_s_m: t.fastener_damping0,
    };
    let params = params_with(
        &t.bands,
        &nominal,
        (vmin, vmax),
        o.roughness,
        o.free_eta,
        free_fst,
        o.free_fastener,
    )?;
    let model = ForwardModel::new(t, params)?;
    let noise0 = NoiseModel::uniform(model.tables.bands.len(), o.sigma_db, o.sigma_offset_db);
    let fopts = FitOptions::default();
    let first = fit_batch(&model, &passages, &noise0, None, &fopts)?;
    let noise = estimate_noise(&first, &noise0, 0.5);
    let mut fit = fit_batch(&model, &passages, &noise, Some(&first.u), &fopts)?;
    fit.misfit_db_before = first.misfit_db_before;
    let doc = document(&sm, o, &model, &fit, &noise, &passages, &inputs_hash, notes)?;
    let mut out = CalibrateOutcome { doc, model, fit, passages };
    if o.write_snapshot {
        let snap = snapshot_of(&sm, &out, "batch")?;
        let path = snapshots::write(&sm.site_dir, &snap)?;
        out.doc.snapshot = Some(path.display().to_string());
    }
    Ok(out)
}

fn utc(ns: i64) -> String {
    TimestampNs(ns).to_utc_string()
}

fn now_utc() -> String {
    let ns = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as i64)
        .unwrap_or(0);
    utc(ns)
}

/// The snapshot of a batch outcome.
pub fn snapshot_of(sm: &SiteModel, out: &CalibrateOutcome, estimator: &str) -> Result<Snapshot> {
    let first = out.passages.iter().map(|p| p.time_ns).min().unwrap_or(0);
    let last = out.passages.iter().map(|p| p.time_ns).max().unwrap_or(0);
    let mut snap = Snapshot::of(
        &out.model,
        &out.fit.u,
        &out.fit.diagnostics.covariance,
        &sm.site.id,
        estimator,
        &out.doc.inputs_hash,
        &now_utc(),
        out.fit.misfit_db_after,
        out.fit.diagnostics.condition_number,
        crate::calibrate::DataWindow {
            first_utc: utc(first),
            last_utc: utc(last),
            passages: out.passages.len() as u64,
            rejected: 0,
            train_log_passages: out
                .passages
                .iter()
                .filter(|p| p.speed_source == crate::calibrate::SpeedSource::TrainsTopic)
                .count() as u64,
        },
    );
    snap.variant = Some(out.doc.variant.clone());
    Ok(snap)
}

/// The HTML report of a batch outcome.
pub fn render_report(out: &CalibrateOutcome) -> Result<String> {
    report::render(out)
}

/// The site's transfer source: the committed transfer cache of the full chain (issue 5),
/// default band range 1–50 Hz.
pub fn load_transfer(site: &Site) -> Result<Box<dyn TransferSource>> {
    let (lo, hi) = chain_glue::DEFAULT_BAND_RANGE_HZ;
    Ok(Box::new(chain_glue::ChainTransfer::load(site, lo, hi)?))
}
