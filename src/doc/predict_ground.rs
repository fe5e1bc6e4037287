//! The `metrovib.predict-ground/1` document: the full-chain prediction of `metrovib predict
//! ground` (per scenario: band levels, RMS/peak acceleration, VC class and the acceleration
//! history at the receiver; insertion losses; the row-pile barriers; the calibration snapshot
//! used). Built by `app::predict_ground`, rendered by `report::ground`.

use serde::Serialize;

/// Schema id of the `metrovib predict ground --json` document.
pub const PREDICT_GROUND_SCHEMA: &str = "metrovib.predict-ground/1";

#[derive(Debug, Clone, Serialize)]
pub struct GroundBand {
    pub nominal_hz: f64,
    /// Vertical acceleration level, dB re 1e-6 m/s² (record mean square).
    pub accel_db: f64,
    /// Vertical velocity RMS in the band, m/s.
    pub velocity_rms: f64,
    /// Total support-force level, dB re 1 N.
    pub total_force_db: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct GroundScenario {
    pub name: String,
    /// The track, and the barrier (`local-resonance`, `hollow-pipe`) if any.
    pub track: &'static str,
    pub piles: Option<&'static str>,
    pub natural_frequency_hz: Option<f64>,
    pub speed_m_s: f64,
    pub receiver_x_m: f64,
    pub tube: usize,
    /// Over the record, m/s².
    pub rms_accel: f64,
    pub peak_accel: f64,
    /// Lateral acceleration RMS, m/s².
    pub rms_accel_x: f64,
    /// Strictest VC class met in the 1–80 Hz bands (None: even VC-A exceeded).
    pub vc_class: Option<String>,
    pub bands: Vec<GroundBand>,
    pub dt_s: f64,
    /// Vertical acceleration history over the record, m/s².
    pub accel_history: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct IlBand {
    pub nominal_hz: f64,
    /// Receiver level of ordinary track minus the scenario's, dB (positive = quieter).
    pub receiver_db: f64,
    /// The same for the total support force (the source insertion loss), dB.
    pub source_db: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct InsertionLossDoc {
    pub scenario: String,
    /// What it is measured against: `ordinary`, or for a pile scenario its track alone (then
    /// `source_db` is 0: the barrier is on the path).
    pub reference: String,
    pub bands: Vec<IlBand>,
}

#[derive(Debug, Clone, Serialize)]
pub struct TableInfo {
    pub file: String,
    pub input_hash: String,
    pub band_lo_hz: f64,
    pub band_hi_hz: f64,
    pub n_omega: usize,
    pub mesh_factor: f64,
    pub pairs: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct PredictGroundDoc {
    pub schema: &'static str,
    pub metrovib_version: &'static str,
    pub site_id: String,
    pub receiver_x_m: f64,
    pub tube: usize,
    pub lines_per_band: usize,
    /// Track solver of the passages: "reduced" (one β sweep per line) or "full" (the reference).
    pub solver: &'static str,
    pub window_half_length_m: f64,
    /// "record mean square over T = 1/Δf": the averaging time of band levels and RMS.
    pub record_s: f64,
    pub table: TableInfo,
    pub scenarios: Vec<GroundScenario>,
    /// Against ordinary track (when it is one of the scenarios), then each pile scenario
    /// against its track without piles (when that is one of the scenarios).
    pub insertion_loss: Vec<InsertionLossDoc>,
    /// The barriers of the pile scenarios (one per pile kind).
    pub barriers: Vec<BarrierDoc>,
    /// What the reader must know (e.g. a receiver in front of the barrier).
    pub notes: Vec<String>,
    /// The calibration snapshot used (None: the site's nominal model).
    pub snapshot: Option<SnapshotDoc>,
}

#[derive(Debug, Clone, Serialize)]
pub struct BarrierGap {
    pub polarisation: &'static str,
    pub lower_hz: f64,
    pub upper_hz: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct BarrierBand {
    pub nominal_hz: f64,
    /// Out-of-plane IL of the 2D rows at normal incidence, band energy mean, dB.
    pub il_2d_db: f64,
    /// Rayleigh-wave energy fraction below the pile tips (homogeneous half-space of the
    /// lattice's matrix layer).
    pub fraction_below_tips: f64,
    /// The IL when that fraction passes under the piles unattenuated, dB.
    pub il_with_leak_db: f64,
}

/// The `barriers[]` entry of the document.
#[derive(Debug, Clone, Serialize)]
pub struct BarrierDoc {
    pub pile: &'static str,
    pub rows: usize,
    pub lattice_constant_m: f64,
    pub first_row_x_m: f64,
    /// The strip the rows occupy, [front, back], m from the line centreline.
    pub strip_m: [f64; 2],
    pub pile_length_m: f64,
    pub matrix_layer: usize,
    pub matrix_vs_m_s: f64,
    pub loss_factor: f64,
    pub sin_theta: Vec<f64>,
    pub sub_frequencies: usize,
    pub beyond_cone: &'static str,
    pub depth_leak_applied: bool,
    /// Band gaps of the unit cell (empty when the diagram was not computed).
    pub gaps: Vec<BarrierGap>,
    pub bands: Vec<BarrierBand>,
}

impl BarrierDoc {
    /// The gaps as text, e.g. `out-of-plane 7.31–9.01 Hz, in-plane 20.00–24.33 Hz`.
    pub fn gaps_text(&self) -> String {
        if self.gaps.is_empty() {
            return "none computed".into();
        }
        let v: Vec<String> = self
            .gaps
            .iter()
            .map(|g| format!("{} {:.2}–{:.2} Hz", g.polarisation, g.lower_hz, g.upper_hz))
            .collect();
        v.join(", ")
    }
}

/// The `snapshot` section of the document: which snapshot, and what was applied.
#[derive(Debug, Clone, Serialize)]
pub struct SnapshotDoc {
    pub file: String,
    pub created_utc: String,
    pub estimator: String,
    pub variant: Option<String>,
    pub inputs_hash: String,
    pub misfit_db: f64,
    /// (name, value, std, unit) of every parameter of the snapshot.
    pub parameters: Vec<(String, f64, f64, String)>,
    /// The soil path term's constants: η0 (site), c (m/s) and r (m) from the tube to the
    /// receiver.
    pub eta0: f64,
    pub c_m_s: f64,
    pub r_m: f64,
}
