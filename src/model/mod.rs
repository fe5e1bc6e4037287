//! The physics prediction model of the reference paper (pure: no IO, no `.await`, no clock;
//! deterministic for given parameters and seed).
//!
//! Conventions (track-model reference §1, kept everywhere in `model`): SI units; time factor
//! e^{+iωt}; forward transform F(ω) = ∫f(t)e^{−iωt}dt; a unit load moving at speed v with
//! excitation frequency ω_F is the spatial harmonic (1/v)·e^{−iβ(y−y0)} at response frequency ω,
//! with Floquet wavenumber β = (ω − ω_F)/v; hysteretic loss factors use sgn(ω); contact force
//! positive in compression, wheel displacement positive downward, rail displacement positive
//! downward under a positive force, positive roughness is a dip in the rail.
//!
//! * `site`: the physical description of a site the model takes (soil, tunnel, FE settings,
//!   train, track, slab variants, irregularity, piles), plain SI data without serde.
//! * `irregularity`: track irregularity spectra (FRA, German, measured roughness), their
//!   combination, temporal PSD at speed v, and seeded synthesis (paper Eqs. 8–9).
//! * `vehicle`: the multi-body car and the six-car train as receptances at the wheels.
//! * `track`: rails on discrete fasteners, the Kirchhoff slab on steel springs, the Floquet cell,
//!   moving receptances, wheel–rail coupling (Eq. 14) and support forces (Eqs. 15–17).
//! * `passage`, `source_term`, `source_term_swept`: one train passage composed of the three (the
//!   reference solver, and `passage::reduced` from one β sweep per line), and the band-wise
//!   source term (reference and fast).
//! * `sim`: the site simulator's pure generators (timetable, ambient noise, resampling).
//! * `chain`: the full chain — transfer table from the ground model, coupling with the
//!   support forces, receiver predictions.
//! * `bandgap`: band structure of the periodic row-pile lattice (§4.2–4.3).

pub mod bandgap;
pub mod chain;
pub mod ground;
pub mod irregularity;
pub mod passage;
pub mod sim;
pub mod site;
pub mod source_term;
pub mod source_term_swept;
pub mod track;
pub mod vehicle;

/// Complex double, the model's scalar for frequency-domain quantities.
pub type C64 = num_complex::Complex64;
