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
