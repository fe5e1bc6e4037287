//! The documents of the recording analyses: `metrovib.analyze/1` and `metrovib.replay/1`
//! (the replay's event document is also the daemon's stored event document).
//!
//! These types are a compatibility promise to scripts (README "JSON schemas"), so they are their
//! own types, separate from the internal `dsp`/`criteria` structs, and converted from them in
//! `monitor`. Adding a field is a minor change; renaming or removing one bumps the schema version.
//! Units are in the field names or documented here; levels carry their reference in the name.

use serde::Serialize;

/// Schema id of the `metrovib analyze --json` document.
pub const ANALYZE_SCHEMA: &str = "metrovib.analyze/1";
/// Schema id of the `metrovib replay --json` document.
pub const REPLAY_SCHEMA: &str = "metrovib.replay/1";

/// One 1/3-octave band of one axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandRow {
    /// Nominal label frequency, Hz (e.g. 3.15); for display only.
    pub nominal_hz: f64,
    /// Exact mid-band frequency 10^(n/10), Hz.
    pub center_hz: f64,
    pub lower_hz: f64,
    pub upper_hz: f64,
    /// RMS acceleration in the band, m/s².
    pub accel_rms: f64,
    /// 20·lg(accel_rms / 1e-6 m/s²), dB.
    pub accel_db: f64,
    /// RMS velocity in the band, m/s.
    pub velocity_rms: f64,
    /// 20·lg(velocity_rms / 1e-9 m/s), dB (ISO 1683:2015).
    pub velocity_db: f64,
    /// Whether the method resolves this band at the window used.
    pub resolved: bool,
    /// `fft` or `filter_bank`.
    pub method: String,
}

/// Whole-window single numbers of one axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Overall {
    /// RMS acceleration over the window (mean removed), m/s².
    pub accel_rms: f64,
    /// Peak |acceleration| (mean removed), m/s².
    pub peak: f64,
    pub crest_factor: f64,
    /// 20·lg(accel_rms / 1e-6 m/s²), dB.
    pub val_db: f64,
    /// Maximum 1 s VLz over the window, dB re 1e-6 m/s², with the weighting named below.
    pub vlz_db: Option<f64>,
    /// `iso2631_1985` (GB 10071) or `wk_1997`.
    pub vlz_weighting: String,
    /// Wk-weighted RMS acceleration (ISO 2631-1:1997), m/s².
    pub aw_wk: f64,
    /// Maximum transient vibration value: max of the 1 s exponential running RMS of the
    /// Wk-weighted signal, m/s².
    pub mtvv: f64,
    /// Vibration dose value of the Wk-weighted signal, m/s^1.75.
    pub vdv: f64,
}

/// Analysis settings as used (echoed into every document).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisEcho {
    /// `fft`, `filter_bank` or `hybrid`.
    pub method: String,
    /// Welch segment length, s.
    pub window_s: f64,
    pub overlap: f64,
    pub band_lo_hz: f64,
    pub band_hi_hz: f64,
    pub vlz_weighting: String,
}

/// Data-quality findings of one channel, as reported by `source`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QualityIssue {
    /// `gap`, `overlap`, `non_finite`, `clipping`, `clock_unsynced`, `irregular_sampling`, …
    pub kind: String,
    /// Offset of the issue from the start of the record, s.
    pub at_s: f64,
    pub detail: String,
}

/// `metrovib analyze` per channel and axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisAnalysis {
    pub axis: String,
    pub sample_rate_hz: f64,
    pub duration_s: f64,
    pub n_samples: u64,
    pub bands: Vec<BandRow>,
    pub overall: Overall,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelAnalysis {
    pub topic: String,
    pub sensor_id: String,
    pub schema: String,
    pub axes: Vec<AxisAnalysis>,
    pub quality: Vec<QualityIssue>,
    /// Seconds of data excluded from analysis (gaps, non-finite samples, clipping).
    pub excluded_s: f64,
}

/// The `metrovib.analyze/1` document.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalyzeDoc {
    pub schema: &'static str,
    pub metrovib_version: &'static str,
    pub file: String,
    pub analysis: AnalysisEcho,
    pub channels: Vec<ChannelAnalysis>,
    /// Reader errors (truncation, unsupported schemas, …): the analysis covers what was readable.
    pub errors: Vec<String>,
}

