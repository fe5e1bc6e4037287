//! The `metrovib simulate` command line (clap arguments with their documented defaults) and
//! its conversion to [`SimulateOptions`]. Kept here so that `main.rs` only dispatches.

// The `///` comments of the clap arguments are the `--help` texts, written for a terminal
// (`<site>`, `[[sensors]]` as a user types them), so rustdoc's link and HTML checks do not
// apply to them.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

use super::{SimulateOptions, DEFAULT_QUANTUM_M_S2, DEFAULT_START_UTC};
use crate::model::sim::ambient::AmbientSpec;
use crate::model::sim::timetable::Tubes;
use anyhow::{anyhow, Result};
use std::path::PathBuf;

/// Arguments of `metrovib simulate`.
#[derive(Debug, Clone, clap::Args)]
#[command(after_help = "Examples:\n  \
    metrovib simulate --passages 12 --out recordings/tianjin-line3-synthetic.mcap --roughness-trend-db-per-passage 0.6 --roughness-trend-from 3\n  \
    metrovib simulate --passages 4 --band-hi 20 --receivers p36,x=20,x=50 --out out/test-synthetic.mcap --seed 7\n  \
    metrovib simulate --timetable timetable.txt --passages 6 --variant cfst --out out/cfst-synthetic.mcap")]
pub struct SimulateArgs {
    /// Site directory (sensors, model, transfer cache under <site>/transfer/).
    #[arg(long)]
    pub site: Option<PathBuf>,
    /// Number of train passages.
    #[arg(long, default_value_t = 10)]
    pub passages: usize,
    /// Output MCAP file; its name must contain "synthetic".
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of everything random (timetable jitter, speeds, irregularity, ambient).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Recording start, UTC.
    #[arg(long, default_value = DEFAULT_START_UTC)]
    pub start: String,
    /// Headway between passages, s.
    #[arg(long, default_value_t = 120.0)]
    pub headway: f64,
    /// Uniform jitter of each pass time, ± s.
    #[arg(long, default_value_t = 10.0)]
    pub headway_jitter: f64,
    /// Timetable file instead of --headway: one `offset_s[,tube]` per line (from the start).
    #[arg(long)]
    pub timetable: Option<PathBuf>,
    /// Tubes used: `both` (alternating 0, 1, …), `0` (near side) or `1`.
    #[arg(long, default_value = "both")]
    pub tube: String,
    /// Nominal train speed, m/s (default: the site's, 54 km/h = 15 m/s).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Relative standard deviation of the speed (Gaussian, truncated at ±2σ).
    #[arg(long, default_value_t = 0.05)]
    pub speed_scatter: f64,
    /// Track variant: ordinary (the measured section), cfst, sfst or another model.fst id.
    #[arg(long, default_value = "ordinary")]
    pub variant: String,
    /// Irregularity PSD trend, dB per passage (the track roughening).
    #[arg(long, default_value_t = 0.0)]
    pub roughness_trend_db_per_passage: f64,
    /// The trend starts after this passage (1-based; passages up to it are at 0 dB).
    #[arg(long, default_value_t = 1)]
    pub roughness_trend_from: usize,
    /// A roughness step, dB, for every passage after --roughness-trend-from.
    #[arg(long, default_value_t = 0.0)]
    pub roughness_step_db: f64,
    /// Ambient background band level at 10 Hz, dB re 1 µm/s² (the whole shape shifts).
    #[arg(long, default_value_t = 42.0)]
    pub ambient_db: f64,
    /// Sensor noise floor, m/s²/√Hz.
    #[arg(long, default_value_t = 5e-6)]
    pub sensor_noise: f64,
    /// No ambient background and no sensor noise (clean passages).
    #[arg(long)]
    pub no_ambient: bool,
    /// Receivers: site sensor ids and/or x=<metres> (a transfer-cache receiver), comma
    /// separated (default: the site's [[sensors]]).
    #[arg(long, value_delimiter = ',')]
    pub receivers: Option<Vec<String>>,
    /// Axes written for every receiver, comma separated (`z`, `x`; default: each sensor's
    /// configured axes, `z,x` for an `x=` receiver). `--axes z` halves the file.
    #[arg(long, value_delimiter = ',')]
    pub axes: Option<Vec<String>>,
    /// Lowest model band, Hz (default: the cache's).
    #[arg(long)]
    pub band_lo: Option<f64>,
    /// Highest model band, Hz (default: the cache's); lower is faster.
    #[arg(long)]
    pub band_hi: Option<f64>,
    /// Which transfer cache, LO-HI Hz (default: the narrowest present of 1-50 and 1-100 that
    /// covers --band-hi; the widest present without --band-hi).
    #[arg(long)]
    pub cache_band: Option<String>,
    /// Irregularity lines per 1/3-octave band.
    #[arg(long, default_value_t = 2)]
    pub lines_per_band: usize,
    /// Track solver of the passages: `reduced` (one β sweep per excitation line, ≈ 10×
    /// faster) or `full` (the reference; the recordings committed before 2026-12-24).
    #[arg(long, value_enum, default_value = "reduced")]
    pub solver: crate::app::solver_choice::SolverChoice,
    /// Quiet time before the first passage, s.
    #[arg(long, default_value_t = 40.0)]
    pub lead_in: f64,
    /// Time after the last pass time, s.
    #[arg(long, default_value_t = 40.0)]
    pub tail: f64,
    /// ADC step, m/s² (0: plain f32); default 2^-23.
    #[arg(long, default_value_t = DEFAULT_QUANTUM_M_S2)]
    pub quantum: f64,
    /// Raised-cosine taper at each end of a passage record, s.
    #[arg(long, default_value_t = 1.0)]
    pub taper: f64,
    /// No progress lines on stderr.
    #[arg(long)]
    pub no_progress: bool,
}

