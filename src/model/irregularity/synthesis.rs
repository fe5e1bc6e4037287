//! Random-phase synthesis of irregularity profiles (paper Eqs. 8–9, track-model §2.5).
//!
//! The wavenumber band [Ω₁, Ω_NR] = [2π/λ_max, 2π/λ_min] is split into N_R equal
//! sub-intervals of width ΔΩ; Ω_F are their midpoints. Wheel k sees (Eq. 8)
//!
//! r_k(s) = Σ_F a_F·cos(Ω_F·s + θ_Fk),   a_F = √(2·S(Ω_F)·ΔΩ)  (m),
//!
//! with s = y − y_k the distance the wheel has travelled from its initial coordinate y_k (so in
//! time s = vt and ω_F = vΩ_F). Each component has variance a_F²/2 = S(Ω_F)ΔΩ, so the variance
//! of every realisation is Σ_F S(Ω_F)·ΔΩ. The complex amplitude at +ω_F (Eq. 9, time factor
//! e^{+iωt}) is ū_Fk = ½·a_F·e^{iθ_Fk}; at −ω_F it is the conjugate.
//!
//! Phase models:
//! * [`PhaseModel::IndependentPerWheel`] (the paper): θ_Fk uniform on [0, 2π), independent for
//!   every wheel and component. The wheels are uncorrelated.
//! * [`PhaseModel::PerRail`]: one profile r_rail(y) = Σ a_F cos(Ω_F·y + θ_F,rail) per rail; wheel
//!   k sees r_rail(y_k + s), i.e. θ_Fk = θ_F,rail + Ω_F·y_k. A wheel trailing another on the same
//!   rail by a = y_j − y_k sees the same profile delayed by a/v: ū_Fk = ū_Fj·e^{−iω_F·a/v}.
//!   Left and right rails have independent phases.
//!
//! Randomness: ChaCha8 seeded with `seed`; wheel k draws its phases from stream k, rail r from
//! stream 2⁶³ + r (0 = left, 1 = right), component by component, so a wheel's phases do not
//! depend on how many wheels there are.

use super::bands::check_wavelength_range;
use super::error::IrregularityError;
use super::spectrum::Spectrum;
use crate::model::C64;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

/// The synthesised wavelength band and the number of components N_R.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthesisBand {
    wavelength_min_m: f64,
    wavelength_max_m: f64,
    n_components: usize,
}

impl SynthesisBand {
    /// Wavelengths `wavelength_min_m` < `wavelength_max_m` (m), `n_components` ≥ 1.
    pub fn new(
        wavelength_min_m: f64,
        wavelength_max_m: f64,
        n_components: usize,
    ) -> Result<SynthesisBand, IrregularityError> {
        check_wavelength_range(wavelength_min_m, wavelength_max_m)?;
        if n_components == 0 {
            return Err(IrregularityError::NoComponents { n: n_components });
        }
        Ok(SynthesisBand { wavelength_min_m, wavelength_max_m, n_components })
    }
    /// The band covering frequencies `f_min_hz`..`f_max_hz` at `speed_m_s` (λ = v/f).
    pub fn for_frequencies(
        f_min_hz: f64,
        f_max_hz: f64,
        speed_m_s: f64,
        n_components: usize,
    ) -> Result<SynthesisBand, IrregularityError> {
        let v = super::error::speed(speed_m_s)?;
        super::error::positive("f_min_hz", f_min_hz)?;
        super::error::positive("f_max_hz", f_max_hz)?;
        SynthesisBand::new(v / f_max_hz, v / f_min_hz, n_components)
    }
    /// Shortest wavelength, m.
    pub fn wavelength_min_m(&self) -> f64 {
        self.wavelength_min_m
    }
    /// Longest wavelength, m.
    pub fn wavelength_max_m(&self) -> f64 {
        self.wavelength_max_m
    }
    /// N_R.
    pub fn n_components(&self) -> usize {
        self.n_components
    }
    /// Ω₁ = 2π/λ_max, rad/m (lower band edge).
    pub fn omega_lo_rad_m(&self) -> f64 {
        TAU / self.wavelength_max_m
    }
    /// Ω_NR = 2π/λ_min, rad/m (upper band edge).
    pub fn omega_hi_rad_m(&self) -> f64 {
        TAU / self.wavelength_min_m
    }
    /// ΔΩ = (Ω_NR − Ω₁)/N_R, rad/m.
    pub fn delta_omega_rad_m(&self) -> f64 {
        (self.omega_hi_rad_m() - self.omega_lo_rad_m()) / self.n_components as f64
    }
    /// Midpoints Ω_F = Ω₁ + (F − ½)·ΔΩ, F = 1..N_R, rad/m.
    pub fn omegas_rad_m(&self) -> Vec<f64> {
        let (lo, d) = (self.omega_lo_rad_m(), self.delta_omega_rad_m());
        (0..self.n_components).map(|i| lo + (i as f64 + 0.5) * d).collect()
    }
}

