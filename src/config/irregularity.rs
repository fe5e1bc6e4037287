//! Track irregularity excitation (§2.1, Eqs. 8–9): the FRA PSD class, its constants, the
//! synthesised wavelength band, the number of components, the phase model and the RNG seed.
//!
//! The raw serde schema (`Raw*`, unknown keys denied), converted into `model::site` and checked
//! by `Site::load`. The paper gives only
//! "the sixth order spectrum of the US track spectrum"; the band [Ω1, Ω_NR], N_R and the seed are
//! not stated and are parameters here (track-model §2, §7.5).

use super::problem::Checker;
use crate::model::site::{Irregularity, PhaseModel, RoughnessBand};
use serde::Deserialize;

/// The FRA fits are defined for 1.524–304.8 m (track-model §2.1); shorter is extrapolation.
pub const FRA_MIN_WAVELENGTH_M: f64 = 1.524;

/// Per-wheel phase model for the random-phase synthesis.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RawPhaseModel {
    /// Independent phase per wheel and component (Eq. 8 as written).
    Independent,
    /// One phase per rail and component, lagged by Ω·y_k per wheel.
    SameRail,
}

/// The spectra `spectrum` may name.
pub const SPECTRA: [&str; 5] =
    ["fra_vertical", "german_low", "german_high", "measured", "combined"];
/// The spectra `long_wave` (of `combined`) may name.
pub const LONG_WAVE_SPECTRA: [&str; 3] = ["fra_vertical", "german_low", "german_high"];

/// One measured roughness band: a one-third-octave wavelength band (ISO 3095 / EN 15610),
/// its centre wavelength (snapped to the exact band centre) and level in dB re 1 µm.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRoughnessBand {
    /// Band centre wavelength, m.
    pub wavelength_m: f64,
    /// Level 20·lg(r_rms/1 µm), dB re 1 µm.
    pub level_db: f64,
}

/// Track irregularity. `spectrum` selects: `fra_vertical` (S_v = k·A_v·Ω_c²/(Ω²(Ω² + Ω_c²)),
/// the class and constants below, m²/(rad/m), one-sided), `german_low` / `german_high`
/// (track-model §2.3), `measured` (the `measured_roughness` bands only) or `combined`
/// (`long_wave` above `switch_wavelength_m`, the measured roughness below).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawIrregularity {
    /// Spectrum name, one of [`SPECTRA`].
    pub spectrum: String,
    /// FRA class (1–6); 6 in the paper.
    pub fra_class: u32,
    /// Scale factor k (0.25 in the FRA form).
    pub k: f64,
    /// Roughness constant A_v, m²·rad/m (class 6: 0.0339 cm²·rad/m = 3.39e-6).
    pub a_v_m2_rad_m: f64,
    /// Cut-off wavenumber Ω_c, rad/m.
    pub omega_c_rad_m: f64,
    /// Shortest synthesised wavelength, m.
    pub wavelength_min_m: f64,
    /// Longest synthesised wavelength, m.
    pub wavelength_max_m: f64,
    /// Number of equal sub-intervals N_R.
    pub n_components: u32,
    /// Phase model.
    pub phase_model: RawPhaseModel,
    /// RNG seed for the random phases (reproducibility).
    pub seed: u64,
    /// Long-wave spectrum of `combined`, one of [`LONG_WAVE_SPECTRA`] (default `fra_vertical`).
    #[serde(default)]
    pub long_wave: Option<String>,
    /// Switch-over wavelength of `combined`, m: long-wave spectrum above, measured below.
    #[serde(default)]
    pub switch_wavelength_m: Option<f64>,
    /// Measured short-wave roughness (for `measured` and `combined`).
    #[serde(default)]
    pub measured_roughness: Vec<RawRoughnessBand>,
}

pub(crate) fn check_irregularity(r: &Irregularity, ck: &mut Checker) {
    let p = "model.irregularity";
    ck.one_of(&format!("{p}.spectrum"), &r.spectrum, &SPECTRA);
    let needs_measured = r.spectrum == "measured" || r.spectrum == "combined";
    if needs_measured && r.measured_roughness.is_empty() {
        ck.err(
            &format!("{p}.measured_roughness"),
            format!("spectrum `{}` needs at least one measured roughness band", r.spectrum),
        );
    }
    for (i, b) in r.measured_roughness.iter().enumerate() {
        ck.positive(&format!("{p}.measured_roughness[{i}].wavelength_m"), b.wavelength_m);
        if !b.level_db.is_finite() {
            ck.err(&format!("{p}.measured_roughness[{i}].level_db"), "must be finite");
        }
    }
    if r.spectrum == "combined" {
        match r.switch_wavelength_m {
            Some(l) => ck.positive(&format!("{p}.switch_wavelength_m"), l),
            None => ck.err(&format!("{p}.switch_wavelength_m"), "required by spectrum `combined`"),
        }
        if let Some(l) = &r.long_wave {
            ck.one_of(&format!("{p}.long_wave"), l, &LONG_WAVE_SPECTRA);
        }
    }
    if !(1..=6).contains(&r.fra_class) {
        ck.err(&format!("{p}.fra_class"), format!("{} is not an FRA class 1–6", r.fra_class));
    }
    ck.positive(&format!("{p}.k"), r.k);
    ck.positive(&format!("{p}.a_v_m2_rad_m"), r.a_v_m2_rad_m);
    ck.positive(&format!("{p}.omega_c_rad_m"), r.omega_c_rad_m);
    ck.positive(&format!("{p}.wavelength_min_m"), r.wavelength_min_m);
    ck.greater(
        &format!("{p}.wavelength_max_m"),
        r.wavelength_max_m,
        r.wavelength_min_m,
        "must exceed wavelength_min_m",
    );
    if r.n_components == 0 {
        ck.err(&format!("{p}.n_components"), "must be at least 1");
    }
    if r.wavelength_min_m < FRA_MIN_WAVELENGTH_M {
        ck.warn(
            &format!("{p}.wavelength_min_m"),
            format!(
                "{} m is below the FRA validity limit {FRA_MIN_WAVELENGTH_M} m: the spectrum is \
                 extrapolated (calibrate a per-band roughness correction)",
                r.wavelength_min_m
            ),
        );
    }
}

impl From<RawPhaseModel> for PhaseModel {
    fn from(r: RawPhaseModel) -> PhaseModel {
        match r {
            RawPhaseModel::Independent => PhaseModel::Independent,
            RawPhaseModel::SameRail => PhaseModel::SameRail,
        }
    }
}

impl From<RawRoughnessBand> for RoughnessBand {
    fn from(r: RawRoughnessBand) -> RoughnessBand {
        RoughnessBand { wavelength_m: r.wavelength_m, level_db: r.level_db }
    }
}

impl From<RawIrregularity> for Irregularity {
    fn from(r: RawIrregularity) -> Irregularity {
        Irregularity {
            spectrum: r.spectrum,
            fra_class: r.fra_class,
            k: r.k,
            a_v_m2_rad_m: r.a_v_m2_rad_m,
            omega_c_rad_m: r.omega_c_rad_m,
            wavelength_min_m: r.wavelength_min_m,
            wavelength_max_m: r.wavelength_max_m,
            n_components: r.n_components,
            phase_model: r.phase_model.into(),
            seed: r.seed,
            long_wave: r.long_wave,
            switch_wavelength_m: r.switch_wavelength_m,
            measured_roughness: r.measured_roughness.into_iter().map(Into::into).collect(),
        }
    }
}
