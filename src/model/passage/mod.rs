//! One train passage through the coupled model: the six-car train (`vehicle`), the track
//! irregularity (`irregularity`) and the track (`track`) composed into wheel–rail forces
//! (Eq. 14) and support forces (Eqs. 15–17), plus their 1/3-octave band levels.
//!
//! Owns the choice of excitation lines: per 1/3-octave band of the requested range,
//! `lines_per_band` irregularity components at the band's wavelengths (λ = v/f), each with the
//! amplitude √(2S(Ω)ΔΩ) of its share of the band, so every band is represented however coarse
//! the line count (a single linear Ω grid would starve the low bands). Band b's phases use the
//! seed `seed + b`, so adding bands does not change the others. Pure and deterministic.
//!
//! Band levels of the support forces are the energetic mean over the reported supports of the
//! mean-square force in the band over the record (period T = 1/Δf), in dB re 1 N:
//! ⟨f²⟩_band = 2·Σ_{k ∈ band} |Δf·X_k|² (one-sided Fourier-series power).

use super::irregularity::{
    Components, IrregularityError, PhaseModel, Rail, RoughnessCorrection, Spectrum, SpectrumModel,
    SynthesisBand, SynthesisSettings, Wheel as IrrWheel,
};
pub mod reduced;

pub use reduced::ReducedOptions;

use super::track::{
    FrequencyGrid, RailSide, Support, SupportForces, SupportKind, SupportOptions, TrackError,
    TrackModel, TrackParams, TrackWindow, Wheel, WheelForces,
};
use super::vehicle::{self, TrainModel, VehicleError};
use super::C64;
use crate::dsp::octave::Band;
use crate::model::site::ModelSite;
use faer::Mat;
use std::f64::consts::PI;