/// The deterministic part of Eq. 8: wavenumbers Ω_F and amplitudes a_F = √(2 S(Ω_F) ΔΩ).
#[derive(Debug, Clone, PartialEq)]
pub struct Components {
    omega_rad_m: Vec<f64>,
    amplitude_m: Vec<f64>,
    delta_omega_rad_m: f64,
}

impl Components {
    /// Samples `spectrum` at the midpoints of `band`.
    pub fn new(spectrum: &dyn Spectrum, band: &SynthesisBand) -> Components {
        let d = band.delta_omega_rad_m();
        let omega_rad_m = band.omegas_rad_m();
        let amplitude_m = omega_rad_m.iter().map(|&w| (2.0 * spectrum.psd(w) * d).sqrt()).collect();
        Components { omega_rad_m, amplitude_m, delta_omega_rad_m: d }
    }
    /// Ω_F, rad/m.
    pub fn omega_rad_m(&self) -> &[f64] {
        &self.omega_rad_m
    }
    /// a_F = √(2 S(Ω_F) ΔΩ), m.
    pub fn amplitude_m(&self) -> &[f64] {
        &self.amplitude_m
    }
    /// ΔΩ, rad/m.
    pub fn delta_omega_rad_m(&self) -> f64 {
        self.delta_omega_rad_m
    }
    /// N_R.
    pub fn len(&self) -> usize {
        self.omega_rad_m.len()
    }
    /// True for no components.
    pub fn is_empty(&self) -> bool {
        self.omega_rad_m.is_empty()
    }
    /// Variance of every realisation, Σ S(Ω_F)·ΔΩ = Σ a_F²/2, m².
    pub fn variance_m2(&self) -> f64 {
        self.amplitude_m.iter().map(|a| 0.5 * a * a).sum()
    }
    /// One random-phase profile r(y) = Σ a_F cos(Ω_F y + θ_F) with the phases of ChaCha8
    /// `seed`, stream `stream`.
    pub fn profile(&self, seed: u64, stream: u64) -> Profile {
        Profile { components: self.clone(), phase_rad: draw_phases(seed, stream, self.len()) }
    }
    /// The profiles the wheels see under `phase_model`, phases from `seed`. `wheels[k]` is wheel
    /// k (the paper's wheel index); the number of wheels is `wheels.len()`.
    pub fn wheel_profiles(
        &self,
        wheels: &[Wheel],
        phase_model: PhaseModel,
        seed: u64,
    ) -> WheelProfiles {
        let n = self.len();
        let (phases, rails) = match phase_model {
            PhaseModel::IndependentPerWheel => {
                ((0..wheels.len()).map(|k| draw_phases(seed, k as u64, n)).collect(), None)
            }
            PhaseModel::PerRail => {
                let rails =
                    [draw_phases(seed, RAIL_STREAM, n), draw_phases(seed, RAIL_STREAM + 1, n)];
                let phases = wheels
                    .iter()
                    .map(|w| {
                        rails[w.rail.index()]
                            .iter()
                            .zip(&self.omega_rad_m)
                            .map(|(t, o)| (t + o * w.y0_m).rem_euclid(TAU))
                            .collect()
                    })
                    .collect();
                (phases, Some(rails))
            }
        };
        WheelProfiles {
            components: self.clone(),
            wheels: wheels.to_vec(),
            phase_model,
            phases,
            rail_phases: rails,
        }
    }
}

const RAIL_STREAM: u64 = 1 << 63;

fn draw_phases(seed: u64, stream: u64, n: usize) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    (0..n).map(|_| rng.gen::<f64>() * TAU).collect()
}

/// How the random phases of different wheels relate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhaseModel {
    /// Independent phases per wheel (Eq. 8 as written): wheels uncorrelated.
    IndependentPerWheel,
    /// One profile per rail: wheel k sees the rail profile at y_k + s (same profile delayed).
    PerRail,
}

/// A rail of the track.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rail {
    /// Left rail (the paper's L).
    Left,
    /// Right rail (the paper's R).
    Right,
}

impl Rail {
    fn index(self) -> usize {
        match self {
            Rail::Left => 0,
            Rail::Right => 1,
        }
    }
}

/// A wheel–rail contact: its rail and its initial coordinate y_k along the track (m, fixed
/// frame, the train moving towards +y, so trailing wheels have smaller y_k).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Rail the wheel runs on.
    pub rail: Rail,
    /// Initial coordinate y_k, m.
    pub y0_m: f64,
}

/// One realised profile r(x) = Σ a_F cos(Ω_F x + θ_F), m.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    components: Components,
    phase_rad: Vec<f64>,
}

