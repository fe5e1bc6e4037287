//! GB/T 50355-2018 indoor vibration limits for residential buildings.
//!
//! Two families (signal-and-criteria §5.7):
//! * Table 3.0.2 per-band vertical acceleration limits, dB re 1e-6 m/s², 1–80 Hz. Transcribed
//!   row: bedroom by day, level 1. Bedroom at night is −3 dB, level 2 is +5 dB, and the living
//!   room (all day) equals the bedroom by day (rules from the reference; the 2005 edition is not
//!   used).
//! * Table 3.0.1 single-number Z vibration levels (bedroom level 1: 73 day / 70 night; level 2:
//!   78 / 75; living room: 73 / 78, all day). Pure; no IO.

use super::criterion::{BandLimit, Criterion, CriterionKind, LevelQuantity};
use crate::units::LevelRef;

/// Bedroom by day, level 1, per band n = 0…19 (1–80 Hz nominal), dB re 1e-6 m/s².
pub const BEDROOM_DAY_L1_DB: [f64; 20] = [
    76.0, 76.0, 76.0, 75.0, 74.0, 72.0, 70.0, 70.0, 70.0, 70.0, 70.0, 71.0, 72.0, 74.0, 76.0, 78.0,
    80.0, 82.0, 85.0, 88.0,
];

/// (id room-period-level, title, offset dB from bedroom-day level 1).
const BAND_VARIANTS: [(&str, &str, f64); 6] = [
    ("bedroom-day-l1", "bedroom, day, level 1", 0.0),
    ("bedroom-night-l1", "bedroom, night, level 1", -3.0),
    ("bedroom-day-l2", "bedroom, day, level 2", 5.0),
    ("bedroom-night-l2", "bedroom, night, level 2", 2.0),
    ("living-l1", "living room, all day, level 1", 0.0),
    ("living-l2", "living room, all day, level 2", 5.0),
];

/// (id, title, Z level dB), Table 3.0.1.
const Z_LEVELS: [(&str, &str, f64); 6] = [
    ("bedroom-day-l1", "bedroom, day, level 1", 73.0),
    ("bedroom-night-l1", "bedroom, night, level 1", 70.0),
    ("bedroom-day-l2", "bedroom, day, level 2", 78.0),
    ("bedroom-night-l2", "bedroom, night, level 2", 75.0),
    ("living-l1", "living room, all day, level 1", 73.0),
    ("living-l2", "living room, all day, level 2", 78.0),
];

/// The per-band and the Z-level criteria.
pub fn criteria() -> Vec<Criterion> {
    let mut out = Vec::new();
    for &(suffix, title, offset) in &BAND_VARIANTS {
        out.push(Criterion {
            id: format!("gb50355-{suffix}"),
            title: format!("GB/T 50355-2018 {title}: 1/3-octave vertical acceleration"),
            standard: "GB/T 50355-2018 Table 3.0.2".into(),
            withdrawn: false,
            kind: CriterionKind::BandAccelerationDb {
                limits: BEDROOM_DAY_L1_DB
                    .iter()
                    .enumerate()
                    .map(|(n, l)| BandLimit::new(n as i32, l + offset))
                    .collect(),
                reference: LevelRef::Accel1um,
            },
            note: format!("bedroom-day level-1 row {offset:+} dB"),
        });
    }
    for &(suffix, title, limit) in &Z_LEVELS {
        out.push(Criterion {
            id: format!("gb50355-z-{suffix}"),
            title: format!("GB/T 50355-2018 {title}: Z level ≤ {limit} dB"),
            standard: "GB/T 50355-2018 Table 3.0.1".into(),
            withdrawn: false,
            kind: CriterionKind::SingleLevel {
                quantity: LevelQuantity::ZLevel,
                limit_db: limit,
                reference: LevelRef::Accel1um,
            },
            note: String::new(),
        });
    }
    out
}