/// Errors of a passage: the stage that failed, with its own error.
#[derive(Debug, thiserror::Error)]
pub enum PassageError {
    #[error("track: {0}")]
    Track(#[from] TrackError),
    #[error("vehicle: {0}")]
    Vehicle(#[from] VehicleError),
    #[error("irregularity: {0}")]
    Irregularity(#[from] IrregularityError),
    #[error("{key}: {reason}")]
    Invalid { key: &'static str, reason: String },
}

/// Which track the passage runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrackVariant {
    /// Ordinary track as the paper models it: the slab on springs 10⁴ × stiffer than the
    /// fasteners (the CFST geometry); support forces are the fastener forces.
    Ordinary,
    /// A floating slab variant by its `model.fst[].id` (`cfst`, `sfst`); support forces are the
    /// steel-spring forces.
    Fst(&'static str),
}

impl TrackVariant {
    pub fn name(self) -> &'static str {
        match self {
            TrackVariant::Ordinary => "ordinary",
            TrackVariant::Fst(id) => id,
        }
    }
}

/// Settings of a passage. Defaults: 1–100 Hz (the paper's range), 2 lines per band, a 100 m
/// window centred on the receiver (the paper's ground model), Δf = 1/32 Hz (a 32 s record
/// covers the 114 m train plus the window at 15 m/s), β cut 2 rad/m.
#[derive(Debug, Clone, PartialEq)]
pub struct PassageOptions {
    /// Train speed, m/s (None: the site's).
    pub speed_m_s: Option<f64>,
    /// Nominal band range of the excitation, Hz.
    pub band_lo_hz: f64,
    pub band_hi_hz: f64,
    pub lines_per_band: usize,
    /// Half length of the support window, m.
    pub window_half_length_m: f64,
    pub df_hz: f64,
    /// Floquet wavenumbers above this are dropped from the support forces, rad/m.
    pub beta_cut_rad_m: f64,
    /// Seed of the phases (None: the site's).
    pub seed: Option<u64>,
    /// Include the static axle loads (the ω_F = 0 moving load) in the support forces. Off for
    /// the dynamic-only source term, which must scale with the irregularity.
    pub include_static_loads: bool,
    /// Override of the FRA safety factor k (None: the site's), e.g. to scale the irregularity.
    pub fra_k: Option<f64>,
    /// A calibrated correction of the irregularity PSD by wavelength (None: the site's
    /// spectrum as it is).
    pub roughness_correction: Option<RoughnessCorrection>,
    /// How the track is solved (default: the full reference).
    pub solver: PassageSolver,
}

/// How the track solves of a passage are done.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum PassageSolver {
    /// The reference: a cell solve at every node of the ᾱ quadrature of Eq. 14 (≈ 2 150 per
    /// line) and one per (ω_k, line) of the support forces.
    #[default]
    Full,
    /// One reduced β sweep per line serves Eq. 14 and the support forces ([`reduced`]):
    /// 192 cell solves per line, ≈ 10× cheaper.
    Reduced(ReducedOptions),
}

impl Default for PassageOptions {
    fn default() -> Self {
        PassageOptions {
            speed_m_s: None,
            band_lo_hz: 1.0,
            band_hi_hz: 100.0,
            lines_per_band: 2,
            window_half_length_m: 50.0,
            df_hz: 1.0 / 32.0,
            beta_cut_rad_m: 2.0,
            seed: None,
            include_static_loads: true,
            fra_k: None,
            roughness_correction: None,
            solver: PassageSolver::Full,
        }
    }
}

impl PassageSolver {
    /// Its name in JSON documents and truth records: "full" or "reduced".
    pub fn name(&self) -> &'static str {
        match self {
            PassageSolver::Full => "full",
            PassageSolver::Reduced(_) => "reduced",
        }
    }
}

impl PassageOptions {
    /// The band indices of the excitation range (`dsp::octave::Band::new(n)`), or an error
    /// naming the range when its ends are not nominal bands.
    pub fn band_indices(&self) -> Result<(i32, i32), PassageError> {
        crate::dsp::octave::band_range(self.band_lo_hz, self.band_hi_hz).ok_or_else(|| {
            PassageError::Invalid {
                key: "band range",
                reason: format!("{}–{} Hz are not nominal bands", self.band_lo_hz, self.band_hi_hz),
            }
        })
    }
}

/// The result of a passage.
#[derive(Debug, Clone)]
pub struct Passage {
    pub variant: TrackVariant,
    pub speed_m_s: f64,
    /// Slab-on-springs natural frequency (None for ordinary track), Hz.
    pub natural_frequency_hz: Option<f64>,
    /// Wheel positions at t = 0 (m) and rails, in force order.
    pub wheels: Vec<Wheel>,
    /// Excitation lines and the wheel–rail force amplitudes, N.
    pub wheel_forces: WheelForces,
    /// Irregularity amplitude per line (wheel 0), m, for plots.
    pub roughness_m: Vec<f64>,
    pub support: SupportForces,
    /// Support-force band levels, dB re 1 N, per band of the excitation range: the energetic
    /// mean over the supports in the window.
    pub support_force_bands: Vec<(Band, f64)>,
    /// Band levels of the total force the supports in the window pass to the base (the
    /// coherent sum of their spectra), dB re 1 N: comparable between ordinary track (fasteners)
    /// and FST (springs), hence the basis of the insertion loss.
    pub total_force_bands: Vec<(Band, f64)>,
}

fn side(s: vehicle::RailSide) -> (RailSide, Rail) {
    match s {
        vehicle::RailSide::Left => (RailSide::Left, Rail::Left),
        vehicle::RailSide::Right => (RailSide::Right, Rail::Right),
    }
}

/// Builds the track model of a variant.
pub fn track_model(site: &ModelSite, variant: TrackVariant) -> Result<TrackModel, PassageError> {
    Ok(TrackModel::new(track_params(site, variant)?)?)
}

/// The track parameters of a variant (ordinary track: the CFST geometry with stiff springs).
pub fn track_params(site: &ModelSite, variant: TrackVariant) -> Result<TrackParams, PassageError> {
    let cfst = site.fst_variant("cfst").or(site.fst.first()).ok_or(PassageError::Invalid {
        key: "model.fst",
        reason: "no floating slab variant configured (ordinary track uses its geometry)".into(),
    })?;
    let params = match variant {
        TrackVariant::Ordinary => TrackParams::ordinary(&site.track, cfst),
        TrackVariant::Fst(id) => {
            let v = site.fst_variant(id).ok_or(PassageError::Invalid {
                key: "model.fst",
                reason: format!("no variant with id {id:?}"),
            })?;
            TrackParams::floating_slab(&site.track, v)
        }
    };
    Ok(params)
}

/// Everything a passage needs before the track solves: the track model, the wheels at t = 0,
/// the excitation lines with their roughness amplitudes, the vehicle receptance per line, the
/// static wheel loads and the Hertz stiffnesses. Shared by [`simulate`] and the fast source term.
pub(crate) struct Prepared {
    pub v: f64,
    pub track: TrackModel,
    pub wheels: Vec<Wheel>,
    pub omega_f: Vec<f64>,
    pub roughness: Vec<Vec<C64>>,
    pub rough0: Vec<f64>,
    /// Vehicle receptance A_wheel per line.
    pub recs: Vec<Mat<C64>>,
    pub loads: Vec<f64>,
    pub hertz: Vec<f64>,
    pub n_lo: i32,
    pub n_hi: i32,
}

/// Builds [`Prepared`] for a variant; `track` overrides the variant's track model.
pub(crate) fn prepare(
    site: &ModelSite,
    variant: TrackVariant,
    opts: &PassageOptions,
    track: Option<TrackModel>,
) -> Result<Prepared, PassageError> {
    let v = opts.speed_m_s.unwrap_or_else(|| site.train.speed_m_s());
    let track = match track {
        Some(t) => t,
        None => track_model(site, variant)?,
    };
    let train = TrainModel::from_site(&site.train, &site.track)?;
    let coords = train.wheels();
    // The train's leading wheel starts one window half-length (plus a car) before the receiver
    // at y = 0, so the whole passage lies inside the record.
    let y_start = -opts.window_half_length_m - 20.0;
    let wheels: Vec<Wheel> =
        coords.iter().map(|c| Wheel { y_m: c.y_m + y_start, side: side(c.side).0 }).collect();
    let irr_wheels: Vec<IrrWheel> =
        coords.iter().map(|c| IrrWheel { rail: side(c.side).1, y0_m: c.y_m + y_start }).collect();
    let spectrum = site_spectrum(site, opts)?;
    let settings = SynthesisSettings::try_from(&site.irregularity)?;
    let seed = opts.seed.unwrap_or(settings.seed);
    let (n_lo, n_hi) = opts.band_indices()?;
    if opts.lines_per_band == 0 {
        return Err(PassageError::Invalid {
            key: "lines_per_band", reason: "must be ≥ 1".into()
        });
    }
    let (omega_f, roughness, rough0) =
        excitation_lines(&spectrum, settings.phase_model, &irr_wheels, v, n_lo, n_hi, opts, seed)?;
    // Vehicle receptances at every line, computed up front so errors propagate.
    let recs: Vec<Mat<C64>> =
        omega_f.iter().map(|&w| train.wheel_receptance(w)).collect::<Result<_, _>>()?;
    let loads = train.static_wheel_loads_n(vehicle::GRAVITY_M_S2)?;
    let hertz: Vec<f64> = loads
        .iter()
        .map(|p| vehicle::hertz_stiffness(*p, vehicle::PAPER_CONTACT_CONSTANT_M_N23))
        .collect();
    Ok(Prepared { v, track, wheels, omega_f, roughness, rough0, recs, loads, hertz, n_lo, n_hi })
}

/// The support-force grid of a passage: up to the top band edge plus the β·v spread.
pub(crate) fn passage_grid(opts: &PassageOptions, v: f64, n_hi: i32) -> FrequencyGrid {
    let f_hi = Band::new(n_hi).upper_hz + v * opts.beta_cut_rad_m / (2.0 * PI);
    FrequencyGrid::covering(f_hi, opts.df_hz)
}

/// Cuts the slab modes of `params` at `cutoff_hz` (a no-op on a rigid base), which must exceed
/// the top of the passage's support-force grid at speed `v` (m/s); `key` names the option in
/// the error.
pub(crate) fn cut_slab_modes(
    params: &mut TrackParams,
    opts: &PassageOptions,
    v: f64,
    cutoff_hz: f64,
    key: &'static str,
) -> Result<(), PassageError> {
    let (_, n_hi) = opts.band_indices()?;
    let grid = passage_grid(opts, v, n_hi);
    let f_top = grid.df_hz * (grid.n_time / 2) as f64;
    if cutoff_hz.is_nan() || cutoff_hz <= f_top {
        return Err(PassageError::Invalid {
            key,
            reason: format!(
                "{cutoff_hz} Hz does not exceed the top of the support-force grid {f_top:.1} Hz"
            ),
        });
    }
    if let Support::FloatingSlab(s) = &mut params.support {
        s.mode_cutoff_hz = cutoff_hz;
    }
    Ok(())
}

/// A reduced sweep's cell-solve region (rad/m) must reach the support β cut of `opts`; `key`
/// names the option in the error.
pub(crate) fn check_cell_limit(
    cell_limit: f64,
    opts: &PassageOptions,
    key: &'static str,
) -> Result<(), PassageError> {
    if cell_limit < opts.beta_cut_rad_m {
        return Err(PassageError::Invalid {
            key,
            reason: format!(
                "{cell_limit} rad/m is below the support β cut {} rad/m",
                opts.beta_cut_rad_m
            ),
        });
    }
    Ok(())
}

/// Simulates one passage with the solver of `opts`.
pub fn simulate(
    site: &ModelSite,
    variant: TrackVariant,
    opts: &PassageOptions,
) -> Result<Passage, PassageError> {
    if let PassageSolver::Reduced(red) = &opts.solver {
        return reduced::simulate_reduced(site, variant, opts, red);
    }
    let p = prepare(site, variant, opts, None)?;
    let lookup = |w: f64| -> Mat<C64> {
        let i = p
            .omega_f
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - w).abs().total_cmp(&(b.1 - w).abs()))
            .map_or(0, |(i, _)| i);
        p.recs[i].clone()
    };
    let wheel_forces =
        p.track.couple(p.v, &p.wheels, &p.omega_f, &lookup, &p.hertz, &p.roughness)?;
    let grid = passage_grid(opts, p.v, p.n_hi);
    let window = TrackWindow { centre_m: 0.0, half_length_m: opts.window_half_length_m };
    let kind = support_kind(variant);
    let sopts = SupportOptions { kind, beta_cut: opts.beta_cut_rad_m };
    // The moving static axle loads (the ω_F = 0 line) only when asked: the dynamic-only source
    // term must scale with the irregularity.
    let static_loads =
        if opts.include_static_loads { p.loads.clone() } else { vec![0.0; p.loads.len()] };
    let support = p.track.support_forces(
        p.v,
        &p.wheels,
        &static_loads,
        &wheel_forces,
        &grid,
        &window,
        &sopts,
    )?;
    finish(variant, opts, p, wheel_forces, support)
}

