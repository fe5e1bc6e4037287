//! The vibration-criteria catalogue and the assessment of measured levels against it.
//!
//! Owns the limit values of every supported standard, each under a stable id, and the pure
//! comparison of a [`BandSpectrum`](crate::dsp::BandSpectrum) (plus caller-computed single
//! numbers: VLz, JGJ VLmax, VdB, Z level) with one criterion. It computes no weighted levels
//! itself (that is `dsp`) and does no IO. Families, one file each:
//! * `vc`: VC-A…VC-G and extensions VC-H…VC-M (metric set), per-band velocity;
//! * `iso2631`: legacy ISO 2631-2:1989 building curves (withdrawn), per-band acceleration;
//! * `gb10070`: GB 10070-88 VLz zone limits, day/night;
//! * `jgjt170`: JGJ/T 170-2009 Table 4.0.1 VLmax limits, day/night;
//! * `gb50355`: GB/T 50355-2018 per-band limits (dB re 1e-6 m/s²) and Z levels;
//! * `fta`: US FTA general-assessment VdB limits.
//!
//! Notes on the values:
//!
//! * VC curves use the metric set: VC-A = 50 µm/s, halving per letter (25, 12.5, 6.25, 3.125, …).
//!   The curves were defined in µin/s (VC-A = 2000 µin/s = 50.8 µm/s, i.e. 66.0 against
//!   65.9 VdB).
//! * Legacy ISO 2631-2:1989 building curves (withdrawn; labelled so): operating theatre ×1,
//!   residential night ×1.4, residential day ×2 (the low end of the 2–4 range), office ×4,
//!   workshop ×8 of the z base curve.
//! * GB/T 50355-2018: bedroom day level 1, night −3 dB, level 2 +5 dB; living room; Z levels.
//!   FTA categories 1–3 in VdB (frequent / occasional / infrequent; the occasional column comes
//!   from secondary copies and is marked unverified).
//! * Assessment per event: the margin per band in dB (limit − level; positive is below the
//!   limit), the worst band, pass / warning / fail (or not assessed, with the reason), whether
//!   unresolved bands were involved, and the strictest VC class met. When the recording's rate
//!   cuts the VC range short (a 100 Hz recording ends at the 40 Hz band) the class is labelled
//!   with the range covered, e.g. `VC-B (1–40 Hz)`. The default warning margin is 3 dB below the
//!   limit (site key `criteria.default_warning_margin_db`, per assignment `warning_margin_db`).

pub mod assess;
pub mod criterion;
pub mod fta;
pub mod gb10070;
pub mod gb50355;
pub mod iso2631;
pub mod jgjt170;
pub mod vc;

pub use assess::{
    assess, strictest_vc_class, vc_class_coverage, Assessment, BandAssessment, LevelAssessment,
    Measured, Status, VcCoverage,
};
pub use criterion::{BandLimit, Criterion, CriterionKind, LevelQuantity};

/// Every supported criterion, sorted by id (deterministic).
pub fn catalog() -> Vec<Criterion> {
    let mut all = vc::curves();
    all.extend(iso2631::curves());
    all.extend(gb10070::criteria());
    all.extend(jgjt170::criteria());
    all.extend(gb50355::criteria());
    all.extend(fta::criteria());
    all.sort_by(|a, b| a.id.cmp(&b.id));
    all
}

/// The criterion with this id, if any.
pub fn find(id: &str) -> Option<Criterion> {
    catalog().into_iter().find(|c| c.id == id)
}
