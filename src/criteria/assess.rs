//! Assessment of a measured spectrum (and caller-computed single-number levels) against one
//! criterion: per-band margins, the worst band and a Pass/Warning/Fail status.
//!
//! Margins are in dB, **limit − level**: positive means below the limit. For linear limits the
//! margin is 20·lg(limit/measured). A level exactly at the limit meets it (within
//! [`AT_LIMIT_TOLERANCE_DB`] to absorb float round-off). Status is Fail when the worst margin is
//! negative, Warning when it is below the caller's warning margin, Pass otherwise, and
//! NotAssessed when the needed quantity is absent (`missing` then says what). Only bands that the
//! criterion covers *and* the spectrum holds are assessed; uncovered bands are listed. Pure; no
//! IO. Outputs serialize in ascending band order.

use super::criterion::{Criterion, CriterionKind, LevelQuantity};
use super::vc;
use crate::dsp::BandSpectrum;
use crate::units::{Decibel, LevelRef};
use serde::Serialize;

/// Tolerance for "at the limit": margins ≥ −1e-9 dB count as meeting the limit.
pub const AT_LIMIT_TOLERANCE_DB: f64 = 1e-9;

/// What was measured for one sensor axis over one window (a pass-by or a record).
#[derive(Debug, Clone, Copy)]
pub struct Measured<'a> {
    /// 1/3-octave band levels (velocity and acceleration RMS).
    pub spectrum: &'a BandSpectrum,
    /// Maximum VLz over the window, dB re 1e-6 m/s² (for GB 10070), if computed.
    pub vlz_max_db: Option<f64>,
    /// Which z-weighting produced `vlz_max_db` (`iso2631_1985` or `wk_1997`).
    pub vlz_weighting: Option<&'a str>,
    /// JGJ/T 170 VLmax, dB re 1e-6 m/s², if computed.
    pub jgj_vlmax_db: Option<f64>,
    /// Maximum 1 s RMS velocity level, VdB re 1 µin/s (for FTA), if computed.
    pub vdb_max: Option<f64>,
    /// GB/T 50355 Z vibration level, dB re 1e-6 m/s², if computed.
    pub z_level_db: Option<f64>,
}

/// Outcome of one assessment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every assessed value is at least the warning margin below its limit.
    Pass,
    /// At or below the limit, but within the warning margin of it.
    Warning,
    /// Above the limit in at least one band (or the single number is).
    Fail,
    /// Nothing could be assessed (quantity missing or no band overlap); see `missing`.
    NotAssessed,
}

impl Status {
    /// The status as it appears in documents and rows (its serde name).
    pub fn name(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Warning => "warning",
            Status::Fail => "fail",
            Status::NotAssessed => "not_assessed",
        }
    }
}

/// One assessed band.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandAssessment {
    /// Band number n.
    pub band_n: i32,
    /// Nominal label, Hz.
    pub nominal_hz: f64,
    /// Measured value in the criterion's unit (`unit` of the assessment); for dB criteria a
    /// zero-energy band is −∞ dB (serialized as `null`).
    pub measured: f64,
    /// Limit in the same unit.
    pub limit: f64,
    /// limit − level in dB; `None` when the measured value is exactly zero (no energy).
    pub margin_db: Option<f64>,
    /// Whether the analysis method resolved this band (unresolved values are less reliable).
    pub resolved: bool,
}

/// A single-number comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LevelAssessment {
    /// Which quantity.
    pub quantity: LevelQuantity,
    /// Measured level, dB re `reference`.
    pub level_db: f64,
    /// Limit, dB re `reference`.
    pub limit_db: f64,
    /// Reference of both levels.
    pub reference: LevelRef,
}

