//! The track (`model::track`): rails on discrete fasteners with the closed-form quasi-periodic
//! Green's function (no rail modes), the Kirchhoff slab with free edges as a Legendre Ritz basis
//! (rigid-body modes included) on springs to a rigid base, one slab plus its joint gap as one
//! Floquet cell solved per (ω, β), the time-averaged moving receptance between wheels, the
//! wheel–rail coupling of Eq. 14 and the support forces of Eqs. 15–17 with time histories.
//!
//! Variants: CFST and SFST (Table 4), ordinary track as the paper models it (the same cell with
//! springs of 10⁶ MN/m ≥ 10⁴ × the fastener stiffness) and, as the check of that limit, the rail
//! on pads over a rigid base (`Support::RigidBase`).
//!
//! Decisions: A_rail is the n = 0 (time-averaged) moving receptance; the slab-passing parametric
//! harmonics n ≠ 0 are neglected in Eq. 14 (see [`moving`]); the support forces themselves are
//! exact per cell solve (all spatial harmonics of the cell response are kept through Eq. 16).
//! The lateral layout is symmetric about the track centre.
//!
//! Complexity. One cell solve is a dense complex LU of size n_c = 2 + 2N_r + N_m
//! (CFST defaults: N_r = 42, N_m ≈ 60 → n_c ≈ 146, ≈ (8/3)n_c³ flops ≈ 8 Mflop) plus
//! O(N_r) closed-form lattice sums. Eq. 14 costs one β sweep per ω_F (N_β ≈ 2000 solves with the
//! default quadrature, shared by all 48² wheel pairs) plus a 48×48 solve. The support forces cost
//! one cell solve per (ω_k, line) with |ω_k − ω_F| ≤ v·β_cut, i.e. ≈ N_ω·(2N_F + 1)·(fraction
//! inside the cut); memory is N_points·N_time complex + real values (≈ 200 springs × 4096 samples
//! × 24 B ≈ 20 MB for a 100 m window). All sweeps are rayon-parallel over β or ω_k and
//! deterministic (results are collected in order).
//!
//! Measured (release, the project's 2-core VM): the CFST cell has n_c = 160
//! (N_m = 74 modes below 800 Hz); one solve ≈ 1.3 ms on one core with the sequential LU of
//! [`dense_lu`] (faer's nested rayon parallelism made it ≈ 3.5 ms); one ᾱ sweep (≈ 2150 β nodes)
//! ≈ 1.4 s on 2 cores. Memory of a passage: the support spectra and histories above plus the
//! 48×48 A_rail per line; the cell solve itself is O(n_c²) ≈ 0.4 MB per thread.
//!
//! The fast source term ([`sweep`], `model::source_term_swept`) implements the planned
//! reductions that the maths allows: (i) one β sweep per line serves Eq. 14 and the support
//! forces (the window's total force is (1/v)·D(β)W(β)F_tot(β) with the Floquet sum D and the
//! wheel transform W exact, F_tot interpolated between the sweep's cell nodes; the −ω_F line
//! reuses the +ω_F solves by F(−ω, −β) = F(ω, β)*); (ii) cell solves only for |β| ≤ 2 rad/m on
//! 0.25 rad/m panels, the short-wave rest of the ᾱ integral as the rail on rigid pads in closed
//! form; (iii) slab modes to 200 Hz (N_m = 32, n_c = 118, ≈ 0.27 ms per solve). Per line:
//! ≈ 102 cell solves + ≈ 1950 O(1) rigid-pad nodes + the ᾱ sums over ≈ 550 offsets × ≈ 2000
//! nodes by per-panel recurrences of e^{−iβs} + one 48×48 solve + ≈ 300 grid bins × 48 wheels
//! for W; memory O(nodes + N_ω) per line. Slab condensation per ω (the slab block depends on ω
//! only) is not used: along a line ω = ω_F + βv no two nodes share an ω, so it cannot be reused.
//!
//! # `metrovib predict track`
//!
//! `predict track` runs the source half of the paper's prediction model on the site: a six-car
//! train (`model::vehicle`, 17 DOF per car) at speed v over the infinite periodic track of this
//! module, with the irregularity of `model::irregularity` (FRA class 6 vertical, German low/high,
//! measured 1/3-octave wavelength-band roughness; synthesis by Eqs. 8–9 with a seeded ChaCha8
//! RNG, independent phases per wheel as in the paper, or one profile per rail). The cell is solved
//! per (ω, β), β = (ω − ω_F)/v. Wheel–rail coupling is Eq. 14 for all 48 wheels per excitation
//! frequency ω_F, with linearised Hertz contact (k_H = 1.20e9 N/m at P0 = 69.9 kN) and the
//! time-averaged moving rail receptance (not symmetric). Support forces follow Eqs. 15–17 (the
//! static axle loads as the separate ω_F = 0 moving load) over a window centred on the receiver,
//! with time histories by inverse FFT. Slab joint gap 0.2 m. The example run (default site,
//! 15 m/s, 1–100 Hz, one line per band, ±50 m window) takes 2 min 38 s for all three tracks in the
//! dev build on the 2-core VM.
//!
//! # Readings of the paper's ambiguities
//!
//! Parameters in `site.toml`, commented there:
//!
//! * slab "mass" 2500 kg/m read as a density (2500 kg/m³): f0 = 9.85 Hz CFST and 7.57 Hz SFST as
//!   the paper states (the Ritz model gives 9.845 and 7.568 Hz);
//! * inertia labels read by the "around axis" words (bogie pitch 9620 kg·m²; the other reading is
//!   a parameter); damping "30 kN/m" read as 3e4 N·s/m;
//! * lateral spring half-spacings 1.0 m (not in the paper; only roll depends on them);
//! * ordinary track is the CFST geometry with springs of 10⁶ MN/m (≥ 10⁴ × the fastener
//!   stiffness), checked against a rail on pads over a rigid base (agreement 5e-5).
//!
//! # Outputs and results
//!
//! The JSON document `metrovib.predict-track/1` carries `natural_frequency_hz`,
//! `critical_speed_m_s`, `receptance` entries `{freq_hz, kind: point|moving, offset_m, re, im}`
//! (m/N), `wheel_forces` per line, `support_force_bands` and `total_force_bands`
//! `{nominal_hz, level_db}` (dB re 1 N: the per-support energetic mean, and the coherent total
//! force on the base in the window), `insertion_loss_bands` `{nominal_hz, cfst_db, sfst_db}`
//! (ordinary minus variant, total force), per-variant summaries and the time history of the
//! support nearest the receiver. The report plots the wheel–rail force spectrum, the
//! support-force time history (the paper's Fig. 7/9), the band levels of the three tracks and the
//! insertion loss. On the default site the CFST amplifies the 6.3–10 Hz bands by 4.6–8.5 dB, the
//! SFST moves that amplification down to 6.3–8 Hz (IL +0.2 dB at 10 Hz, +5.8 dB at 12.5 Hz), and
//! both give 20–30 dB above 31.5 Hz.
//!
//! Frequency grid coverage is enforced: `support_forces` rejects a grid whose top N·Δf/2 is below
//! the highest excitation line plus v·β_cut/2π (`TrackError::GridCoverage`, naming the needed
//! f_max); `predict track` builds its grid to cover it. There is no `[model.modes]`: the rails
//! need no modes (closed-form Green's function) and the slab basis (28 × 5 Legendre terms, modes
//! to 800 Hz) is a numerical setting fixed by a convergence test.
//!
//! # Validation
//!
//! Tests that can fail (`tests/it/model_track.rs`, `tests/it/model_vehicle.rs`,
//! `tests/it/model_irregularity.rs`, `tests/it/model_passage.rs`, `tests/it/model_cli.rs`):
//!
//! * Kelvin-foundation closed form against a wavenumber integral (≤ 1e-7);
//! * discrete-pad Green's-matrix solve against the Floquet integral (≤ 5e-14);
//! * moving load on a continuous foundation against a direct integral (≤ 6e-7);
//! * v → 0 equals the bay-averaged stationary receptance (1e-10); impulse balance
//!   ∫F dt = P·L_s/v (1e-10);
//! * a 42-pad supercell reproduces the single-pad cell (1e-9); stiff springs reproduce the
//!   rigid-base track (5e-5); the continuous double-beam FST limit below the slab resonance
//!   (6e-3); the Floquet mapping (1e-9); F(−ω) = F(ω)* (1e-10);
//! * Leissa's free square plate (1e-3); FST f0 within 2 %; plate-basis convergence (28 × 5
//!   against 40 × 8 Legendre terms: f0 changes 0.01 %, the first eleven CFST/SFST
//!   slab-on-springs modes ≤ 0.13 %; the test's bound is 0.5 %);
//! * the 17-DOF car against an independent 10-DOF half vehicle (1e-9), clamped-wheel frequencies
//!   against closed forms (1e-9); FRA variance Σ S ΔΩ (1 %); SBB band levels round trip
//!   (0.01 dB);
//! * a golden test pinning the passage predictions for the default seed; the support grid must
//!   cover the band plus the β·v spread; each irregularity selection and its bad values;
//! * `predict track` on sites with an invalid key (negative stiffness, speed above critical, slab
//!   length inconsistent with the spacing, a density given as the rail mass per metre): non-zero
//!   exit, the key in the message, no panic, no NaN.
//!
//! # Performance
//!
//! `cargo bench --bench model`, release, the project's 2-core VM with the other builds stopped
//! (one other build compiling during the passage run, load average ≈ 2–3.5), ±50 m, 15 m/s; median
//! (range):
//!
//! | what | bench | median (range) | target |
//! |---|---|---|---|
//! | fast source term, CFST, 1–100 Hz | `source_term_swept_cfst` | 0.416 s (0.397–0.436) | ≤ 0.5 s |
//! | fast source term, ordinary | `source_term_swept_ordinary` | 0.474 s (0.459–0.49) | ≤ 0.5 s |
//! | full passage, CFST, 1 line/band | `passage_cfst` | 23.3 s (18.9–27.6) | ≤ 30 s |
//! | reference source term (a dynamic-only passage) | `source_term_cfst` | ≈ the passage | – |
//!
//! Under the load of three concurrent builds (load average 7–8) the same benches gave 1.46 s,
//! 1.61 s and 56.3 s: the figures scale with the CPU the process gets (the fast source term uses
//! ≈ 0.8 s of CPU in two rayon threads). The ordinary-track figure is within ≈ 5 % of its target
//! on a lightly loaded machine, so a busy machine exceeds it. The cell LU runs sequentially inside
//! the rayon loops (faer's nested parallelism made a cell solve ≈ 2.5× slower). With two lines per
//! band the passage cost roughly doubles.

