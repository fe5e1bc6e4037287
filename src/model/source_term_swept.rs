//! The fast band-wise source term for calibration loops: the same T_b as
//! [`super::source_term::source_term`] (the reference, one full dynamic-only passage) from a
//! reduced but complete computation (≈ 102 cell solves per line instead of ≈ 2450; 0.8 s of CPU
//! for the default 21-band CFST case).
//!
//! What is kept exactly: the excitation lines, their roughness amplitudes and phases (the same
//! seeded realisation as the reference), the 48-wheel vehicle receptance and Eq. 14, the total
//! support force over the same window on the same frequency grid, band levels by the same rule.
//! What is reduced (each validated against the reference in `tests/it/model_source_term.rs`):
//! 1. **One β sweep per line serves Eq. 14 and Eqs. 15–17** ([`super::track::sweep`]): the total
//!    force of all supports in the window at response frequency ω from line ω_F is
//!    (1/v)·D(β)·W(β)·F_tot(ω, β), β = (ω − ω_F)/v, with the window's Floquet sum
//!    D(β) = Σ_n e^{−iβnL_s} (Eq. 16), the wheels' spatial transform W(β) = Σ_k F̄_k e^{iβy_k} and
//!    the cell's total support force F_tot (both sides: a load on either rail gives the same
//!    total by the lateral symmetry). D and W oscillate on the scale 2π/(window, train length)
//!    and are evaluated exactly; only F_tot comes from the sweep's cell solves, interpolated.
//!    The conjugate line −ω_F needs no solves: F(−ω, −β) = F(ω, β)* (sgn ω damping), so its
//!    contribution at ω is the conjugate of the +ω_F line's at −ω.
//! 2. Cell solves only for |β| ≤ 2 rad/m (= the support β cut) on 0.25 rad/m panels; the short-wave rest of the ᾱ
//!    integral is the rail on rigid pads in closed form (the slab is rigid at those wavelengths).
//! 3. Slab modes up to [`SweptOptions::mode_cutoff_hz`] (default 200 Hz, 32 CFST modes instead of
//!    74 below 800 Hz; the source term's band ends near 105 Hz).
//!
//! Pure (no IO, no clock). Deterministic.
//!
//! Per line that is ≈ 102 cell solves instead of ≈ 2150 for ᾱ plus ≈ 300 for the support forces
//! (the reduction of item 2 holds because EI_s·β⁴ ≥ 20·k_r/L there: the slab is rigid at those
//! wavelengths). Validated against the full-passage T_b (`tests/it/model_source_term.rs`, tolerance
//! 1 dB per band, 4–80 Hz, default site, 15 m/s): maximum deviation **0.44 dB CFST** (25 Hz;
//! 4–20 Hz ≤ 0.27 dB) and **0.42 dB ordinary track** (80 Hz; 4–40 Hz ≤ 0.08 dB), measured in
//! release; with 0.125 rad/m panels the deviation drops to ≤ 0.1 dB at twice the cost. The
//! figures of the `model` bench are in the `model::track` documentation. The T_b must be
//! recomputed whenever damping changes (the calibration tables do that on a damping grid).

use super::passage::{
    band_levels_of, check_cell_limit, cut_slab_modes, passage_grid, prepare, support_kind,
    track_params, PassageError, PassageOptions, TrackVariant,
};
use super::source_term::{irregularity_levels, SourceTerm};
use super::track::coupling::{rail_matrix_from, solve_line, wheel_offsets};
use super::track::support::window_points;
use super::track::sweep::{LineSweep, SweepSettings};
use super::track::{TrackModel, TrackWindow};
use super::C64;
use crate::dsp::octave::Band;
use crate::model::site::ModelSite;
use std::f64::consts::PI;

/// Settings of the reduction.
#[derive(Debug, Clone, PartialEq)]
pub struct SweptOptions {
    /// Slab modes above this are dropped, Hz (must exceed the top of the support-force grid).
    pub mode_cutoff_hz: f64,
    /// The reduced β sweep.
    pub sweep: SweepSettings,
}