/// The result of [`assess`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Assessment {
    /// The criterion's id.
    pub criterion_id: String,
    /// Pass / Warning / Fail / NotAssessed.
    pub status: Status,
    /// The warning margin used, dB.
    pub warning_margin_db: f64,
    /// Unit of `measured`/`limit` in `bands` (`m/s`, `m/s²`, `dB re 1e-6 m/s²`) or of the level.
    pub unit: String,
    /// The smallest margin over everything assessed, dB.
    pub worst_margin_db: Option<f64>,
    /// Nominal frequency of the band with the smallest margin (band criteria only).
    pub worst_band_nominal_hz: Option<f64>,
    /// Per-band results, ascending band order (band criteria only).
    pub bands: Vec<BandAssessment>,
    /// Covered bands that the spectrum does not hold (nominal Hz, ascending).
    pub bands_not_in_spectrum: Vec<f64>,
    /// True if any assessed band was unresolved by the analysis method.
    pub any_unresolved: bool,
    /// Nominal frequencies of the assessed bands that were unresolved, ascending.
    pub unresolved_bands_nominal_hz: Vec<f64>,
    /// Single-number result (level criteria only).
    pub level: Option<LevelAssessment>,
    /// VLz weighting used, for VLz criteria.
    pub vlz_weighting: Option<String>,
    /// Why nothing (or not everything) could be assessed.
    pub missing: Option<String>,
}

fn status_for(worst_margin_db: f64, warning_margin_db: f64) -> Status {
    if worst_margin_db < -AT_LIMIT_TOLERANCE_DB {
        Status::Fail
    } else if worst_margin_db < warning_margin_db - AT_LIMIT_TOLERANCE_DB {
        Status::Warning
    } else {
        Status::Pass
    }
}

/// Assess `m` against `c` with a warning margin of `warning_margin_db` dB (negative or NaN
/// margins are treated as 0: no warning band).
pub fn assess(c: &Criterion, m: &Measured<'_>, warning_margin_db: f64) -> Assessment {
    let warning_margin_db = warning_margin_db.max(0.0);
    let mut a = Assessment {
        criterion_id: c.id.clone(),
        status: Status::NotAssessed,
        warning_margin_db,
        unit: String::new(),
        worst_margin_db: None,
        worst_band_nominal_hz: None,
        bands: Vec::new(),
        bands_not_in_spectrum: Vec::new(),
        any_unresolved: false,
        unresolved_bands_nominal_hz: Vec::new(),
        level: None,
        vlz_weighting: None,
        missing: None,
    };
    match &c.kind {
        CriterionKind::SingleLevel { quantity, limit_db, reference } => {
            a.unit = reference.label().to_string();
            let value = match quantity {
                LevelQuantity::VlzMax => {
                    a.vlz_weighting = m.vlz_weighting.map(str::to_string);
                    m.vlz_max_db
                }
                LevelQuantity::JgjVlMax => m.jgj_vlmax_db,
                LevelQuantity::VdbMax => m.vdb_max,
                LevelQuantity::ZLevel => m.z_level_db,
            };
            match value.filter(|v| v.is_finite()) {
                Some(level_db) => {
                    let margin = limit_db - level_db;
                    a.worst_margin_db = Some(margin);
                    a.status = status_for(margin, warning_margin_db);
                    a.level = Some(LevelAssessment {
                        quantity: *quantity,
                        level_db,
                        limit_db: *limit_db,
                        reference: *reference,
                    });
                }
                None => a.missing = Some(format!("{} not measured", quantity.label())),
            }
        }
        kind => assess_bands(kind, m.spectrum, &mut a),
    }
    if a.status == Status::NotAssessed {
        if let Some(w) = a.worst_margin_db {
            a.status = status_for(w, warning_margin_db);
        }
    }
    a
}

