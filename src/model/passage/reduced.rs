//! The reduced passage solver: the same [`Passage`] as the reference (`PassageSolver::Full`)
//! from one reduced β sweep per excitation line ([`crate::model::track::sweep`]) instead of
//! ≈ 2 150 cell solves for Eq. 14 plus one per (ω_k, line) for the support forces.
//!
//! What is kept exactly: the track model (by default the site's slab modes, not the fast
//! source term's 200 Hz cut), the excitation lines with their seeded phases, the vehicle
//! receptance, the 48 × 48 Eq. 14 solve per line, the window's supports, the frequency grid,
//! the Floquet mapping per cell (Eq. 16), the wheel sums of Eq. 17 and the band rules.
//! What is reduced:
//! 1. ᾱ of Eq. 14 from the sweep: cell solves for |β| ≤ B_c (6 Gauss points per 0.25 rad/m
//!    panel), the rail on rigid pads in closed form beyond (the slab is rigid there).
//! 2. The cell-0 force of every support at (ω_k, β) on a line is interpolated in β between the
//!    same sweep's cell nodes, per support with its own phase ramp e^{−iβy_j} removed; the
//!    conjugate line −ω_F reuses the +ω_F sweep (R̂(ω, β) = R̂(−ω, −β)*), the static line
//!    ω_F = 0 gets one sweep of its own.
//!
//! Per line 192 cell solves (0.125 rad/m panels over ±2 rad/m) instead of
//! ≈ 2 150 + 2·(2v·β_cut/Δω) ≈ 2 900 at 15 m/s. The error against the reference is measured in
//! `tests/it/model_passage_reduced.rs` (below).
//! Pure (no IO, no clock); deterministic (the sweeps collect in order).
//!
//! The sweep uses the reference quadrature's own fine panels (min(π/L_s, 0.25) = 0.125 rad/m,
//! 6 Gauss points): the fast source term's 0.25 rad/m panels were too coarse for Eq. 14 here
//! (wheel forces 11 % off at 63–80 Hz, band levels 0.35–0.52 dB).
//!
//! Accuracy against the reference (`tests/it/model_passage_reduced.rs`, 4–80 Hz, one line per band,
//! static loads included): CFST wheel forces 3.2e-3 relative, total-force bands within
//! **0.029 dB**, per-support bands within 0.012 dB, support spectra 4.8e-3 (relative L2);
//! ordinary track 5.5e-4, 0.002 dB, 0.001 dB, 3.7e-5; the same supports, bins and natural
//! frequency. The CFST golden levels at 36 m from the two solvers differ by ≤ 0.02 dB. A 200 Hz
//! slab-mode cut halves the time again but gives 0.054 dB and 3.7e-2, so it is an option
//! (`ReducedOptions::mode_cutoff_hz`), not the default. It is the default solver of
//! `predict ground` and `simulate` (`--solver full` runs the reference).
//!
//! Cost per passage (`cargo bench --bench chain`, release, the committed 1–100 Hz cache, 36 m,
//! 2 lines per band = 42 lines, 3 745 bins; reduced passage plus the coupling to the receiver),
//! with the machines as in the `model::ground` benchmark:
//!
//! | | host A | host B | reference, A / B | coupling, A / B |
//! |---|---|---|---|---|
//! | ordinary (336 fast.) | 1.54 s (1.52–1.56) | 3.51 s (3.36–3.70) | 14.5 / 34.0 s | 60 / 115 ms |
//! | CFST (168 springs) | 1.40 s (1.39–1.42) | 3.46 s (3.32–3.64) | 13.9 / 36.1 s | 30 / 58 ms |
//!
//! Both meet the target of ≤ 5 s per passage, with 1.5 s to spare on host B. A contended host
//! roughly doubles the figures. Loading the cache takes 0.010–0.019 s. Most of the remaining time
//! is the 192 dense LU factorisations per line (n_c = 160); the row equilibration of
//! `model::track::dense_lu` uses max(|re|, |im|) per entry instead of a hypot (a hypot took 11 % of
//! the CPU).