impl Default for SweptOptions {
    fn default() -> Self {
        SweptOptions { mode_cutoff_hz: 200.0, sweep: SweepSettings::default() }
    }
}

/// T_b per band for one variant and speed, by the reduced computation; `opts` as for the
/// reference (its `include_static_loads` is ignored: the term is dynamic-only).
pub fn source_term_swept(
    site: &ModelSite,
    variant: TrackVariant,
    opts: &PassageOptions,
    fast: &SweptOptions,
) -> Result<SourceTerm, PassageError> {
    let mut params = track_params(site, variant)?;
    let v = opts.speed_m_s.unwrap_or_else(|| site.train.speed_m_s());
    let (n_lo, n_hi) = opts.band_indices()?;
    let grid = passage_grid(opts, v, n_hi);
    cut_slab_modes(&mut params, opts, v, fast.mode_cutoff_hz, "fast.mode_cutoff_hz")?;
    check_cell_limit(fast.sweep.cell_limit, opts, "fast.sweep.cell_limit")?;
    let track = TrackModel::new(params)?;
    track.check_speed(v)?;
    let p = prepare(site, variant, opts, Some(track))?;
    let cell = p.track.cell();
    let kind = support_kind(variant);
    let window = TrackWindow { centre_m: 0.0, half_length_m: opts.window_half_length_m };
    let mut cells: Vec<i64> = window_points(cell, kind, &window).iter().map(|q| q.cell).collect();
    cells.dedup();
    let ls = cell.period;
    let offsets = wheel_offsets(&p.wheels);
    let omegas = grid.omegas();
    let dw = 2.0 * PI * grid.df_hz;
    let bcut = opts.beta_cut_rad_m;
    let mut x = vec![C64::new(0.0, 0.0); omegas.len()];
    for (f, &wf) in p.omega_f.iter().enumerate() {
        let sweep = LineSweep::new(cell, wf, v, kind, &fast.sweep, p.track.quadrature())?;
        let mr = sweep.receptance(cell, &offsets);
        let a = rail_matrix_from(&p.wheels, &mr);
        let forces = solve_line(wf, a, &p.recs[f], &p.hertz, &p.roughness[f])?;
        let term = |beta: f64| -> Option<C64> {
            let ft = sweep.total_force(beta)?;
            let d: C64 = cells.iter().map(|&n| C64::new(0.0, -beta * n as f64 * ls).exp()).sum();
            let w: C64 = p
                .wheels
                .iter()
                .zip(&forces)
                .map(|(wh, a)| a * C64::new(0.0, beta * wh.y_m).exp())
                .sum();
            Some(d * w * ft / v)
        };
        // +ω_F line at ω_k ≥ 0, and the −ω_F line as the conjugate of the +ω_F line at −ω_k
        let k_hi = (((wf + v * bcut) / dw).floor() as usize).min(omegas.len() - 1);
        let k_lo = ((wf - v * bcut) / dw).ceil().max(0.0) as usize;
        for k in k_lo..=k_hi {
            let beta = (omegas[k] - wf) / v;
            if beta.abs() <= bcut {
                x[k] += term(beta).unwrap_or_default();
            }
        }
        let k_neg = (((v * bcut - wf) / dw).floor().max(-1.0)) as i64;
        for k in 0..=k_neg.min(omegas.len() as i64 - 1) {
            let beta = (-omegas[k as usize] - wf) / v;
            if beta.abs() <= bcut {
                x[k as usize] += term(beta).unwrap_or_default().conj();
            }
        }
    }
    if x.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(PassageError::Invalid {
            key: "source term",
            reason: "non-finite total support force".into(),
        });
    }
    let bands = band_levels_of(&[x], &omegas, opts.df_hz, n_lo, n_hi);
    let irr = irregularity_levels(site, opts)?;
    Ok(SourceTerm {
        variant: variant.name(),
        speed_m_s: v,
        bands: irr.iter().map(|(b, _)| *b).collect::<Vec<Band>>(),
        transfer_db: bands.iter().zip(&irr).map(|((_, lf), (_, lr))| lf - lr).collect(),
        irregularity_db: irr.iter().map(|(_, l)| *l).collect(),
    })
}
