//! The VC (vibration criterion) curves VC-A … VC-G and their extensions VC-H … VC-M.
//!
//! Each curve is a flat RMS velocity limit in every 1/3-octave band from 1 to 80 Hz nominal
//! (n = 0…19), per IEST-RP-CC012 and Amick et al. (2005) (signal-and-criteria §5.1).
//!
//! **Units choice: the metric set.** VC-A = 50 µm/s, halving per letter (25, 12.5, 6.25, 3.125,
//! 1.5625, 0.78125, … µm/s down to VC-M = 50/2¹² µm/s). The original curves were defined in
//! µin/s (VC-A = 2000 µin/s = 50.8 µm/s, i.e. 66.0 VdB); the metric values are 1.6 % (0.14 dB)
//! stricter (VC-A = 65.9 VdB). The metric set is what current IEST/ASHRAE tables print and what
//! Chinese practice (the site's context) quotes. The historic 4–8 Hz constant-acceleration
//! segment of the original VC-A/B is not modelled. Pure; no IO.

use super::criterion::{BandLimit, Criterion, CriterionKind};

/// VC-A limit: 50 µm/s RMS per band (metric set).
pub const VC_A_M_PER_S: f64 = 50e-6;

/// The letters A…M in strictness order (A loosest).
pub const VC_LETTERS: [char; 13] =
    ['a', 'b', 'c', 'd', 'e', 'f', 'g', 'h', 'i', 'j', 'k', 'l', 'm'];

/// Band numbers covered by every VC curve: 1–80 Hz nominal.
pub const VC_BANDS: std::ops::RangeInclusive<i32> = 0..=19;

/// The flat velocity limit of curve `letter_idx` (0 = VC-A), m/s.
pub fn vc_limit_m_per_s(letter_idx: usize) -> f64 {
    VC_A_M_PER_S / 2f64.powi(letter_idx as i32)
}

/// The VC id for a letter index, e.g. 3 → `vc-d`.
///
/// # Panics
/// If `letter_idx` ≥ 13 (there is no curve beyond VC-M); callers iterate `0..VC_LETTERS.len()`.
pub fn vc_id(letter_idx: usize) -> String {
    format!("vc-{}", VC_LETTERS[letter_idx])
}

/// All thirteen VC curves, VC-A first.
pub fn curves() -> Vec<Criterion> {
    VC_LETTERS
        .iter()
        .enumerate()
        .map(|(i, letter)| {
            let v = vc_limit_m_per_s(i);
            let upper = letter.to_ascii_uppercase();
            let extension = i >= 7;
            Criterion {
                id: vc_id(i),
                title: format!("VC-{upper}: {:.5} µm/s RMS per 1/3-octave band, 1–80 Hz", v * 1e6),
                standard: if extension {
                    "VC curve extension (halving per letter; Controlled Environments 2018)".into()
                } else {
                    "IEST-RP-CC012 / Amick et al. 2005 VC curves".into()
                },
                withdrawn: false,
                kind: CriterionKind::BandVelocity {
                    limits: VC_BANDS.map(|n| BandLimit::new(n, v)).collect(),
                },
                note: "metric set (VC-A = 50 µm/s, halving per letter); the original curves were \
                       in µin/s (2000 µin/s = 50.8 µm/s)"
                    .into(),
            }
        })
        .collect()
}
