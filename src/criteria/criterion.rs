//! The data model of one vibration criterion: what is limited, in which quantity and reference,
//! and which standard it comes from.
//!
//! Owns `Criterion`, `CriterionKind`, `BandLimit` and `LevelQuantity`. It does not hold any
//! particular standard's numbers (those live in one file per standard) and does not assess
//! anything (see `assess.rs`). Pure data; no IO.

use crate::dsp::Band;
use crate::units::LevelRef;
use serde::Serialize;

/// One limit curve or single-number limit, with a stable id (e.g. `vc-d`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Criterion {
    /// Stable lowercase id used in site configuration (`vc-a`, `gb10070-residential-day`, …).
    pub id: String,
    /// Human title; withdrawn standards say so in the title too.
    pub title: String,
    /// Citation of the standard (and table) the numbers come from.
    pub standard: String,
    /// True when the source standard has been withdrawn (legacy ISO 2631-2:1989 curves).
    pub withdrawn: bool,
    /// What is limited.
    pub kind: CriterionKind,
    /// Choices made when transcribing the standard (units, factor ranges, unverified values).
    pub note: String,
}

/// One band of a per-band limit curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BandLimit {
    /// IEC 61260-1 base-10 band number n (f_m = 10^(n/10) Hz).
    pub band_n: i32,
    /// Nominal band label in Hz (display only).
    pub nominal_hz: f64,
    /// The limit, in the unit named by the enclosing [`CriterionKind`] variant.
    pub limit: f64,
}

impl BandLimit {
    /// The limit `limit` for band `n`.
    pub fn new(n: i32, limit: f64) -> BandLimit {
        BandLimit { band_n: n, nominal_hz: Band::new(n).nominal_hz, limit }
    }
}

/// The single-number quantity a level criterion is checked against. The caller computes it;
/// `assess` only compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LevelQuantity {
    /// GB 10070/10071 VLz: maximum over the passage of the 1 s-slow z-weighted acceleration
    /// level, 1–80 Hz (which z-weighting is a site setting, recorded in the assessment).
    VlzMax,
    /// JGJ/T 170-2009 VLmax: the largest JGJ-weighted per-band maximum level, 4–200 Hz.
    JgjVlMax,
    /// FTA: maximum 1 s RMS velocity level during the pass-by, VdB re 1 µin/s.
    VdbMax,
    /// GB/T 50355-2018 Z vibration level (Table 3.0.1).
    ZLevel,
}

impl LevelQuantity {
    /// Short label for reports.
    pub const fn label(self) -> &'static str {
        match self {
            LevelQuantity::VlzMax => "VLz,max",
            LevelQuantity::JgjVlMax => "VLmax (JGJ/T 170)",
            LevelQuantity::VdbMax => "max 1 s VdB",
            LevelQuantity::ZLevel => "Z level (GB/T 50355)",
        }
    }
}

/// What a criterion limits.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum CriterionKind {
    /// RMS velocity per 1/3-octave band, limit in m/s (compared with `BandSpectrum::velocity_rms`).
    BandVelocity { limits: Vec<BandLimit> },
    /// RMS acceleration per 1/3-octave band, limit in m/s² (compared with `accel_rms`).
    BandAcceleration { limits: Vec<BandLimit> },
    /// RMS acceleration level per 1/3-octave band, limit in dB re `reference`.
    BandAccelerationDb { limits: Vec<BandLimit>, reference: LevelRef },
    /// A single-number level limit in dB re `reference` on `quantity`.
    SingleLevel { quantity: LevelQuantity, limit_db: f64, reference: LevelRef },
}

impl CriterionKind {
    /// The per-band limits, if this is a band criterion (ascending band order).
    pub fn band_limits(&self) -> Option<&[BandLimit]> {
        match self {
            CriterionKind::BandVelocity { limits }
            | CriterionKind::BandAcceleration { limits }
            | CriterionKind::BandAccelerationDb { limits, .. } => Some(limits),
            CriterionKind::SingleLevel { .. } => None,
        }
    }
}
