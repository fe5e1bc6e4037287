//! Legacy ISO 2631-2:1989 building vibration curves (WITHDRAWN), z axis.
//!
//! Base curve in RMS acceleration (signal-and-criteria §5.2): 10 mm/s²·f^(−½) for 1–4 Hz,
//! 5 mm/s² for 4–8 Hz, 5 mm/s²·(f/8) for 8–80 Hz, evaluated at the exact band centre f_m (the
//! curve is continuous, so the segment choice at a boundary does not matter). Multiplying
//! factors: operating theatre 1, residential night 1.4, residential day 2, office 4, workshop 8.
//! The standard gives a *range* of 2–4 for residential by day; we take the lower bound 2 (the
//! conservative reading, and the one behind the "8000 µin/s" residential-day row). ISO
//! 2631-2:2003 replaced the curves by the Wm weighting without limits, so every criterion here is
//! labelled withdrawn. The x/y curve is not offered. Pure; no IO.

use super::criterion::{BandLimit, Criterion, CriterionKind};
use crate::dsp::Band;

/// The 1989 z-axis base curve at frequency `f_hz`, RMS acceleration in m/s².
pub fn base_curve_z_m_per_s2(f_hz: f64) -> f64 {
    if f_hz < 4.0 {
        10e-3 / f_hz.sqrt()
    } else if f_hz <= 8.0 {
        5e-3
    } else {
        5e-3 * f_hz / 8.0
    }
}

/// (id suffix, title, factor).
const ROOMS: [(&str, &str, f64); 5] = [
    ("operating-theatre", "critical working areas / operating theatre", 1.0),
    ("residential-night", "residential, night", 1.4),
    ("residential-day", "residential, day (factor 2 of the 2–4 range)", 2.0),
    ("office", "office", 4.0),
    ("workshop", "workshop", 8.0),
];

/// The five legacy curves, as per-band acceleration limits over 1–80 Hz (n = 0…19).
pub fn curves() -> Vec<Criterion> {
    ROOMS
        .iter()
        .map(|&(suffix, room, factor)| Criterion {
            id: format!("iso2631-2-1989-{suffix}"),
            title: format!("Legacy ISO 2631-2:1989 (withdrawn) z-axis curve ×{factor}: {room}"),
            standard: "ISO 2631-2:1989 (withdrawn), z-axis base curve and multiplying factors"
                .into(),
            withdrawn: true,
            kind: CriterionKind::BandAcceleration {
                limits: (0..=19)
                    .map(|n| {
                        BandLimit::new(n, factor * base_curve_z_m_per_s2(Band::new(n).center_hz))
                    })
                    .collect(),
            },
            note: "curve evaluated at exact band centres; residential day uses factor 2 (the \
                   standard allows 2–4); factors unverified against the primary text"
                .into(),
        })
        .collect()
}