impl Profile {
    /// r(x) in m at `x_m` (m).
    pub fn at(&self, x_m: f64) -> f64 {
        self.components
            .omega_rad_m
            .iter()
            .zip(&self.components.amplitude_m)
            .zip(&self.phase_rad)
            .map(|((o, a), t)| a * (o * x_m + t).cos())
            .sum()
    }
    /// r at x₀ + i·dx, i = 0..n, m (phasor recurrence, re-anchored every 256 samples).
    pub fn sample(&self, x0_m: f64, dx_m: f64, n: usize) -> Vec<f64> {
        let c = &self.components;
        let step: Vec<C64> = c.omega_rad_m.iter().map(|o| C64::from_polar(1.0, o * dx_m)).collect();
        let mut out = Vec::with_capacity(n);
        let mut z: Vec<C64> = Vec::new();
        for i in 0..n {
            if i % 256 == 0 {
                let x = x0_m + i as f64 * dx_m;
                z = c
                    .omega_rad_m
                    .iter()
                    .zip(&c.amplitude_m)
                    .zip(&self.phase_rad)
                    .map(|((o, a), t)| C64::from_polar(*a, o * x + t))
                    .collect();
            }
            out.push(z.iter().map(|v| v.re).sum());
            for (v, s) in z.iter_mut().zip(&step) {
                *v *= s;
            }
        }
        out
    }
    /// The phases θ_F, rad.
    pub fn phase_rad(&self) -> &[f64] {
        &self.phase_rad
    }
    /// The components.
    pub fn components(&self) -> &Components {
        &self.components
    }
}

/// The profiles seen by a set of wheels, and their frequency-domain amplitudes (Eq. 9–10).
#[derive(Debug, Clone, PartialEq)]
pub struct WheelProfiles {
    components: Components,
    wheels: Vec<Wheel>,
    phase_model: PhaseModel,
    /// θ_Fk per wheel, rad.
    phases: Vec<Vec<f64>>,
    /// θ_F per rail (left, right) for `PerRail`.
    rail_phases: Option<[Vec<f64>; 2]>,
}

impl WheelProfiles {
    /// Number of wheels.
    pub fn n_wheels(&self) -> usize {
        self.wheels.len()
    }
    /// The wheels.
    pub fn wheels(&self) -> &[Wheel] {
        &self.wheels
    }
    /// The phase model.
    pub fn phase_model(&self) -> PhaseModel {
        self.phase_model
    }
    /// The components.
    pub fn components(&self) -> &Components {
        &self.components
    }
    /// Eq. 8 phases θ_Fk of wheel `k`, rad.
    pub fn phases_rad(&self, k: usize) -> Result<&[f64], IrregularityError> {
        self.phases.get(k).map(Vec::as_slice).ok_or(IrregularityError::IndexOutOfRange {
            name: "wheel",
            index: k,
            count: self.wheels.len(),
        })
    }
    /// The profile wheel `k` sees as a function of the distance travelled s = y − y_k (m).
    pub fn wheel_profile(&self, k: usize) -> Result<Profile, IrregularityError> {
        Ok(Profile { components: self.components.clone(), phase_rad: self.phases_rad(k)?.to_vec() })
    }
    /// r_k at time `t_s` (s) for a train at `speed_m_s`: r_k(s = v·t), m.
    pub fn displacement_at_time_m(
        &self,
        k: usize,
        t_s: f64,
        speed_m_s: f64,
    ) -> Result<f64, IrregularityError> {
        let v = super::error::speed(speed_m_s)?;
        Ok(self.wheel_profile(k)?.at(v * t_s))
    }
    /// For `PerRail`: the rail's profile r_rail(y) in track coordinate y (m); `None` for
    /// independent phases.
    pub fn rail_profile(&self, rail: Rail) -> Option<Profile> {
        self.rail_phases.as_ref().map(|r| Profile {
            components: self.components.clone(),
            phase_rad: r[rail.index()].clone(),
        })
    }
    /// Excitation angular frequency ω_F = v·Ω_F of component `f` (0-based), rad/s.
    pub fn excitation_rad_s(&self, f: usize, speed_m_s: f64) -> Result<f64, IrregularityError> {
        let v = super::error::speed(speed_m_s)?;
        let o = self.component_omega(f)?;
        Ok(v * o)
    }
    /// Eq. 9–10: complex roughness amplitudes ū_Fk = ½·a_F·e^{iθ_Fk} (m) of component `f`
    /// (0-based) at +ω_F for every wheel, in wheel order. At −ω_F take the conjugates. For
    /// `PerRail`, ū_Fk = ½·a_F·e^{iθ_F,rail}·e^{iΩ_F·y_k}: relative to a wheel j on the same rail
    /// this is the delay factor e^{−iω_F·(y_j − y_k)/v}.
    pub fn amplitudes(&self, f: usize) -> Result<Vec<C64>, IrregularityError> {
        self.component_omega(f)?;
        let half = 0.5 * self.components.amplitude_m[f];
        Ok(self.phases.iter().map(|p| C64::from_polar(half, p[f])).collect())
    }
    fn component_omega(&self, f: usize) -> Result<f64, IrregularityError> {
        self.components.omega_rad_m.get(f).copied().ok_or(IrregularityError::IndexOutOfRange {
            name: "component",
            index: f,
            count: self.components.len(),
        })
    }
}