impl SimulateArgs {
    /// The options, plus the requested cache band.
    pub fn to_options(&self) -> Result<(SimulateOptions, Option<(f64, f64)>)> {
        let tubes = match self.tube.trim() {
            "both" => Tubes::Both,
            t => Tubes::Only(
                t.parse().map_err(|_| anyhow!("--tube: {t:?} is not `both`, `0` or `1`"))?,
            ),
        };
        let cache_band = match &self.cache_band {
            Some(s) => {
                let (a, b) = s
                    .split_once('-')
                    .and_then(|(a, b)| Some((a.trim().parse().ok()?, b.trim().parse().ok()?)))
                    .ok_or_else(|| anyhow!("--cache-band: {s:?} is not LO-HI in Hz, e.g. 1-50"))?;
                Some((a, b))
            }
            None => None,
        };
        let o = SimulateOptions {
            site: crate::app::site_path::resolve(self.site.clone())?,
            out: self.out.clone(),
            passages: self.passages,
            seed: self.seed,
            start_utc: self.start.clone(),
            headway_s: self.headway,
            headway_jitter_s: self.headway_jitter,
            timetable: self.timetable.clone(),
            tubes,
            speed_m_s: self.speed,
            speed_scatter: self.speed_scatter,
            variant: Some(self.variant.clone()),
            trend_db_per_passage: self.roughness_trend_db_per_passage,
            trend_from_passage: self.roughness_trend_from,
            step_db: self.roughness_step_db,
            ambient: (!self.no_ambient).then_some(AmbientSpec {
                level_10hz_db: self.ambient_db,
                sensor_noise_m_s2_rt_hz: self.sensor_noise,
            }),
            receivers: self.receivers.clone(),
            axes: self.axes.clone(),
            band_lo_hz: self.band_lo,
            band_hi_hz: self.band_hi,
            lines_per_band: self.lines_per_band,
            lead_in_s: self.lead_in,
            tail_s: self.tail,
            quantum_m_s2: (self.quantum > 0.0).then_some(self.quantum),
            taper_s: self.taper,
            progress: !self.no_progress,
            solver: self.solver,
        };
        Ok((o, cache_band))
    }
}
