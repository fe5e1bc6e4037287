//! `[calibration]` of the serve configuration (continuous calibration): the keys, their
//! defaults and their checks; `app::serve::calibration` runs it.

use crate::calibrate::{DriftOptions, KalmanOptions};
use crate::monitor::calibration_passages::BackgroundMode;

/// `[calibration]` of the serve configuration: continuous calibration. Off unless
/// `enabled`; needs the forward tables a `metrovib calibrate` run cached under the site
/// directory (`calibration-cache/`), else the daemon logs why and runs without it.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CalibrationConfig {
    pub enabled: bool,
    /// Track variant the site runs on (`ordinary`, `cfst`, `sfst`).
    pub variant: String,
    /// Pending events the worker may hold before new ones are dropped.
    pub queue: usize,
    /// An update taking longer is discarded, ms.
    pub time_limit_ms: f64,
    /// A snapshot every this many accepted passages (0: only at shutdown).
    pub snapshot_every: u64,
    /// Per-band pass-by scatter σ_b, dB, and per-passage offset σ_o, dB.
    pub sigma_db: f64,
    pub sigma_offset_db: f64,
    /// Random-walk variance per passage: irregularity (dB²), soil ln η, damping ln c.
    pub q_roughness_db2: f64,
    pub q_soil: f64,
    pub q_damping: f64,
    /// χ² gate probability.
    pub gate_probability: f64,
    /// Drift: window, s; irregularity rise, dB; misfit rise, dB; passages for the misfit
    /// baseline and the recent mean.
    pub drift_window_s: f64,
    pub drift_rise_db: f64,
    pub misfit_rise_db: f64,
    pub baseline_passages: usize,
    pub recent_passages: usize,
    /// Warning when a drift comes within this many dB of its threshold (alarm beyond it).
    pub warning_margin_db: f64,
    /// How the background stretch before each event enters: `model` (the forward model adds
    /// it to the train; every resolved band is used; the default, unbiased near the
    /// background) or `subtract` (bands `margin_db` above it, background-subtracted; biased
    /// high where the signal is near the background). The batch `calibrate --background`.
    pub background: BackgroundMode,
    /// `subtract` mode: a band of a pass-by is used when it is this far above the background
    /// stretch before the event, dB (the batch `calibrate --margin`; 6 dB keeps the background
    /// correction ≤ 1.26 dB).
    pub margin_db: f64,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        let k = KalmanOptions::default();
        let d = DriftOptions::default();
        CalibrationConfig {
            enabled: false,
            variant: "cfst".into(),
            queue: 256,
            time_limit_ms: 200.0,
            snapshot_every: 20,
            sigma_db: 3.0,
            sigma_offset_db: 1.5,
            q_roughness_db2: k.q_roughness_db2,
            q_soil: k.q_soil,
            q_damping: k.q_damping,
            gate_probability: k.gate_probability,
            drift_window_s: d.window_s,
            drift_rise_db: d.rise_db,
            misfit_rise_db: d.misfit_rise_db,
            baseline_passages: d.baseline_passages,
            recent_passages: d.recent_passages,
            warning_margin_db: 1.0,
            background: BackgroundMode::Model,
            margin_db: 6.0,
        }
    }
}

impl CalibrationConfig {
    pub(crate) fn check(&self, ck: &mut crate::config::problem::Checker) {
        ck.positive("calibration.time_limit_ms", self.time_limit_ms);
        ck.positive("calibration.sigma_db", self.sigma_db);
        ck.positive("calibration.sigma_offset_db", self.sigma_offset_db);
        ck.positive("calibration.drift_window_s", self.drift_window_s);
        ck.positive("calibration.drift_rise_db", self.drift_rise_db);
        ck.positive("calibration.misfit_rise_db", self.misfit_rise_db);
        if !(self.margin_db.is_finite() && self.margin_db >= 0.0) {
            ck.err("calibration.margin_db", "must be ≥ 0 dB");
        }
        if self.queue == 0 {
            ck.err("calibration.queue", "must be ≥ 1");
        }
        if !(self.gate_probability > 0.5 && self.gate_probability < 1.0) {
            ck.err(
                "calibration.gate_probability",
                format!("{} is not in (0.5, 1)", self.gate_probability),
            );
        }
        for (k, v) in [
            ("q_roughness_db2", self.q_roughness_db2),
            ("q_soil", self.q_soil),
            ("q_damping", self.q_damping),
            ("warning_margin_db", self.warning_margin_db),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                ck.err(&format!("calibration.{k}"), format!("{v} must be ≥ 0"));
            }
        }
    }

    pub fn kalman(&self) -> KalmanOptions {
        KalmanOptions {
            q_roughness_db2: self.q_roughness_db2,
            q_soil: self.q_soil,
            q_damping: self.q_damping,
            gate_probability: self.gate_probability,
            ..KalmanOptions::default()
        }
    }

    pub fn drift(&self) -> DriftOptions {
        DriftOptions {
            window_s: self.drift_window_s,
            rise_db: self.drift_rise_db,
            misfit_rise_db: self.misfit_rise_db,
            baseline_passages: self.baseline_passages,
            recent_passages: self.recent_passages,
        }
    }
}
