//! From the validated site settings to the analysis chain's own configuration: the `dsp`
//! analysis settings, the detector's, and each sensor profile's criteria with their warning
//! margins. The one place that reads `config` on the monitoring path, so that `dsp`, `detect`
//! and `criteria` stay independent of the site schema.

use crate::config::{AnalysisMethod, AnalysisSettings, DetectionSettings, SensorProfile};
use crate::criteria::{self, Criterion};
use crate::detect::DetectorConfig;
use crate::dsp::{AnalysisConfig, MethodChoice};

/// The dsp analysis configuration of a site, with an optional window override (s).
pub fn analysis_config(a: &AnalysisSettings, window_s: Option<f64>) -> AnalysisConfig {
    AnalysisConfig {
        window_s: window_s.unwrap_or(a.window_s),
        overlap: a.overlap,
        n_lo: a.band_lo_n,
        n_hi: a.band_hi_n,
        method: match a.method {
            AnalysisMethod::Fft => MethodChoice::Fft,
            AnalysisMethod::FilterBank => MethodChoice::FilterBank,
            AnalysisMethod::Hybrid => MethodChoice::Hybrid { split_n: None },
        },
        vlz_weighting: a.vlz_weighting,
        ..AnalysisConfig::default()
    }
}

/// The detector configuration of a site.
pub fn detector_config(d: &DetectionSettings) -> DetectorConfig {
    DetectorConfig {
        threshold_db: d.threshold_db,
        hysteresis_db: d.hysteresis_db,
        background_tau_s: d.background_tau_s,
        level_tau_s: d.level_tau_s,
        min_duration_s: d.min_duration_s,
        max_duration_s: d.max_duration_s,
        pre_roll_s: d.pre_roll_s,
        post_roll_s: d.post_roll_s,
        ..DetectorConfig::default()
    }
}

/// The criteria of a profile, resolved against the catalogue (ids were validated with the site).
pub fn profile_criteria(p: &SensorProfile) -> Vec<(Criterion, f64)> {
    p.criteria
        .iter()
        .filter_map(|ca| criteria::find(&ca.criterion_id).map(|c| (c, ca.warning_margin_db)))
        .collect()
}
