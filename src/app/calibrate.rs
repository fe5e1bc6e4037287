//! `metrovib calibrate`: the batch calibration of the site model on recordings,
//! and `metrovib calibrate history`. Loads the site and the committed transfer cache, reads
//! each recording's passages (`ingest`), builds (or loads from its cache) the forward model's
//! tables (`tables`), fits θ by MAP Levenberg–Marquardt twice (the second pass with the per-band
//! scatter estimated from the first pass's residuals), and writes the JSON document
//! (`metrovib.calibrate/1`), the HTML report (`report`) and a snapshot (`snapshots`).

mod doc;
mod report;

use super::calibration_model::{
    params_with, snapshot_files, tables, RoughnessChoice, SiteModel, TransferSource,
};
use crate::doc::calibrate::CalibrateDoc;
use doc::document;

use crate::calibrate::{
    estimate_noise, fit_batch, FitOptions, FitResult, ForwardModel, NoiseModel, Nominal,
    PassageObs, Snapshot,
};
use crate::config::Site;
use crate::monitor::calibration_passages as passages;
use crate::source::mcap_read::read_recording;
use crate::source::trains::TrainLog;
use crate::units::TimestampNs;
use anyhow::{anyhow, Result};
use std::path::{Path, PathBuf};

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
    /// How the background before each pass-by enters (`passages::BackgroundMode`).
    pub background: passages::BackgroundMode,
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

/// Everything a batch run produced.
pub struct CalibrateOutcome {
    pub doc: CalibrateDoc,
    pub model: ForwardModel,
    pub fit: FitResult,
    pub passages: Vec<PassageObs>,
}

/// The lowest band of a batch fit unless `--band-lo` says otherwise, Hz. The forward model's
/// source term is dynamic-only (it scales with the irregularity), while a measured passage
/// also carries the quasi-static moving axle loads, which dominate the 1–5 Hz bands at 36 m:
/// in the closed loop on the bundled synthetic recording, fitting from 1 Hz put +18–21 dB of
/// spurious irregularity at the 1.6–5 Hz wavelengths (README "Calibration").
pub const DEFAULT_BAND_LO_HZ: f64 = 6.3;

/// Reads the passages of the recordings.
pub fn read_passages(
    sm: &SiteModel,
    recordings: &[PathBuf],
    bands: &[crate::calibrate::BandInfo],
    background: passages::BackgroundMode,
    margin_db: f64,
    notes: &mut Vec<String>,
) -> Result<Vec<PassageObs>> {
    let mut all = Vec::new();
    for path in recordings {
        let (rec, errors) = read_recording(path);
        for e in errors {
            notes.push(format!("{}: {e}", path.display()));
        }
        let trains = read_trains(path, &mut *notes);
        let got = passages::passages_of(
            &sm.site,
            &rec,
            bands,
            &|id| sm.receiver_of(id),
            &trains,
            &passages::IngestOptions {
                background,
                margin_db,
                record_s: 32.0,
                match_s: passages::TRAIN_MATCH_S,
                site_speed_m_s: sm.site.model()?.train.speed_m_s(),
            },
        );
        notes.extend(got.notes);
        all.extend(got.passages.into_iter().filter(|p| !p.obs.is_empty()));
    }
    Ok(all)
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
        let path = snapshot_files::write(&sm.site_dir, &snap)?;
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

/// The train log of a recording (`source::trains`), its problems appended to `notes`.
fn read_trains(path: &Path, notes: &mut Vec<String>) -> Vec<TrainLog> {
    let (log, problems) = crate::source::trains::read_trains(path);
    notes.extend(problems);
    log
}