pub mod cell;
pub mod coupling;
pub mod dense_lu;
pub mod error;
pub mod moving;
pub mod params;
pub mod plate;
pub mod quad;
pub mod rail;
pub mod support;
pub mod sweep;

pub use cell::{Cell, CellResponse, SlabModes};
pub use coupling::{RailSide, Wheel, WheelForces, WheelReceptance};
pub use error::TrackError;
pub use moving::{BetaQuadrature, MovingReceptance};
pub use params::{RailParams, SlabMass, SlabParams, Support, TrackParams};
pub use support::{
    FrequencyGrid, SupportForces, SupportKind, SupportOptions, SupportPoint, TrackWindow,
};

use crate::model::C64;
use plate::PlateRitz;
use rail::critical_speed;
use std::f64::consts::PI;

/// A track model ready to evaluate (slab modes precomputed).
#[derive(Debug, Clone)]
pub struct TrackModel {
    params: TrackParams,
    cell: Cell,
    quad: BetaQuadrature,
}

impl TrackModel {
    /// Build from validated parameters.
    pub fn new(params: TrackParams) -> Result<Self, TrackError> {
        params.rail.validate()?;
        let rp = &params.rail;
        let rail = rp.rail();
        let cell = match &params.support {
            Support::RigidBase => Cell {
                rail,
                kr: rp.fastener_stiffness_n_m,
                cr: rp.fastener_damping_n_s_m,
                period: rp.fastener_spacing_m,
                fastener_y: vec![0.0],
                fastener_spacing: rp.fastener_spacing_m,
                spring_y: Vec::new(),
                rail_x: rp.rail_half_spacing_m,
                spring_x: 0.0,
                slab: None,
            },
            Support::FloatingSlab(s) => {
                let (nr, ns) = s.validate(rp)?;
                let fastener_y: Vec<f64> = (0..nr)
                    .map(|a| s.first_fastener_offset_m + a as f64 * rp.fastener_spacing_m)
                    .collect();
                let spring_y: Vec<f64> = (0..ns)
                    .map(|b| s.first_spring_offset_m + b as f64 * s.spring_spacing_m)
                    .collect();
                let plate = Self::plate(s);
                let modes = SlabModes::build(
                    &plate,
                    s.loss_factor,
                    s.mode_cutoff_hz,
                    &fastener_y,
                    rp.rail_half_spacing_m,
                    &spring_y,
                    s.spring_half_spacing_m,
                    s.spring_stiffness_n_m,
                    s.spring_damping_n_s_m,
                )?;
                Cell {
                    rail,
                    kr: rp.fastener_stiffness_n_m,
                    cr: rp.fastener_damping_n_s_m,
                    period: s.cell_length(),
                    fastener_y,
                    fastener_spacing: rp.fastener_spacing_m,
                    spring_y,
                    rail_x: rp.rail_half_spacing_m,
                    spring_x: s.spring_half_spacing_m,
                    slab: Some(modes),
                }
            }
        };
        let quad = BetaQuadrature::for_cell(cell.period, cell.fastener_spacing);
        Ok(TrackModel { params, cell, quad })
    }

