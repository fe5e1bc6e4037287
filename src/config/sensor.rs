//! Sensors: the configured measurement points with their topic, position, instrument and
//! criteria, and the default profile for channels that match no configured sensor.
//!
//! Owns [`Sensor`], [`SensorProfile`], [`Axis`], [`CriterionAssignment`], their raw serde forms
//! and their checks (unique ids and topics, known criterion ids, positive range and rate,
//! analysis bands below Nyquist and inside the instrument's frequency range).

use super::problem::Checker;
use super::settings::AnalysisSettings;
use crate::criteria;
use crate::dsp::Band;
use serde::{Deserialize, Serialize};

/// A measurement axis in site coordinates (x lateral, y along track, z up).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    /// Horizontal, perpendicular to the line.
    X,
    /// Horizontal, along the line.
    Y,
    /// Vertical.
    Z,
}

/// One criterion applied to a sensor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CriterionAssignment {
    /// A `criteria::catalog()` id.
    pub criterion_id: String,
    /// Warning when within this many dB of the limit.
    pub warning_margin_db: f64,
}

/// Instrument and assessment properties shared by configured sensors and the default profile.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensorProfile {
    /// Instrument model (free text).
    pub model: String,
    /// Axes in channel order.
    pub axes: Vec<Axis>,
    /// Measuring range, g (None: unknown).
    pub range_g: Option<f64>,
    /// Usable frequency range [lo, hi] of the instrument, Hz (None: unknown).
    pub frequency_range_hz: Option<[f64; 2]>,
    /// Nominal sample rate, Hz (None: take the recording's).
    pub sample_rate_hz: Option<f64>,
    /// Factor from channel values to m/s² (1.0: recordings already in SI).
    pub scale_to_si: f64,
    /// Criteria applied, sorted by id.
    pub criteria: Vec<CriterionAssignment>,
}

