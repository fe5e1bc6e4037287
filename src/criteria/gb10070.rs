//! GB 10070-88 urban environmental vibration standard: VLz zone limits, day and night.
//!
//! Single-number limits on VLz (dB re 1e-6 m/s², z-weighted 1–80 Hz, 1 s slow, maximum per
//! passage for railways; GB 10071-88 method). The caller computes VLz and states which
//! z-weighting it used (`iso2631_1985` per GB 10071, or `wk_1997` per HJ 453); the assessment
//! records it. Table from signal-and-criteria §5.4 (three independent copies agree). The
//! "+10 dB by day / +3 dB at night for a few impacts a day" allowance is not applied. Pure.

use super::criterion::{Criterion, CriterionKind, LevelQuantity};
use crate::units::LevelRef;

/// (id zone, title zone, day dB, night dB).
const ZONES: [(&str, &str, f64, f64); 6] = [
    ("special-residential", "special residential", 65.0, 65.0),
    ("residential", "residential, cultural and educational", 70.0, 67.0),
    ("mixed", "mixed, commercial centre", 75.0, 72.0),
    ("industrial", "industrial", 75.0, 72.0),
    ("trunk-road", "both sides of traffic trunk roads", 75.0, 72.0),
    ("railway", "both sides of railway trunk lines", 80.0, 80.0),
];

/// Day and night criteria for each zone.
pub fn criteria() -> Vec<Criterion> {
    let mut out = Vec::new();
    for &(zone, title, day, night) in &ZONES {
        for (period, limit) in [("day", day), ("night", night)] {
            out.push(Criterion {
                id: format!("gb10070-{zone}-{period}"),
                title: format!("GB 10070-88 {title}, {period}: VLz ≤ {limit} dB"),
                standard: "GB 10070-88 §3.1 (measurement per GB 10071-88)".into(),
                withdrawn: false,
                kind: CriterionKind::SingleLevel {
                    quantity: LevelQuantity::VlzMax,
                    limit_db: limit,
                    reference: LevelRef::Accel1um,
                },
                note: "VLz weighting is a site setting (iso2631_1985 per GB 10071, wk_1997 per \
                       HJ 453); the impact allowance is not applied"
                    .into(),
            });
        }
    }
    out
}