/// The margin of one band against one criterion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandMargin {
    pub nominal_hz: f64,
    /// Measured level in the criterion's quantity and reference (see `Assessment::unit`).
    pub level: f64,
    pub limit: f64,
    /// limit − level, dB: positive means below the limit.
    pub margin_db: f64,
    pub resolved: bool,
}

/// One criterion applied to one event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Assessment {
    pub criterion_id: String,
    pub title: String,
    /// `pass`, `warning` (within the warning margin of the limit) or `fail`.
    pub status: String,
    /// Unit/reference of `level`/`limit`, e.g. `µm/s` or `dB re 1e-6 m/s²`.
    pub unit: String,
    /// The smallest margin over the covered bands (or of the single number), dB.
    pub worst_margin_db: Option<f64>,
    /// Nominal Hz of the worst band (None for single-number criteria).
    pub worst_band_hz: Option<f64>,
    pub warning_margin_db: f64,
    /// Per-band margins (empty for single-number criteria).
    pub bands: Vec<BandMargin>,
    /// Why the criterion could not be fully assessed, if so.
    pub note: Option<String>,
}

/// One detected pass-by (or odd event) of one sensor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventDoc {
    /// 1-based number within the sensor.
    pub id: u32,
    /// `normal`, `too_short`, `too_long`, `truncated`.
    pub class: String,
    pub start_utc: String,
    /// Window start/end from the start of the record, s (pre-/post-roll included).
    pub start_s: f64,
    pub end_s: f64,
    pub duration_s: f64,
    /// Trigger and release from the start of the record, s.
    pub trigger_s: f64,
    pub release_s: f64,
    /// Detector level maximum and background, dB re 1e-6 m/s².
    pub max_level_db: f64,
    pub background_db: f64,
    pub overall: Overall,
    pub bands: Vec<BandRow>,
    /// JGJ/T 170-2009 VLmax, dB re 1e-6 m/s².
    pub jgj_vlmax_db: Option<f64>,
    /// Max 1 s RMS velocity level over 1–80 Hz bands, VdB re 1 µin/s (FTA event metric).
    pub vdb_max: Option<f64>,
    /// The strictest VC curve met in every 1–80 Hz band, e.g. `VC-C`.
    pub vc_class: Option<String>,
    pub assessments: Vec<Assessment>,
}

/// Replay results of one sensor (one channel, the analysed axis).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensorReplay {
    pub sensor_id: String,
    /// Which site profile supplied the criteria and scale: `configured sensor <id>` or
    /// `default profile` (the topic matches no configured sensor).
    pub profile: String,
    pub topic: String,
    pub axis: String,
    pub sample_rate_hz: f64,
    pub duration_s: f64,
    pub overall: Option<Overall>,
    pub quality: Vec<QualityIssue>,
    pub excluded_s: f64,
    pub events: Vec<EventDoc>,
}

/// Detection settings as used (levels in dB of the running RMS): the document's own copy of the
/// site's validated settings, so that a change to the configuration types is not a change to
/// the schema.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DetectionEcho {
    /// Onset threshold above the background level, dB.
    pub threshold_db: f64,
    /// The event ends below threshold − hysteresis, dB.
    pub hysteresis_db: f64,
    /// Background-tracker time constant, s.
    pub background_tau_s: f64,
    /// Running-level detector time constant, s.
    pub level_tau_s: f64,
    /// Shortest accepted event, s.
    pub min_duration_s: f64,
    /// Longest accepted event, s.
    pub max_duration_s: f64,
    /// Context kept before the onset, s.
    pub pre_roll_s: f64,
    /// Context kept after the end, s.
    pub post_roll_s: f64,
}

/// The `metrovib.replay/1` document.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayDoc {
    pub schema: &'static str,
    pub metrovib_version: &'static str,
    pub file: String,
    /// The recording says it was written by a simulator (a channel's metadata has
    /// `synthetic = true`, as `metrovib simulate` writes): its events are model output, not
    /// measurements, and every output says so.
    pub synthetic: bool,
    pub start_utc: String,
    pub duration_s: f64,
    pub site_id: String,
    pub site_name: String,
    pub analysis: AnalysisEcho,
    pub detection: DetectionEcho,
    pub sensors: Vec<SensorReplay>,
    pub errors: Vec<String>,
}