/// The band levels and the [`Passage`] from the solved forces (both solvers).
fn finish(
    variant: TrackVariant,
    opts: &PassageOptions,
    p: Prepared,
    wheel_forces: WheelForces,
    support: SupportForces,
) -> Result<Passage, PassageError> {
    let support_force_bands = band_levels(&support, opts.df_hz, p.n_lo, p.n_hi);
    let total = total_spectrum(&support);
    let total_force_bands = band_levels_of(&[total], &support.omega, opts.df_hz, p.n_lo, p.n_hi);
    Ok(Passage {
        variant,
        speed_m_s: p.v,
        natural_frequency_hz: match variant {
            TrackVariant::Ordinary => None,
            TrackVariant::Fst(_) => p.track.natural_frequency_hz()?,
        },
        total_force_bands,
        wheels: p.wheels,
        wheel_forces,
        roughness_m: p.rough0,
        support,
        support_force_bands,
    })
}

/// Which supports carry the variant's force to the base: fasteners (ordinary) or springs.
pub(crate) fn support_kind(variant: TrackVariant) -> SupportKind {
    match variant {
        TrackVariant::Ordinary => SupportKind::Fasteners,
        TrackVariant::Fst(_) => SupportKind::Springs,
    }
}

/// The site's irregularity spectrum (`[model.irregularity].spectrum`), scaled by
/// `fra_k / k_site` when [`PassageOptions::fra_k`] overrides k (for an FRA spectrum exactly its
/// k, since S ∝ k; for the others the same relative PSD scaling).
pub fn site_spectrum(
    site: &ModelSite,
    opts: &PassageOptions,
) -> Result<ScaledSpectrum, PassageError> {
    let inner = SynthesisSettings::try_from(&site.irregularity)?.spectrum;
    let factor = match opts.fra_k {
        Some(k) if k.is_finite() && k > 0.0 => k / site.irregularity.k,
        Some(k) => {
            return Err(PassageError::Invalid {
                key: "fra_k",
                reason: format!("{k} must be positive and finite"),
            })
        }
        None => 1.0,
    };
    Ok(ScaledSpectrum { inner, factor, correction: opts.roughness_correction.clone() })
}

