//! Track irregularity excitation as the model takes it (§2.1, Eqs. 8–9): the spectrum, the FRA
//! class and constants, the synthesised wavelength band, N_R, the phase model and the RNG seed.
//! Plain SI data; `config::irregularity` reads and checks it.

/// Per-wheel phase model for the random-phase synthesis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhaseModel {
    /// Independent phase per wheel and component (Eq. 8 as written).
    Independent,
    /// One phase per rail and component, lagged by Ω·y_k per wheel.
    SameRail,
}

/// One measured roughness band: a one-third-octave wavelength band (ISO 3095 / EN 15610),
/// its centre wavelength (snapped to the exact band centre) and level in dB re 1 µm.
#[derive(Debug, Clone, PartialEq)]
pub struct RoughnessBand {
    /// Band centre wavelength, m.
    pub wavelength_m: f64,
    /// Level 20·lg(r_rms/1 µm), dB re 1 µm.
    pub level_db: f64,
}

/// Track irregularity. `spectrum` selects: `fra_vertical` (S_v = k·A_v·Ω_c²/(Ω²(Ω² + Ω_c²)),
/// the class and constants below, m²/(rad/m), one-sided), `german_low` / `german_high`
/// (track-model §2.3), `measured` (the `measured_roughness` bands only) or `combined`
/// (`long_wave` above `switch_wavelength_m`, the measured roughness below).
#[derive(Debug, Clone, PartialEq)]
pub struct Irregularity {
    /// Spectrum name: `fra_vertical`, `german_low`, `german_high`, `measured` or `combined`.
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
    pub phase_model: PhaseModel,
    /// RNG seed for the random phases (reproducibility).
    pub seed: u64,
    /// Long-wave spectrum of `combined`: `fra_vertical` (default), `german_low` or `german_high`.
    pub long_wave: Option<String>,
    /// Switch-over wavelength of `combined`, m: long-wave spectrum above, measured below.
    pub switch_wavelength_m: Option<f64>,
    /// Measured short-wave roughness (for `measured` and `combined`).
    pub measured_roughness: Vec<RoughnessBand>,
}