    fn plate(s: &SlabParams) -> PlateRitz {
        let d =
            s.youngs_modulus_pa * s.thickness_m.powi(3) / (12.0 * (1.0 - s.poisson_ratio.powi(2)));
        PlateRitz::new(
            s.length_m,
            s.width_m,
            d,
            s.density() * s.thickness_m,
            s.poisson_ratio,
            s.ritz_along,
            s.ritz_across,
        )
    }

    /// Replace the β quadrature of the moving receptance.
    pub fn with_quadrature(mut self, quad: BetaQuadrature) -> Self {
        self.quad = quad;
        self
    }

    /// Parameters.
    pub fn params(&self) -> &TrackParams {
        &self.params
    }
    /// The Floquet cell.
    pub fn cell(&self) -> &Cell {
        &self.cell
    }
    /// The β quadrature in use.
    pub fn quadrature(&self) -> &BetaQuadrature {
        &self.quad
    }

    /// Lowest critical speed: rail on the fasteners (k_r/L) and slab on the springs
    /// ((4KEI_s/m²)^{1/4}, K = 2k_s/d, m = ρBh + 2m_r), m/s.
    pub fn critical_speed(&self) -> (f64, &'static str) {
        let rp = &self.params.rail;
        let vr = critical_speed(
            rp.bending_stiffness_n_m2,
            rp.mass_kg_m,
            rp.fastener_stiffness_n_m / rp.fastener_spacing_m,
        );
        match &self.params.support {
            Support::RigidBase => (vr, "rail on fasteners"),
            Support::FloatingSlab(s) => {
                let ei = s.youngs_modulus_pa * s.width_m * s.thickness_m.powi(3) / 12.0;
                let m = s.density() * s.width_m * s.thickness_m + 2.0 * rp.mass_kg_m;
                let vs = critical_speed(ei, m, 2.0 * s.spring_stiffness_n_m / s.spring_spacing_m);
                if vs < vr {
                    (vs, "slab on springs")
                } else {
                    (vr, "rail on fasteners")
                }
            }
        }
    }

