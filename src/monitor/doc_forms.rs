//! From the analysis chain's results (`dsp`, `detect`, `criteria`) and the site settings to
//! their form in the versioned documents of `doc`: band rows, overall figures, assessments,
//! the settings echoed into a document, criterion curves for the plots.
//!
//! This is the one place that knows both sides, so that `dsp`, `criteria` and `doc` stay
//! independent of each other.

use crate::config::{AnalysisMethod, AnalysisSettings, DetectionSettings, Site};
use crate::criteria::{self, Criterion, CriterionKind, Status};
use crate::detect::EventClass;
use crate::doc;
use crate::doc::figures::Curve;
use crate::dsp::{self, Band, BandMethod, BandSpectrum};
use crate::units::{Decibel, LevelRef};
use std::f64::consts::PI;

pub fn method_name(m: AnalysisMethod) -> &'static str {
    match m {
        AnalysisMethod::Fft => "fft",
        AnalysisMethod::FilterBank => "filter_bank",
        AnalysisMethod::Hybrid => "hybrid",
    }
}

pub fn analysis_echo(a: &AnalysisSettings, window_s: f64) -> doc::AnalysisEcho {
    doc::AnalysisEcho {
        method: method_name(a.method).to_string(),
        window_s,
        overlap: a.overlap,
        band_lo_hz: a.band_lo_hz,
        band_hi_hz: a.band_hi_hz,
        vlz_weighting: a.vlz_weighting.name().to_string(),
    }
}

pub fn class_name(c: EventClass) -> &'static str {
    match c {
        EventClass::Normal => "normal",
        EventClass::TooShort => "too_short",
        EventClass::TooLong => "too_long",
        EventClass::Truncated => "truncated",
    }
}

/// Band rows of a spectrum (levels with their references in the field names).
pub fn band_rows(s: &BandSpectrum) -> Vec<doc::BandRow> {
    (0..s.bands.len())
        .map(|i| {
            let b = &s.bands[i];
            doc::BandRow {
                nominal_hz: b.nominal_hz,
                center_hz: b.center_hz,
                lower_hz: b.lower_hz,
                upper_hz: b.upper_hz,
                accel_rms: s.accel_rms[i],
                accel_db: Decibel::from_rms(s.accel_rms[i], LevelRef::Accel1um).value,
                velocity_rms: s.velocity_rms[i],
                velocity_db: Decibel::from_rms(s.velocity_rms[i], LevelRef::Velocity1nm).value,
                resolved: s.resolved[i],
                method: match s.method[i] {
                    BandMethod::Fft => "fft",
                    BandMethod::FilterBank => "filter_bank",
                }
                .to_string(),
            }
        })
        .collect()
}

pub fn overall_doc(o: &dsp::Overall) -> doc::Overall {
    doc::Overall {
        accel_rms: o.accel_rms,
        peak: o.peak,
        crest_factor: o.crest_factor,
        val_db: o.val_db.value,
        vlz_db: o.vlz_db.map(|d| d.value),
        vlz_weighting: o.vlz_weighting.name().to_string(),
        aw_wk: o.aw_wk,
        mtvv: o.mtvv,
        vdv: o.vdv,
    }
}

/// The report form of an assessment; margins per band, or the single number.
pub fn assessment_doc(c: &Criterion, a: &criteria::Assessment) -> doc::Assessment {
    let bands = a
        .bands
        .iter()
        .filter_map(|b| {
            b.margin_db.map(|m| doc::BandMargin {
                nominal_hz: b.nominal_hz,
                level: b.measured,
                limit: b.limit,
                margin_db: m,
                resolved: b.resolved,
            })
        })
        .collect();
    let mut note = a.missing.clone();
    if a.any_unresolved {
        let n = "some assessed bands are not resolved by the analysis window".to_string();
        note = Some(match note {
            Some(m) => format!("{m}; {n}"),
            None => n,
        });
    }
    let title = if c.withdrawn && !c.title.contains("withdrawn") {
        format!("{} (withdrawn)", c.title)
    } else {
        c.title.clone()
    };
    doc::Assessment {
        criterion_id: a.criterion_id.clone(),
        title,
        status: Status::name(a.status).to_string(),
        unit: a.unit.clone(),
        worst_margin_db: a.worst_margin_db,
        worst_band_hz: a.worst_band_nominal_hz,
        warning_margin_db: a.warning_margin_db,
        bands,
        note,
    }
}

fn fc(l: &criteria::BandLimit) -> f64 {
    Band::new(l.band_n).center_hz
}

/// Curves (RMS velocity, µm/s, at band centres) of the band criteria of a profile, for the
/// spectrum plot. Acceleration limits are converted at the band centre, v = a/(2π f_m).
pub fn velocity_curves(crit: &[(Criterion, f64)]) -> Vec<Curve> {
    let mut out = Vec::new();
    for (c, _) in crit {
        let pts: Vec<(f64, f64)> = match &c.kind {
            CriterionKind::BandVelocity { limits } => {
                limits.iter().map(|l| (fc(l), l.limit * 1e6)).collect()
            }
            CriterionKind::BandAcceleration { limits } => {
                limits.iter().map(|l| (fc(l), l.limit / (2.0 * PI * fc(l)) * 1e6)).collect()
            }
            CriterionKind::BandAccelerationDb { limits, reference } => limits
                .iter()
                .map(|l| {
                    let a = Decibel { value: l.limit, reference: *reference }.to_rms();
                    (fc(l), a / (2.0 * PI * fc(l)) * 1e6)
                })
                .collect(),
            CriterionKind::SingleLevel { .. } => continue,
        };
        out.push(Curve { label: c.id.clone(), points: pts });
    }
    out
}

/// Site id and name for the documents.
pub fn site_ids(site: &Site) -> (String, String) {
    (site.id.clone(), site.name.clone())
}

/// The VC class for reports: `VC-C` when every 1–80 Hz band was measured, `VC-C (1–40 Hz)`
/// when the recording's rate cut the range short.
pub fn vc_class_label(s: &BandSpectrum) -> Option<String> {
    criteria::vc_class_coverage(s).map(|(class, cov)| match cov {
        criteria::VcCoverage::Complete => class.to_uppercase(),
        criteria::VcCoverage::Partial { lo_hz, hi_hz } => {
            format!("{} ({lo_hz}–{hi_hz} Hz)", class.to_uppercase())
        }
    })
}

/// The document's copy of the detection settings.
pub fn detection_echo(d: &DetectionSettings) -> doc::DetectionEcho {
    doc::DetectionEcho {
        threshold_db: d.threshold_db,
        hysteresis_db: d.hysteresis_db,
        background_tau_s: d.background_tau_s,
        level_tau_s: d.level_tau_s,
        min_duration_s: d.min_duration_s,
        max_duration_s: d.max_duration_s,
        pre_roll_s: d.pre_roll_s,
        post_roll_s: d.post_roll_s,
    }
}
