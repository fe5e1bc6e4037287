//! US FTA general-assessment ground-borne vibration criteria (FTA-VA-90-1003-06 Table 8-1;
//! FTA Report 0123 (2018) Table 6-3).
//!
//! Single-number limits on the maximum 1 s RMS velocity level during a pass-by, VdB re 1 µin/s
//! (2.54e-8 m/s). Event classes: frequent > 70 events/day, occasional 30–70, infrequent < 30.
//! The occasional column is from secondary copies (unverified). The detailed-analysis band
//! curves are the VC/ISO curves of `vc.rs`/`iso2631.rs` expressed in VdB, so they are not
//! duplicated here. Pure; no IO.

use super::criterion::{Criterion, CriterionKind, LevelQuantity};
use crate::units::LevelRef;

/// (id, title, VdB limit).
const ROWS: [(&str, &str, f64); 7] = [
    ("fta-cat1", "category 1, vibration-sensitive interior operations", 65.0),
    ("fta-cat2-frequent", "category 2 residences, frequent events", 72.0),
    ("fta-cat2-occasional", "category 2 residences, occasional events", 75.0),
    ("fta-cat2-infrequent", "category 2 residences, infrequent events", 80.0),
    ("fta-cat3-frequent", "category 3 institutional, frequent events", 75.0),
    ("fta-cat3-occasional", "category 3 institutional, occasional events", 78.0),
    ("fta-cat3-infrequent", "category 3 institutional, infrequent events", 83.0),
];

/// The seven general-assessment criteria.
pub fn criteria() -> Vec<Criterion> {
    ROWS.iter()
        .map(|&(id, title, limit)| Criterion {
            id: id.into(),
            title: format!("FTA {title}: ≤ {limit} VdB"),
            standard: "FTA Transit Noise and Vibration Impact Assessment (2006 Table 8-1, 2018 \
                       Table 6-3)"
                .into(),
            withdrawn: false,
            kind: CriterionKind::SingleLevel {
                quantity: LevelQuantity::VdbMax,
                limit_db: limit,
                reference: LevelRef::VelocityMicroInch,
            },
            note: if id.ends_with("occasional") {
                "occasional column from secondary copies (unverified)".into()
            } else {
                String::new()
            },
        })
        .collect()
}