/// A spectrum times a constant factor.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaledSpectrum {
    pub inner: SpectrumModel,
    pub factor: f64,
    /// ΔL_R(λ) from a calibration snapshot.
    pub correction: Option<RoughnessCorrection>,
}

impl Spectrum for ScaledSpectrum {
    fn psd(&self, omega_rad_m: f64) -> f64 {
        let c = self.correction.as_ref().map_or(1.0, |c| c.factor(omega_rad_m));
        self.factor * c * self.inner.psd(omega_rad_m)
    }
    fn breakpoints_rad_m(&self) -> Vec<f64> {
        self.inner.breakpoints_rad_m()
    }
    fn support_rad_m(&self) -> (f64, f64) {
        self.inner.support_rad_m()
    }
}

/// Excitation lines: ω_F per line, roughness amplitudes per line and wheel, and |r| at wheel 0.
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn excitation_lines(
    spectrum: &dyn Spectrum,
    phase_model: PhaseModel,
    wheels: &[IrrWheel],
    v: f64,
    n_lo: i32,
    n_hi: i32,
    opts: &PassageOptions,
    seed: u64,
) -> Result<(Vec<f64>, Vec<Vec<C64>>, Vec<f64>), PassageError> {
    let mut omega_f = Vec::new();
    let mut rough = Vec::new();
    let mut rough0 = Vec::new();
    for n in n_lo..=n_hi {
        let b = Band::new(n);
        let sb = SynthesisBand::for_frequencies(b.lower_hz, b.upper_hz, v, opts.lines_per_band)?;
        let comps = Components::new(spectrum, &sb);
        let profiles = comps.wheel_profiles(wheels, phase_model, seed.wrapping_add(n as u64));
        for f in 0..comps.len() {
            omega_f.push(profiles.excitation_rad_s(f, v)?);
            let amps = profiles.amplitudes(f)?;
            rough0.push(amps.first().map_or(0.0, |a| a.norm()));
            rough.push(amps);
        }
    }
    Ok((omega_f, rough, rough0))
}

