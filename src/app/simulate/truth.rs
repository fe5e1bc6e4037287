//! The simulator's ground truth, as written into every simulated recording: an MCAP Metadata
//! record named [`TRUTH_METADATA_NAME`] whose map holds `schema` = [`TRUTH_SCHEMA`],
//! `synthetic` = `true` and `json` = this document (serde JSON), so calibration tests can check
//! what they recover against what was simulated. Also the `/vib/<site>/trains` message (what an
//! operator's ATS/signalling log provides).

use crate::model::sim::ambient::AmbientSpec;
use crate::model::sim::timetable::{Direction, RoughnessTrend, Schedule, Tubes};
use crate::source::mcap_read::read_metadata_records;
use crate::units::TimestampNs;
use anyhow::{anyhow, Context, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Name of the MCAP Metadata record.
pub const TRUTH_METADATA_NAME: &str = "metrovib.truth";
/// Schema id of the JSON document in it.
pub const TRUTH_SCHEMA: &str = "metrovib.sim_truth/1";
/// Schema name of the trains channel.
pub const TRAINS_SCHEMA_NAME: &str = "metrovib.train_passage";
/// JSON Schema of one trains message.
pub const TRAINS_JSON_SCHEMA: &str = r#"{"type":"object","title":"metrovib.train_passage","properties":{"time_ns":{"type":"integer","description":"pass time of the train midpoint at the measured section, ns since the Unix epoch"},"tube":{"type":"integer"},"direction":{"type":"string","enum":["up","down"]},"speed_m_s":{"type":"number"},"train":{"type":"string"},"synthetic":{"type":"boolean"}},"required":["time_ns","tube","direction","speed_m_s","train"]}"#;

/// The whole truth document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimTruth {
    pub schema: String,
    /// Always true: this recording is simulated, not measured.
    pub synthetic: bool,
    pub generator: String,
    pub metrovib_version: String,
    pub site: String,
    pub settings: SimSettings,
    pub model: ModelTruth,
    pub receivers: Vec<ReceiverTruth>,
    pub passages: Vec<PassageTruth>,
}

/// The simulator's settings (every CLI option, resolved).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimSettings {
    pub passages: usize,
    pub seed: u64,
    pub start_ns: TimestampNs,
    pub start_utc: String,
    pub lead_in_s: f64,
    pub tail_s: f64,
    pub schedule: Schedule,
    pub tubes: Tubes,
    pub nominal_speed_m_s: f64,
    /// Relative standard deviation (truncated at ±2σ).
    pub speed_scatter: f64,
    pub variant: String,
    pub roughness_trend: RoughnessTrend,
    /// None: no ambient background (a clean recording).
    pub ambient: Option<AmbientSpec>,
    pub band_lo_hz: f64,
    pub band_hi_hz: f64,
    pub lines_per_band: usize,
    /// ADC step the samples are rounded to, m/s² (None: plain f32).
    pub quantum_m_s2: Option<f64>,
    /// Raised-cosine taper at each end of a passage record, s.
    pub taper_s: f64,
    /// Track solver of the passages: "reduced" or "full" (`app::solver_choice`). Records
    /// written before the field existed were made with the full solver, hence the default.
    #[serde(default = "full_solver")]
    pub solver: String,
}

fn full_solver() -> String {
    "full".to_string()
}

/// The model parameters the passages were computed with (what calibration tries to recover).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelTruth {
    pub soil_layers: Vec<SoilTruth>,
    pub fastener_damping_n_s_m: f64,
    pub rail_loss_factor: f64,
    pub fst: Vec<FstTruth>,
    pub irregularity_spectrum: String,
    pub fra_class: u32,
    /// The site's FRA k; passage i used k·10^(offset_i/10).
    pub fra_k_site: f64,
    pub transfer_cache_input_hash: String,
    pub transfer_cache_band_range_hz: [f64; 2],
    /// Length of one model record, s.
    pub record_s: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SoilTruth {
    pub name: String,
    pub damping_ratio: f64,
    /// Hysteretic loss factor η = 2ζ (the ground model's default damping).
    pub loss_factor: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FstTruth {
    pub id: String,
    pub isolator_damping_n_s_m: f64,
    pub slab_loss_factor: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReceiverTruth {
    /// Sensor name (the site's `[[sensors]]` id, or `x<metres>` for a cache receiver).
    pub sensor: String,
    pub topic: String,
    /// Lateral distance from the line centreline, m.
    pub x_m: f64,
    pub sample_rate_hz: f64,
    /// Axes written: `z` vertical (up +), `x` lateral (towards the receivers +).
    pub axes: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PassageTruth {
    /// 1-based.
    pub index: usize,
    pub train: String,
    /// Pass time of the train midpoint at the section y = 0.
    pub time_ns: TimestampNs,
    pub time_utc: String,
    /// Start of the model record on the recording's time axis.
    pub record_start_ns: TimestampNs,
    pub tube: usize,
    pub direction: Direction,
    pub speed_m_s: f64,
    /// Irregularity realisation seed (`PassageOptions::seed`).
    pub seed: u64,
    pub variant: String,
    /// Irregularity PSD offset from the trend, dB.
    pub roughness_offset_db: f64,
    /// The FRA k used (site k × 10^(offset/10)).
    pub fra_k: f64,
}

/// One `/vib/<site>/trains` message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainMessage {
    pub time_ns: i64,
    pub tube: usize,
    pub direction: Direction,
    pub speed_m_s: f64,
    pub train: String,
    pub synthetic: bool,
}

impl SimTruth {
    /// The Metadata record's map.
    pub fn to_metadata(&self) -> Result<BTreeMap<String, String>> {
        let mut m = BTreeMap::new();
        m.insert("schema".to_string(), TRUTH_SCHEMA.to_string());
        m.insert("synthetic".to_string(), "true".to_string());
        m.insert("json".to_string(), serde_json::to_string(self)?);
        Ok(m)
    }
}

/// The truth of a simulated recording in memory (`name` for errors).
pub fn read_truth_bytes(bytes: &[u8], name: &str) -> Result<SimTruth> {
    let recs = read_metadata_records(bytes, name)?;
    let rec = recs.iter().find(|r| r.name == TRUTH_METADATA_NAME).ok_or_else(|| {
        anyhow!("{name}: no {TRUTH_METADATA_NAME:?} metadata record (not a simulated recording?)")
    })?;
    let json = rec.metadata.get("json").ok_or_else(|| {
        anyhow!("{name}: metadata record {TRUTH_METADATA_NAME:?} has no `json` key")
    })?;
    let truth: SimTruth = serde_json::from_str(json)
        .with_context(|| format!("{name}: parsing the {TRUTH_SCHEMA} document"))?;
    if truth.schema != TRUTH_SCHEMA {
        return Err(anyhow!("{name}: truth schema {:?}, expected {TRUTH_SCHEMA:?}", truth.schema));
    }
    Ok(truth)
}

/// The truth of a simulated recording file.
pub fn read_truth(path: &Path) -> Result<SimTruth> {
    let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
    read_truth_bytes(&bytes, &path.display().to_string())
}