fn assess_bands(kind: &CriterionKind, s: &BandSpectrum, a: &mut Assessment) {
    let (limits, values, unit, db_ref): (_, &[f64], _, _) = match kind {
        CriterionKind::BandVelocity { limits } => (limits, &s.velocity_rms, "m/s", None),
        CriterionKind::BandAcceleration { limits } => (limits, &s.accel_rms, "m/s²", None),
        CriterionKind::BandAccelerationDb { limits, reference } => {
            (limits, &s.accel_rms, reference.label(), Some(*reference))
        }
        CriterionKind::SingleLevel { .. } => return,
    };
    a.unit = unit.to_string();
    let mut skipped_invalid = Vec::new();
    for lim in limits {
        let Some(idx) = s.bands.iter().position(|b| b.n == lim.band_n) else {
            a.bands_not_in_spectrum.push(lim.nominal_hz);
            continue;
        };
        let (Some(&rms), Some(&resolved)) = (values.get(idx), s.resolved.get(idx)) else {
            a.bands_not_in_spectrum.push(lim.nominal_hz);
            continue;
        };
        if !rms.is_finite() || rms < 0.0 {
            skipped_invalid.push(lim.nominal_hz);
            continue;
        }
        let (measured, margin_db) = match db_ref {
            Some(r) => {
                let level = Decibel::from_rms(rms, r).value;
                (level, (rms > 0.0).then_some(lim.limit - level))
            }
            None => (rms, (rms > 0.0).then(|| 20.0 * (lim.limit / rms).log10())),
        };
        if !resolved {
            a.any_unresolved = true;
            a.unresolved_bands_nominal_hz.push(lim.nominal_hz);
        }
        a.bands.push(BandAssessment {
            band_n: lim.band_n,
            nominal_hz: lim.nominal_hz,
            measured,
            limit: lim.limit,
            margin_db,
            resolved,
        });
    }
    let worst = a
        .bands
        .iter()
        .filter_map(|b| b.margin_db.map(|m| (m, b.nominal_hz)))
        .min_by(|x, y| x.0.total_cmp(&y.0));
    if let Some((m, f)) = worst {
        a.worst_margin_db = Some(m);
        a.worst_band_nominal_hz = Some(f);
    } else if !a.bands.is_empty() {
        // Every assessed band measured exactly zero: trivially below the limit.
        a.status = Status::Pass;
    }
    let mut notes = Vec::new();
    if a.bands.is_empty() {
        notes.push("no covered band present in the spectrum".to_string());
    }
    if !skipped_invalid.is_empty() {
        notes
            .push(format!("non-finite or negative values skipped in bands {skipped_invalid:?} Hz"));
    }
    if !notes.is_empty() {
        a.missing = Some(notes.join("; "));
    }
}

/// The strictest VC curve (e.g. `"vc-d"`) met in every 1–80 Hz band, or `None` if the spectrum
/// lacks any of those bands or exceeds even VC-A. A band at exactly the limit meets it.
pub fn strictest_vc_class(spectrum: &BandSpectrum) -> Option<String> {
    match vc_class_coverage(spectrum)? {
        (class, VcCoverage::Complete) => Some(class),
        (_, VcCoverage::Partial { .. }) => None,
    }
}

/// Which of the VC bands (1–80 Hz) a spectrum covered when its VC class was determined.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VcCoverage {
    /// All 1–80 Hz bands.
    Complete,
    /// Only the VC bands from `lo_hz` to `hi_hz` (nominal) were in the spectrum, e.g. a 100 Hz
    /// recording ends at the 40 Hz band.
    Partial { lo_hz: f64, hi_hz: f64 },
}

/// The strictest VC class met in the VC bands the spectrum holds, with the coverage, so that a
/// low-rate recording still gets a class, honestly labelled. `None` if no VC band is present, a
/// value is not finite, or even VC-A is exceeded.
pub fn vc_class_coverage(spectrum: &BandSpectrum) -> Option<(String, VcCoverage)> {
    let mut max_v = 0.0f64;
    let mut present = Vec::new();
    for n in vc::VC_BANDS {
        let Some(idx) = spectrum.bands.iter().position(|b| b.n == n) else { continue };
        let v = *spectrum.velocity_rms.get(idx)?;
        if !v.is_finite() || v < 0.0 {
            return None;
        }
        present.push(spectrum.bands[idx].nominal_hz);
        max_v = max_v.max(v);
    }
    let (lo, hi) = (*present.first()?, *present.last()?);
    let tol = 10f64.powf(AT_LIMIT_TOLERANCE_DB / 20.0);
    let class = (0..vc::VC_LETTERS.len())
        .rev()
        .find(|&i| max_v <= vc::vc_limit_m_per_s(i) * tol)
        .map(vc::vc_id)?;
    let coverage = if present.len() == vc::VC_BANDS.count() {
        VcCoverage::Complete
    } else {
        VcCoverage::Partial { lo_hz: lo, hi_hz: hi }
    };
    Some((class, coverage))
}
