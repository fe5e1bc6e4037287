//! Track irregularity (track-model §2, paper §2.1 Eqs. 8–9): one-sided spatial spectra S(Ω) in
//! m²/(rad/m) over Ω = 2π/λ in rad/m (σ² = ∫₀^∞ S dΩ), their combination, the temporal PSD at
//! a train speed, one-third-octave band levels, and seeded random-phase synthesis. Pure: no IO,
//! no clock; deterministic for a given seed.
//!
//! Files, one concept each:
//! * `spectrum`: the [`Spectrum`] trait and the [`SpectrumModel`] enum.
//! * `fra`: FRA vertical profile classes 1–6 (A in cm²·rad/m, ×1e-4 to m², k = 0.25).
//! * `german`: German low/high-interference vertical profile.
//! * `measured`: measured roughness from 1/3-octave wavelength-band levels (dB re 1 µm).
//! * `srni`: parser of the SBB Niederwangen `SRni.csv` text.
//! * `combined`: long-wave spectrum above, short-wave below a switch-over wavelength.
//! * `correction`: a calibrated ΔL_R(λ) applied to a spectrum ([`RoughnessCorrection`]).
//! * `temporal`: S_t(f) = (2π/v)·S(2πf/v) and S_t(ω) = S(ω/v)/v.
//! * `bands`: wavelength bands, band levels, RMS per frequency band at speed v.
//! * `quadrature`: ∫S dΩ, split at discontinuities.
//! * `synthesis`: Eq. 8–9 components, phase models, wheel profiles and amplitudes.
//! * `from_site`: conversions from `model::site::Irregularity` (the site description).
//! * `error`: [`IrregularityError`].
//!
//! Selection in the site (`[model.irregularity].spectrum`): `fra_vertical` (class 1–6, the
//! constants checked against the table), `german_low`, `german_high`, `measured`
//! (`[[model.irregularity.measured_roughness]]` bands `wavelength_m`, `level_db` re 1 µm,
//! ISO 3095 / EN 15610) or `combined` (`long_wave`, default `fra_vertical`, above
//! `switch_wavelength_m`, measured below). Bad values are errors naming the key. The measured
//! path is tested on the SBB Niederwangen data (band levels round trip within 0.01 dB), the FRA
//! synthesis against its variance Σ S ΔΩ (1 %).

mod bands;
mod combined;
mod correction;
mod error;
mod fra;
mod from_site;
mod german;
mod measured;
mod quadrature;
mod spectrum;
mod srni;
mod synthesis;
mod temporal;

pub use bands::{
    frequency_band_rms, frequency_band_rms_m, level_to_rms_m, mean_square_m2,
    rms_over_wavelengths_m, rms_to_level_db, wavelength_band_level_db, wavelength_band_levels,
    BandLevel, WavelengthBand, ROUGHNESS_REF_M,
};
pub use combined::Combined;
pub use correction::RoughnessCorrection;
pub use error::IrregularityError;
pub use fra::{
    fra_class_row, FraClassRow, FraVertical, CM2_TO_M2, FRA_K, FRA_MAX_WAVELENGTH_M,
    FRA_MIN_WAVELENGTH_M, FRA_TABLE,
};
pub use from_site::SynthesisSettings;
pub use german::{GermanLevel, GermanVertical, GERMAN_OMEGA_C_RAD_M, GERMAN_OMEGA_R_RAD_M};
pub use measured::MeasuredRoughness;
pub use spectrum::{Spectrum, SpectrumModel};
pub use srni::{parse_srni_csv, RoughnessRecord};
pub use synthesis::{Components, PhaseModel, Profile, Rail, SynthesisBand, Wheel, WheelProfiles};
pub use temporal::TemporalPsd;