use super::{
    check_cell_limit, cut_slab_modes, finish, passage_grid, prepare, support_kind, track_params,
    Passage, PassageError, PassageOptions, TrackVariant,
};
use crate::model::site::ModelSite;
use crate::model::track::coupling::{
    check_excitation, check_hertz, rail_matrix_from, solve_line, wheel_offsets,
};
use crate::model::track::support::support_forces_from_sweeps;
use crate::model::track::sweep::{LineSweep, SweepSettings};
use crate::model::track::{SupportOptions, TrackModel, TrackWindow, WheelForces};

/// Settings of the reduced solver.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReducedOptions {
    /// The β sweep per line. None: cell solves for |β| ≤ max(2 rad/m, the support β cut) on
    /// the reference quadrature's fine panels (min(π/L_s, 0.25) rad/m, 6 Gauss points), so
    /// the cell part of ᾱ uses the reference's own nodes. The fast source term's 0.25 rad/m
    /// panels are 2× too coarse for the CFST cell (L_s = 25.2 m): its wheel forces were 11 %
    /// off at 63–80 Hz, against 0.3 % with the reference's panels (`tests/it/model_passage_reduced.rs`).
    pub sweep: Option<SweepSettings>,
    /// Slab modes above this are dropped, Hz (None: the site's cutoff, i.e. the reference's
    /// slab; Some(200) is the fast source term's, ≈ 4× cheaper per solve).
    pub mode_cutoff_hz: Option<f64>,
}

/// One passage by the reduced solver.
pub(super) fn simulate_reduced(
    site: &ModelSite,
    variant: TrackVariant,
    opts: &PassageOptions,
    red: &ReducedOptions,
) -> Result<Passage, PassageError> {
    let mut params = track_params(site, variant)?;
    let v0 = opts.speed_m_s.unwrap_or_else(|| site.train.speed_m_s());
    let (_, n_hi) = opts.band_indices()?;
    if let Some(fc) = red.mode_cutoff_hz {
        cut_slab_modes(&mut params, opts, v0, fc, "reduced.mode_cutoff_hz")?;
    }
    let track = TrackModel::new(params)?;
    let set = red.sweep.clone().unwrap_or_else(|| {
        let q = track.quadrature();
        SweepSettings {
            cell_limit: opts.beta_cut_rad_m.max(2.0),
            cell_panel: q.inner_panel,
            order: q.order,
        }
    });
    check_cell_limit(set.cell_limit, opts, "reduced.sweep.cell_limit")?;
    track.check_speed(v0)?;
    let p = prepare(site, variant, opts, Some(track))?;
    let cell = p.track.cell();
    let kind = support_kind(variant);
    let offsets = wheel_offsets(&p.wheels);
    check_hertz(&p.hertz)?;
    let mut sweeps = Vec::with_capacity(p.omega_f.len());
    let mut forces = Vec::with_capacity(p.omega_f.len());
    for (f, &wf) in p.omega_f.iter().enumerate() {
        check_excitation(wf)?;
        let sweep = LineSweep::new(cell, wf, p.v, kind, &set, p.track.quadrature())?;
        let mr = sweep.receptance(cell, &offsets);
        let a = rail_matrix_from(&p.wheels, &mr);
        forces.push(solve_line(wf, a, &p.recs[f], &p.hertz, &p.roughness[f])?);
        sweeps.push(sweep);
    }
    let wheel_forces = WheelForces { omega_f: p.omega_f.clone(), forces };
    let static_loads =
        if opts.include_static_loads { p.loads.clone() } else { vec![0.0; p.loads.len()] };
    // The static line's sweep only when it carries a load (its cell solves are ≈ 1/N_F of the
    // passage).
    let static_sweep = if opts.include_static_loads {
        Some(LineSweep::new(cell, 0.0, p.v, kind, &set, p.track.quadrature())?)
    } else {
        None
    };
    let grid = passage_grid(opts, p.v, n_hi);
    let window = TrackWindow { centre_m: 0.0, half_length_m: opts.window_half_length_m };
    let sopts = SupportOptions { kind, beta_cut: opts.beta_cut_rad_m };
    let support = support_forces_from_sweeps(
        cell,
        p.v,
        &p.wheels,
        &static_loads,
        &wheel_forces,
        static_sweep.as_ref(),
        &sweeps,
        &grid,
        &window,
        &sopts,
    )?;
    finish(variant, opts, p, wheel_forces, support)
}
