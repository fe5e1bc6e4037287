//! `metrovib predict track` and `metrovib predict ground`: arguments, options and outputs
//! (summary, JSON document, HTML report).

use super::output::{stdout_write, write_file_noted};
use crate::app::predict::{self, PredictOptions};
use crate::app::predict_ground::calibrated::SnapshotChoice;
use crate::app::predict_ground::pile_scenarios::{BarrierSettings, Scenario};
use crate::app::predict_ground::{self, GroundPredictOptions};
use crate::app::site_path;
use crate::model::chain::pile_transmission::BeyondCone;
use crate::model::chain::TableSpec;
use crate::model::passage::{PassageOptions, TrackVariant};
use crate::report::summary::{predict_ground_summary, predict_track_summary};
use anyhow::Result;
use clap::ValueEnum;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct TrackArgs {
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// ordinary, cfst or sfst (the three are always computed for the insertion loss; this
    /// one is shown in detail).
    #[arg(long, value_enum, default_value = "cfst")]
    pub track: TrackArg,
    /// Train speed, m/s (default: the site's, 54 km/h).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Excitation lines per 1/3-octave band (cost grows linearly).
    #[arg(long, default_value_t = 1)]
    pub lines_per_band: usize,
    /// Lowest band, nominal Hz.
    #[arg(long, default_value_t = 1.0)]
    pub band_lo: f64,
    /// Highest band, nominal Hz.
    #[arg(long, default_value_t = 100.0)]
    pub band_hi: f64,
    /// Half length of the support window around the receiver, m.
    #[arg(long, default_value_t = 50.0)]
    pub window_half_length: f64,
    /// Frequencies (Hz) of the reported point and moving receptances.
    #[arg(long, value_delimiter = ',', default_value = "10,31.5,63")]
    pub receptance_freqs: Vec<f64>,
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[arg(long)]
    pub report: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct GroundArgs {
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// Comma-separated: ordinary, cfst, sfst, each optionally with +piles (local-resonance
    /// row piles of the site's [model.piles]) or +hollow-piles (hollow pipe piles).
    #[arg(long, value_delimiter = ',', default_value = "ordinary,cfst,sfst", value_parser = parse_scenario)]
    pub scenarios: Vec<crate::app::predict_ground::pile_scenarios::Scenario>,
    /// Receiver lateral distance from the line centreline, m (a table receiver).
    #[arg(long, default_value_t = 36.0)]
    pub receiver: f64,
    /// Tube the train runs in: 0 = near side (towards the receivers), 1 = far side.
    #[arg(long, default_value_t = 0)]
    pub tube: usize,
    /// Train speed, m/s (default: the site's).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Excitation lines per 1/3-octave band.
    #[arg(long, default_value_t = 2)]
    pub lines_per_band: usize,
    /// Track solver of the passages: `reduced` (one β sweep per excitation line, ≈ 10×
    /// faster, band levels within 0.03 dB of the reference) or `full` (the reference).
    #[arg(long, value_enum, default_value = "reduced")]
    pub solver: crate::app::solver_choice::SolverChoice,
    /// Band range of the passage and of the transfer table, nominal Hz.
    #[arg(long, default_value_t = 1.0)]
    pub band_lo: f64,
    #[arg(long, default_value_t = 100.0)]
    pub band_hi: f64,
    /// Transfer table: solve frequencies per band, mesh factor.
    #[arg(long, default_value_t = 2)]
    pub n_omega: usize,
    #[arg(long, default_value_t = crate::model::ground::CONVERGED_MESH_FACTOR)]
    pub mesh_factor: f64,
    /// Transfer table band range, when it differs from the passage's (e.g. a 1–100 Hz
    /// table serving a 1–50 Hz passage).
    #[arg(long)]
    pub table_band_hi: Option<f64>,
    /// Build the transfer table if it is missing or stale (otherwise refuse).
    #[arg(long)]
    pub build: bool,
    /// Pile scenarios: frequencies per solve-frequency sub-band of the barrier's |T|² mean.
    #[arg(long, default_value_t = 6)]
    pub barrier_sub_frequencies: usize,
    /// Pile scenarios: what waves beyond the tabulated angles (sin θ > 0.95) get.
    #[arg(long, value_enum, default_value = "clamp")]
    pub barrier_beyond_cone: BeyondArg,
    /// Pile scenarios: hysteretic loss factor of the 2D barrier model (default: 2ζ of the
    /// lattice's matrix soil layer).
    #[arg(long)]
    pub barrier_loss_factor: Option<f64>,
    /// Pile scenarios: let the Rayleigh-wave energy below the pile tips pass unattenuated
    /// (otherwise it is only reported).
    #[arg(long)]
    pub barrier_depth_leak: bool,
    /// Pile scenarios: skip the band diagrams of the report.
    #[arg(long)]
    pub no_band_diagram: bool,
    /// Use a calibration snapshot's θ: `latest` (the newest under <site>/snapshots/) or a
    /// snapshot file.
    #[arg(long)]
    pub snapshot: Option<String>,
    #[arg(long)]
    pub json: Option<PathBuf>,
    #[arg(long)]
    pub report: Option<PathBuf>,
}

/// The track shown in detail.
#[derive(Clone, Copy, ValueEnum)]
pub enum TrackArg {
    Ordinary,
    Cfst,
    Sfst,
}

impl From<TrackArg> for TrackVariant {
    fn from(t: TrackArg) -> TrackVariant {
        match t {
            TrackArg::Ordinary => TrackVariant::Ordinary,
            TrackArg::Cfst => TrackVariant::Fst("cfst"),
            TrackArg::Sfst => TrackVariant::Fst("sfst"),
        }
    }
}

/// What waves beyond the barrier's tabulated angles get.
#[derive(Clone, Copy, ValueEnum)]
pub enum BeyondArg {
    Clamp,
    Transparent,
}

impl From<BeyondArg> for BeyondCone {
    fn from(b: BeyondArg) -> BeyondCone {
        match b {
            BeyondArg::Clamp => BeyondCone::Clamp,
            BeyondArg::Transparent => BeyondCone::Transparent,
        }
    }
}

fn parse_scenario(s: &str) -> Result<Scenario, String> {
    Scenario::parse(s).map_err(|e| e.to_string())
}

pub fn run_track(a: TrackArgs) -> Result<()> {
    let passage = PassageOptions {
        speed_m_s: a.speed,
        band_lo_hz: a.band_lo,
        band_hi_hz: a.band_hi,
        lines_per_band: a.lines_per_band,
        window_half_length_m: a.window_half_length,
        ..PassageOptions::default()
    };
    let (doc, html) = predict::run(&PredictOptions {
        site: site_path::resolve(a.site)?,
        track: a.track.into(),
        passage,
        receptance_freqs_hz: a.receptance_freqs,
    })?;
    stdout_write(&predict_track_summary(&doc))?;
    if let Some(p) = a.json {
        write_file_noted(&p, &serde_json::to_string_pretty(&doc)?)?;
    }
    if let Some(p) = a.report {
        write_file_noted(&p, &html)?;
    }
    Ok(())
}

pub fn run_ground(a: GroundArgs) -> Result<()> {
    let mut spec = TableSpec::new(a.band_lo, a.table_band_hi.unwrap_or(a.band_hi));
    spec.n_omega = a.n_omega;
    spec.mesh_factor = a.mesh_factor;
    let opts = GroundPredictOptions {
        site: site_path::resolve(a.site)?,
        scenarios: a.scenarios,
        receiver_x_m: a.receiver,
        tube: a.tube,
        passage: PassageOptions {
            speed_m_s: a.speed,
            band_lo_hz: a.band_lo,
            band_hi_hz: a.band_hi,
            lines_per_band: a.lines_per_band,
            solver: a.solver.solver(),
            ..PassageOptions::default()
        },
        spec,
        build: a.build,
        barrier: BarrierSettings {
            sub_frequencies: a.barrier_sub_frequencies,
            beyond_cone: a.barrier_beyond_cone.into(),
            loss_factor: a.barrier_loss_factor,
            depth_leak: a.barrier_depth_leak,
            band_diagram: !a.no_band_diagram,
        },
        snapshot: a.snapshot.as_deref().map(SnapshotChoice::parse),
    };
    let (doc, html) = predict_ground::run(&opts)?;
    stdout_write(&predict_ground_summary(&doc))?;
    if let Some(p) = a.json {
        write_file_noted(&p, &serde_json::to_string_pretty(&doc)?)?;
    }
    if let Some(p) = a.report {
        write_file_noted(&p, &html)?;
    }
    Ok(())
}
