//! The `metrovib.predict-track/1` document of `metrovib predict track`: the train–floating-slab
//! track model's receptances, wheel–rail forces, support-force band levels and time history,
//! and the insertion loss of the floating slabs against ordinary track.

use serde::Serialize;

/// Schema id of the `metrovib predict track --json` document.
pub const PREDICT_TRACK_SCHEMA: &str = "metrovib.predict-track/1";

#[derive(Debug, Clone, Serialize)]
pub struct ReceptanceEntry {
    pub freq_hz: f64,
    /// `point` (stationary, over the fastener nearest mid-slab) or `moving` (time-averaged, at
    /// the load, train speed).
    pub kind: &'static str,
    pub offset_m: f64,
    /// m/N.
    pub re: f64,
    pub im: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct WheelForceLine {
    pub freq_hz: f64,
    /// Irregularity amplitude of the line at wheel 1, m.
    pub roughness_m: f64,
    /// |F| of wheel 1, N (amplitude of the +ω_F line; the physical amplitude is twice it).
    pub force_n: f64,
    /// RMS over the 48 wheels of |F|, N.
    pub force_rms_wheels_n: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct BandLevel {
    pub nominal_hz: f64,
    pub level_db: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct InsertionLoss {
    pub nominal_hz: f64,
    /// Total-support-force level of ordinary track minus the variant's, dB (positive = the
    /// variant transmits less).
    pub cfst_db: f64,
    pub sfst_db: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct TimeHistory {
    /// Support position along the track, m (receiver at 0), and side.
    pub y_m: f64,
    pub side: String,
    pub dt_s: f64,
    /// Force, N (static + dynamic).
    pub force_n: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct VariantSummary {
    pub track: &'static str,
    pub natural_frequency_hz: Option<f64>,
    /// Per-support mean band levels, dB re 1 N.
    pub support_force_bands: Vec<BandLevel>,
    /// Band levels of the total force on the base in the window, dB re 1 N.
    pub total_force_bands: Vec<BandLevel>,
}

#[derive(Debug, Clone, Serialize)]
pub struct PredictTrackDoc {
    pub schema: &'static str,
    pub metrovib_version: &'static str,
    pub site_id: String,
    pub track: &'static str,
    pub speed_m_s: f64,
    pub critical_speed_m_s: f64,
    pub natural_frequency_hz: Option<f64>,
    pub lines_per_band: usize,
    pub window_half_length_m: f64,
    pub receptance: Vec<ReceptanceEntry>,
    pub wheel_forces: Vec<WheelForceLine>,
    pub support_force_bands: Vec<BandLevel>,
    pub total_force_bands: Vec<BandLevel>,
    pub insertion_loss_bands: Vec<InsertionLoss>,
    pub variants: Vec<VariantSummary>,
    /// The support nearest the receiver (one per rail side would double; the left one).
    pub time_history: Option<TimeHistory>,
}
