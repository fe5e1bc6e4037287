//! JGJ/T 170-2009 building vibration from urban rail transit: Table 4.0.1 VLmax limits.
//!
//! Single-number limits on VLmax (dB re 1e-6 m/s²): the largest JGJ-weighted per-band maximum
//! level over 4–200 Hz, indoor (signal-and-criteria §5.6). The caller computes VLmax. Pure.

use super::criterion::{Criterion, CriterionKind, LevelQuantity};
use crate::units::LevelRef;

/// (id zone, title zone, day dB, night dB), Table 4.0.1.
const ZONES: [(&str, &str, f64, f64); 5] = [
    ("special-residential", "special residential", 65.0, 62.0),
    ("residential", "residential, cultural and educational", 65.0, 62.0),
    ("mixed", "mixed, commercial", 70.0, 67.0),
    ("industrial", "industrial", 75.0, 72.0),
    ("trunk-road", "both sides of trunk roads", 75.0, 72.0),
];

/// Day and night criteria for each zone.
pub fn criteria() -> Vec<Criterion> {
    let mut out = Vec::new();
    for &(zone, title, day, night) in &ZONES {
        for (period, limit) in [("day", day), ("night", night)] {
            out.push(Criterion {
                id: format!("jgjt170-{zone}-{period}"),
                title: format!("JGJ/T 170-2009 {title}, {period}: VLmax ≤ {limit} dB"),
                standard: "JGJ/T 170-2009 Table 4.0.1".into(),
                withdrawn: false,
                kind: CriterionKind::SingleLevel {
                    quantity: LevelQuantity::JgjVlMax,
                    limit_db: limit,
                    reference: LevelRef::Accel1um,
                },
                note: "indoor limit; window/hop and number of trains unconfirmed".into(),
            });
        }
    }
    out
}