    pub(crate) fn check_speed(&self, v: f64) -> Result<(), TrackError> {
        error::positive("speed_m_s", v, "train speed")?;
        let (vc, which) = self.critical_speed();
        if v >= vc {
            return Err(TrackError::AboveCriticalSpeed { speed_m_s: v, critical_m_s: vc, which });
        }
        Ok(())
    }

    /// Natural frequency of the slab on its springs (the bounce mode of the Ritz model, rails
    /// not included), Hz; None on a rigid base.
    pub fn natural_frequency_hz(&self) -> Result<Option<f64>, TrackError> {
        let Support::FloatingSlab(s) = &self.params.support else { return Ok(None) };
        let plate = Self::plate(s);
        let mut springs = Vec::new();
        for &y in &self.cell.spring_y {
            springs.push((s.spring_stiffness_n_m, -s.spring_half_spacing_m, y));
            springs.push((s.spring_stiffness_n_m, s.spring_half_spacing_m, y));
        }
        let (om, shapes) = plate.modes(&springs)?;
        let n = plate.size();
        // bounce: the mode with the largest uniform-translation coefficient (basis index 0)
        let best = (0..n.min(12))
            .max_by(|&a, &b| {
                shapes[a].abs().partial_cmp(&shapes[b].abs()).unwrap_or(std::cmp::Ordering::Equal)
            })
            .unwrap_or(0);
        Ok(Some(om[best] / (2.0 * PI)))
    }