/// Energetic mean over supports of the band mean-square force, dB re 1 N.
pub fn band_levels(s: &SupportForces, df_hz: f64, n_lo: i32, n_hi: i32) -> Vec<(Band, f64)> {
    band_levels_of(&s.spectra, &s.omega, df_hz, n_lo, n_hi)
}

/// The coherent sum of all support spectra (the total force on the base), N·s.
pub fn total_spectrum(s: &SupportForces) -> Vec<C64> {
    let mut t = vec![C64::new(0.0, 0.0); s.omega.len()];
    for spec in &s.spectra {
        for (a, b) in t.iter_mut().zip(spec) {
            *a += b;
        }
    }
    t
}

/// Energetic mean over `spectra` (on the grid `omega`, rad/s) of the band mean square
/// 2·Σ|Δf·X_k|², dB re 1 N.
pub fn band_levels_of(
    spectra: &[Vec<C64>],
    omega: &[f64],
    df_hz: f64,
    n_lo: i32,
    n_hi: i32,
) -> Vec<(Band, f64)> {
    (n_lo..=n_hi)
        .map(|n| {
            let b = Band::new(n);
            let mut total = 0.0;
            for spec in spectra {
                for (x, w) in spec.iter().zip(omega) {
                    let f = w / (2.0 * PI);
                    if f > b.lower_hz && f <= b.upper_hz {
                        total += 2.0 * (x * df_hz).norm_sqr();
                    }
                }
            }
            let ms = total / spectra.len().max(1) as f64;
            (b, 10.0 * ms.max(1e-30).log10())
        })
        .collect()
}