/// A configured sensor.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensor {
    /// Short id, `[a-z0-9_-]+`, e.g. `p36`.
    pub id: String,
    /// The MCAP/zenoh topic carrying this sensor, e.g. `/vib/tianjin-line3/p36/accel`.
    pub topic: String,
    /// Position [x, y, z] in site coordinates, m.
    pub position_m: [f64; 3],
    /// Horizontal distance from the line centreline, m.
    pub distance_from_centreline_m: f64,
    /// Instrument and criteria.
    pub profile: SensorProfile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCriterionRef {
    id: String,
    #[serde(default)]
    warning_margin_db: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawProfile {
    #[serde(default)]
    model: Option<String>,
    axes: Vec<String>,
    #[serde(default)]
    range_g: Option<f64>,
    #[serde(default)]
    frequency_range_hz: Option<[f64; 2]>,
    #[serde(default)]
    sample_rate_hz: Option<f64>,
    #[serde(default)]
    scale_to_si: Option<f64>,
    #[serde(default)]
    criteria: Vec<RawCriterionRef>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSensor {
    id: String,
    topic: String,
    position_m: [f64; 3],
    distance_from_centreline_m: f64,
    #[serde(default)]
    model: Option<String>,
    axes: Vec<String>,
    #[serde(default)]
    range_g: Option<f64>,
    #[serde(default)]
    frequency_range_hz: Option<[f64; 2]>,
    #[serde(default)]
    sample_rate_hz: Option<f64>,
    #[serde(default)]
    scale_to_si: Option<f64>,
    #[serde(default)]
    criteria: Vec<RawCriterionRef>,
}

/// Tolerance between |position_m[0]| and distance_from_centreline_m, m.
const POSITION_TOLERANCE_M: f64 = 0.5;

fn profile(
    path: &str,
    r: &RawProfile,
    analysis: Option<&AnalysisSettings>,
    default_margin_db: f64,
    ck: &mut Checker,
) -> SensorProfile {
    let mut axes = Vec::new();
    if r.axes.is_empty() {
        ck.err(&format!("{path}.axes"), "at least one axis is required");
    }
    for (i, a) in r.axes.iter().enumerate() {
        let axis = match a.as_str() {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            _ => {
                ck.one_of(&format!("{path}.axes[{i}]"), a, &["x", "y", "z"]);
                continue;
            }
        };
        if axes.contains(&axis) {
            ck.err(&format!("{path}.axes[{i}]"), format!("duplicate axis {a:?}"));
        }
        axes.push(axis);
    }
    if let Some(g) = r.range_g {
        ck.positive(&format!("{path}.range_g"), g);
    }
    if let Some([lo, hi]) = r.frequency_range_hz {
        ck.non_negative(&format!("{path}.frequency_range_hz[0]"), lo);
        ck.greater(&format!("{path}.frequency_range_hz[1]"), hi, lo, &format!("must exceed {lo}"));
        if let Some(a) = analysis {
            let (b_lo, b_hi) = (Band::new(a.band_lo_n), Band::new(a.band_hi_n));
            if b_lo.lower_hz < lo || b_hi.upper_hz > hi {
                ck.warn(
                    &format!("{path}.frequency_range_hz"),
                    format!(
                        "[{lo}, {hi}] Hz does not cover the analysis bands ({:.3}–{:.3} Hz edges)",
                        b_lo.lower_hz, b_hi.upper_hz
                    ),
                );
            }
        }
    }
    if let Some(fs) = r.sample_rate_hz {
        ck.positive(&format!("{path}.sample_rate_hz"), fs);
        if let Some(a) = analysis {
            let top = Band::new(a.band_hi_n).upper_hz;
            if fs > 0.0 && top >= fs / 2.0 {
                ck.err(
                    &format!("{path}.sample_rate_hz"),
                    format!(
                        "{fs} Hz puts Nyquist ({}) below the top analysis band edge ({top:.2} Hz)",
                        fs / 2.0
                    ),
                );
            }
        }
    }
    let scale = r.scale_to_si.unwrap_or(1.0);
    ck.positive(&format!("{path}.scale_to_si"), scale);
    let catalog = criteria::catalog();
    let mut assigned: Vec<CriterionAssignment> = Vec::new();
    for (i, c) in r.criteria.iter().enumerate() {
        let cp = format!("{path}.criteria[{i}]");
        if !catalog.iter().any(|k| k.id == c.id) {
            ck.err(&cp, format!("unknown criterion {:?}", c.id));
            continue;
        }
        if assigned.iter().any(|a| a.criterion_id == c.id) {
            ck.err(&cp, format!("criterion {:?} assigned twice", c.id));
            continue;
        }
        let margin = c.warning_margin_db.unwrap_or(default_margin_db);
        ck.non_negative(&format!("{cp}.warning_margin_db"), margin);
        assigned
            .push(CriterionAssignment { criterion_id: c.id.clone(), warning_margin_db: margin });
    }
    assigned.sort_by(|a, b| a.criterion_id.cmp(&b.criterion_id));
    SensorProfile {
        model: r.model.clone().unwrap_or_else(|| "unknown".to_string()),
        axes,
        range_g: r.range_g,
        frequency_range_hz: r.frequency_range_hz,
        sample_rate_hz: r.sample_rate_hz,
        scale_to_si: scale,
        criteria: assigned,
    }
}

pub(crate) fn default_profile(
    r: &RawProfile,
    analysis: Option<&AnalysisSettings>,
    default_margin_db: f64,
    ck: &mut Checker,
) -> SensorProfile {
    profile("default_sensor", r, analysis, default_margin_db, ck)
}

pub(crate) fn sensors(
    raw: Vec<RawSensor>,
    analysis: Option<&AnalysisSettings>,
    default_margin_db: f64,
    ck: &mut Checker,
) -> Vec<Sensor> {
    let mut out: Vec<Sensor> = Vec::new();
    for (i, r) in raw.into_iter().enumerate() {
        let p = format!("sensors[{i}]");
        let id_ok = !r.id.is_empty()
            && r.id
                .chars()
                .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_' || c == '-');
        if !id_ok {
            ck.err(&format!("{p}.id"), format!("{:?} must match [a-z0-9_-]+", r.id));
        }
        if out.iter().any(|s| s.id == r.id) {
            ck.err(&format!("{p}.id"), format!("duplicate sensor id {:?}", r.id));
        }
        if !r.topic.starts_with('/') {
            ck.err(&format!("{p}.topic"), format!("{:?} must start with '/'", r.topic));
        }
        if out.iter().any(|s| s.topic == r.topic) {
            ck.err(&format!("{p}.topic"), format!("topic {:?} already used", r.topic));
        }
        for (k, v) in r.position_m.iter().enumerate() {
            if !v.is_finite() {
                ck.err(&format!("{p}.position_m[{k}]"), "must be finite");
            }
        }
        ck.non_negative(&format!("{p}.distance_from_centreline_m"), r.distance_from_centreline_m);
        if (r.position_m[0].abs() - r.distance_from_centreline_m).abs() > POSITION_TOLERANCE_M {
            ck.warn(
                &format!("{p}.distance_from_centreline_m"),
                format!(
                    "{} m differs from |position_m[0]| = {} m",
                    r.distance_from_centreline_m,
                    r.position_m[0].abs()
                ),
            );
        }
        if r.sample_rate_hz.is_none() {
            ck.err(&format!("{p}.sample_rate_hz"), "is required for a configured sensor");
        }
        let raw_profile = RawProfile {
            model: r.model,
            axes: r.axes,
            range_g: r.range_g,
            frequency_range_hz: r.frequency_range_hz,
            sample_rate_hz: r.sample_rate_hz,
            scale_to_si: r.scale_to_si,
            criteria: r.criteria,
        };
        let prof = profile(&p, &raw_profile, analysis, default_margin_db, ck);
        out.push(Sensor {
            id: r.id,
            topic: r.topic,
            position_m: r.position_m,
            distance_from_centreline_m: r.distance_from_centreline_m,
            profile: prof,
        });
    }
    out.sort_by(|a, b| a.id.cmp(&b.id));
    out
}
