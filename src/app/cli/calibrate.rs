//! `metrovib calibrate` (the batch fit) and `metrovib calibrate history`: arguments, options
//! and outputs (summary, JSON document, HTML report, history table and plot).

use super::output::{stdout_write, write_file_noted};
use crate::app::calibrate::{self as cal, CalibrateOptions};
use crate::app::calibration_model::{load_transfer, snapshot_files, RoughnessChoice};
use crate::app::site_path;
use crate::config::Site;
use crate::report::summary::calibrate_summary;
use anyhow::Result;
use clap::ValueEnum;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct CalibrateArgs {
    #[command(subcommand)]
    pub history: Option<CalibrateSub>,
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// MCAP recordings with pass-bys (and, optionally, a `/vib/<site>/trains` log).
    pub recordings: Vec<PathBuf>,
    /// Track variant the site runs on: ordinary, cfst, sfst.
    #[arg(long, default_value = "cfst")]
    pub variant: String,
    /// Irregularity correction: per wavelength band, or level + short-wave slope.
    #[arg(long, value_enum, default_value = "bands")]
    pub roughness: RoughnessArg,
    /// With --roughness bands: wavelength nodes per octave (3: one-third-octave bands; 1:
    /// octave bands, for fewer passages).
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=6))]
    pub nodes_per_octave: u32,
    /// Keep the soil loss factor at its nominal value.
    #[arg(long)]
    pub fixed_soil: bool,
    /// Keep the FST spring damping at its nominal value.
    #[arg(long)]
    pub fixed_fst: bool,
    /// Also estimate the fastener damping.
    #[arg(long)]
    pub free_fastener: bool,
    /// Initial per-band scatter, dB (re-estimated from the residuals).
    #[arg(long, default_value_t = 3.0)]
    pub sigma: f64,
    /// Per-passage offset prior σ, dB.
    #[arg(long, default_value_t = 1.5)]
    pub sigma_offset: f64,
    /// How the background before each pass-by enters: `model` (added to the prediction; every
    /// resolved band is used) or `subtract` (bands --margin above it, background-subtracted;
    /// biased high near the background).
    #[arg(long, value_enum, default_value = "model")]
    pub background: crate::monitor::calibration_passages::BackgroundMode,
    /// With --background subtract: a band is used when this far above the background, dB.
    #[arg(long, default_value_t = 6.0)]
    pub margin: f64,
    #[arg(long)]
    pub band_lo: Option<f64>,
    #[arg(long)]
    pub band_hi: Option<f64>,
    /// Do not write a snapshot.
    #[arg(long)]
    pub no_snapshot: bool,
    /// Irregularity realisations averaged in the forward tables (their cost grows with it; a
    /// table cached under the site's calibration-cache/ is reused).
    #[arg(long, default_value_t = crate::app::calibration_model::tables::DEFAULT_ENSEMBLE_SEEDS)]
    pub ensemble_seeds: usize,
    /// Excitation lines per 1/3-octave band of the forward tables' passages (1: the historical
    /// tables; match the recordings' `simulate --lines-per-band` to average over the band the
    /// same way).
    #[arg(long, default_value_t = 1)]
    pub table_lines_per_band: usize,
    /// Fail (naming the file) instead of building forward tables that are not cached.
    #[arg(long)]
    pub cached_tables_only: bool,
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[arg(long)]
    pub report: Option<PathBuf>,
}

#[derive(clap::Subcommand)]
pub enum CalibrateSub {
    /// Print the parameter history of the site's snapshots; optionally plot it.
    History {
        #[arg(long)]
        site: PathBuf,
        /// Write the SVG plot here.
        #[arg(long)]
        svg: Option<PathBuf>,
    },
}

/// How the irregularity correction is parametrised.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RoughnessArg {
    Bands,
    Parametric,
}

pub fn run(a: CalibrateArgs) -> Result<()> {
    match a.history {
        Some(CalibrateSub::History { site, svg }) => {
            let site = Site::load(&site)?;
            let (table, plot) = snapshot_files::history(&site.dir)?;
            stdout_write(&table)?;
            if let Some(p) = svg {
                write_file_noted(&p, &plot)?;
            }
            Ok(())
        }
        None => {
            if a.recordings.is_empty() {
                anyhow::bail!("calibrate: give one or more recordings (or `calibrate history`)");
            }
            let site_dir = site_path::resolve(a.site)?;
            let site = Site::load(&site_dir)?;
            let transfer = load_transfer(&site)?;
            let o = CalibrateOptions {
                site: site_dir,
                recordings: a.recordings,
                variant: a.variant,
                roughness: match a.roughness {
                    RoughnessArg::Parametric => RoughnessChoice::Parametric,
                    RoughnessArg::Bands => {
                        RoughnessChoice::Bands { per_octave: a.nodes_per_octave }
                    }
                },
                free_eta: !a.fixed_soil,
                free_fst: !a.fixed_fst,
                free_fastener: a.free_fastener,
                sigma_db: a.sigma,
                sigma_offset_db: a.sigma_offset,
                background: a.background,
                margin_db: a.margin,
                band_lo_hz: a.band_lo,
                band_hi_hz: a.band_hi,
                write_snapshot: !a.no_snapshot,
                progress: true,
                ensemble_seeds: a.ensemble_seeds,
                table_lines_per_band: a.table_lines_per_band,
                cached_tables_only: a.cached_tables_only,
            };
            let out = cal::run(&o, site, transfer)?;
            stdout_write(&calibrate_summary(&out.doc))?;
            if let Some(p) = a.json {
                write_file_noted(&p, &serde_json::to_string_pretty(&out.doc)?)?;
            }
            if let Some(p) = a.report {
                write_file_noted(&p, &cal::render_report(&out)?)?;
            }
            Ok(())
        }
    }
}