    /// Stationary point receptance of the rail (m/N) at ω: over the pad (rigid base) or over the
    /// fastener nearest the slab centre (FST), by the Floquet integral over the Brillouin zone.
    pub fn rail_receptance_point(&self, omega: f64) -> Result<C64, TrackError> {
        self.rail_receptance_at(omega, self.mid_slab_fastener_y(), 16, 8)
    }

    /// Stationary receptance at cell position `y_m` by (L_s/2π)∫_{−π/L_s}^{π/L_s} u_β(y) dβ with
    /// `panels` × `order` Gauss points.
    pub fn rail_receptance_at(
        &self,
        omega: f64,
        y_m: f64,
        panels: usize,
        order: usize,
    ) -> Result<C64, TrackError> {
        Ok(self.rail_receptance_both_at(omega, y_m, panels, order)?.0)
    }

    /// As [`Self::rail_receptance_at`], returning (loaded rail, other rail) displacements at
    /// the load's y (m/N); the other rail's is 0 on a rigid base.
    pub fn rail_receptance_both_at(
        &self,
        omega: f64,
        y_m: f64,
        panels: usize,
        order: usize,
    ) -> Result<(C64, C64), TrackError> {
        let ls = self.cell.period;
        let (bs, ws) = quad::composite(-PI / ls, PI / ls, panels, order);
        use rayon::prelude::*;
        let vals: Result<Vec<(C64, C64)>, TrackError> = bs
            .par_iter()
            .zip(ws.par_iter())
            .map(|(&b, &w)| {
                let r = self.cell.solve_point(omega, b, y_m)?;
                Ok((r.s_loaded * w, r.s_other * w))
            })
            .collect();
        let vals = vals?;
        let f = ls / (2.0 * PI);
        let a: C64 = vals.iter().map(|v| v.0).sum();
        let o: C64 = vals.iter().map(|v| v.1).sum();
        Ok((a * f, o * f))
    }

    /// Cell position of the fastener nearest the slab centre (the rigid base: the pad at 0), m.
    pub fn mid_slab_fastener_y(&self) -> f64 {
        match &self.params.support {
            Support::RigidBase => 0.0,
            Support::FloatingSlab(s) => {
                let mid = s.length_m / 2.0;
                self.cell
                    .fastener_y
                    .iter()
                    .copied()
                    .min_by(|a, b| {
                        (a - mid)
                            .abs()
                            .partial_cmp(&(b - mid).abs())
                            .unwrap_or(std::cmp::Ordering::Equal)
                    })
                    .unwrap_or(mid)
            }
        }
    }

    /// Cell-0 response to the unit moving Floquet load e^{−iβy} on the left rail (the compact
    /// per-(ω, β) form; cell n is e^{−iβnL_s} times it).
    pub fn cell_response(&self, omega: f64, beta: f64) -> Result<CellResponse, TrackError> {
        self.cell.solve_moving(omega, beta)
    }

    /// Time-averaged moving receptances ᾱ(s) (m/N) at offsets s = y_receiver − y_source, both
    /// rails, for excitation ω_F at speed v.
    pub fn moving_receptance(
        &self,
        omega_f: f64,
        v: f64,
        offsets_m: &[f64],
    ) -> Result<MovingReceptance, TrackError> {
        self.check_speed(v)?;
        moving::moving_receptance(&self.cell, omega_f, v, offsets_m, &self.quad)
    }

    /// Eq. 14 for all wheels at each ω_F (> 0). See [`coupling::couple`].
    pub fn couple(
        &self,
        v: f64,
        wheels: &[Wheel],
        omega_f: &[f64],
        wheel_receptance: &dyn WheelReceptance,
        hertz_n_m: &[f64],
        roughness: &[Vec<C64>],
    ) -> Result<WheelForces, TrackError> {
        self.check_speed(v)?;
        coupling::couple(
            &self.cell,
            v,
            wheels,
            omega_f,
            wheel_receptance,
            hertz_n_m,
            roughness,
            &self.quad,
        )
    }

    /// Support forces (Eqs. 15–17) over a window: spectra and time histories.
    #[allow(clippy::too_many_arguments)]
    pub fn support_forces(
        &self,
        v: f64,
        wheels: &[Wheel],
        static_loads_n: &[f64],
        forces: &WheelForces,
        grid: &FrequencyGrid,
        window: &TrackWindow,
        opts: &SupportOptions,
    ) -> Result<SupportForces, TrackError> {
        self.check_speed(v)?;
        support::support_forces(&self.cell, v, wheels, static_loads_n, forces, grid, window, opts)
    }
}
