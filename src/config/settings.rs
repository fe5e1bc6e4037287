//! Analysis and pass-by detection settings: the validated [`AnalysisSettings`] and
//! [`DetectionSettings`] and their raw serde forms.
//!
//! Plain f64/enum fields; the lead converts them to the `dsp`/`detect` types. Enumerations are
//! read as strings and checked here so that a bad value is one more collected problem, not a
//! serde stop.

use super::problem::Checker;
use crate::dsp::octave;
use serde::{Deserialize, Serialize};

/// How 1/3-octave band levels are computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AnalysisMethod {
    /// Welch-averaged Hann FFT with fractional edge bins.
    Fft,
    /// Time-domain Butterworth filter bank.
    FilterBank,
    /// Filter bank for the low bands, FFT above (signal-and-criteria §2.3).
    Hybrid,
}

/// Which z-weighting VLz uses (signal-and-criteria §3.4, §5.5); recorded in every output. The
/// type is the dsp one, so that the validated setting is what the analysis runs with.
pub use crate::dsp::VlzWeighting;

/// Validated analysis settings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisSettings {
    /// Analysis (FFT segment / running level) window length, s.
    pub window_s: f64,
    /// Fractional overlap of consecutive windows, in [0, 1).
    pub overlap: f64,
    /// Lowest band, nominal Hz.
    pub band_lo_hz: f64,
    /// Highest band, nominal Hz.
    pub band_hi_hz: f64,
    /// Band number of `band_lo_hz` (f_m = 10^(n/10)).
    pub band_lo_n: i32,
    /// Band number of `band_hi_hz`.
    pub band_hi_n: i32,
    /// Band-level method.
    pub method: AnalysisMethod,
    /// VLz weighting.
    pub vlz_weighting: VlzWeighting,
}

/// Validated pass-by detection settings (levels in dB of the running RMS).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DetectionSettings {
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

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawAnalysis {
    window_s: f64,
    overlap: f64,
    band_lo_hz: f64,
    band_hi_hz: f64,
    method: String,
    vlz_weighting: String,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDetection {
    threshold_db: f64,
    hysteresis_db: f64,
    background_tau_s: f64,
    level_tau_s: f64,
    min_duration_s: f64,
    max_duration_s: f64,
    pre_roll_s: f64,
    post_roll_s: f64,
}

pub(crate) fn analysis(r: &RawAnalysis, ck: &mut Checker) -> Option<AnalysisSettings> {
    let n0 = ck.problems.len();
    ck.positive("analysis.window_s", r.window_s);
    ck.half_open_range("analysis.overlap", r.overlap, 0.0, 1.0);
    let lo = octave::Band::from_nominal(r.band_lo_hz);
    let hi = octave::Band::from_nominal(r.band_hi_hz);
    if lo.is_none() {
        ck.err(
            "analysis.band_lo_hz",
            format!("{} Hz is not a nominal 1/3-octave band", r.band_lo_hz),
        );
    }
    if hi.is_none() {
        ck.err(
            "analysis.band_hi_hz",
            format!("{} Hz is not a nominal 1/3-octave band", r.band_hi_hz),
        );
    }
    if let (Some(l), Some(h)) = (lo, hi) {
        if l.n > h.n {
            ck.err("analysis.band_hi_hz", "must not be below band_lo_hz");
        }
    }
    let method = match r.method.as_str() {
        "fft" => Some(AnalysisMethod::Fft),
        "filter_bank" => Some(AnalysisMethod::FilterBank),
        "hybrid" => Some(AnalysisMethod::Hybrid),
        _ => {
            ck.one_of("analysis.method", &r.method, &["fft", "filter_bank", "hybrid"]);
            None
        }
    };
    let vlz = match r.vlz_weighting.as_str() {
        "iso2631_1985" => Some(VlzWeighting::Iso2631_1985),
        "wk_1997" => Some(VlzWeighting::Wk1997),
        _ => {
            ck.one_of("analysis.vlz_weighting", &r.vlz_weighting, &["iso2631_1985", "wk_1997"]);
            None
        }
    };
    if ck.problems.len() > n0 {
        return None;
    }
    Some(AnalysisSettings {
        window_s: r.window_s,
        overlap: r.overlap,
        band_lo_hz: r.band_lo_hz,
        band_hi_hz: r.band_hi_hz,
        band_lo_n: lo?.n,
        band_hi_n: hi?.n,
        method: method?,
        vlz_weighting: vlz?,
    })
}

pub(crate) fn detection(r: &RawDetection, ck: &mut Checker) -> Option<DetectionSettings> {
    let n0 = ck.problems.len();
    let p = "detection";
    ck.positive(&format!("{p}.threshold_db"), r.threshold_db);
    ck.non_negative(&format!("{p}.hysteresis_db"), r.hysteresis_db);
    if r.hysteresis_db >= r.threshold_db {
        ck.err(&format!("{p}.hysteresis_db"), "must be below threshold_db");
    }
    ck.positive(&format!("{p}.background_tau_s"), r.background_tau_s);
    ck.positive(&format!("{p}.level_tau_s"), r.level_tau_s);
    ck.positive(&format!("{p}.min_duration_s"), r.min_duration_s);
    ck.positive(&format!("{p}.max_duration_s"), r.max_duration_s);
    if r.max_duration_s <= r.min_duration_s {
        ck.err(&format!("{p}.max_duration_s"), "must exceed min_duration_s");
    }
    ck.non_negative(&format!("{p}.pre_roll_s"), r.pre_roll_s);
    ck.non_negative(&format!("{p}.post_roll_s"), r.post_roll_s);
    if r.background_tau_s <= r.level_tau_s {
        ck.warn(
            &format!("{p}.background_tau_s"),
            "not longer than level_tau_s: the background will follow the train",
        );
    }
    (ck.problems.len() == n0).then_some(DetectionSettings {
        threshold_db: r.threshold_db,
        hysteresis_db: r.hysteresis_db,
        background_tau_s: r.background_tau_s,
        level_tau_s: r.level_tau_s,
        min_duration_s: r.min_duration_s,
        max_duration_s: r.max_duration_s,
        pre_roll_s: r.pre_roll_s,
        post_roll_s: r.post_roll_s,
    })
}
