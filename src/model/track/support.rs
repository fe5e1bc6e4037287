//! Support forces (the paper's Eqs. 15–17) and their time histories.
//!
//! For a wheel k at y_k (t = 0) carrying the line ω_F with amplitude F̄_k, the cell-0 support
//! force at response frequency ω is (1/v)·F̄_k·e^{iβy_k}·R̂(ω, β), β = (ω − ω_F)/v, with R̂ the
//! cell solve for the unit Floquet load e^{−iβy}; in cell n it is multiplied by e^{−iβnL_s}
//! (Eq. 16). Eq. 17 sums the lines: the static axle loads P0 (ω_F = 0, a moving constant load),
//! every +ω_F line and its conjugate −ω_F line, so F(−ω) = F(ω)* holds for the result.
//!
//! Compact representation: the per-(ω, ω_F) cell-0 solve is [`super::cell::CellResponse`]
//! (exposed by `TrackModel::cell_response`), from which any cell follows by e^{−iβnL_s}. The
//! product delivered here is the per-support spectra over a window (every spring — or fastener —
//! whose cell overlaps the window) on the grid ω_k = 2πk·Δf, k = 0..N/2, plus time histories by
//! inverse FFT: f(t_n) = Δf·Σ_k X_k e^{i2πkn/N}, t_n = n/(NΔf), X_{N−k} = X_k*; the record is
//! periodic with period T = 1/Δf, which must cover the passage.
//!
//! Coverage: the grid must reach the highest excitation line plus the Floquet spread v·β_cut/2π
//! (lines beyond |β| > β_cut are dropped, so that is the full support of the spectra); a grid that
//! does not is rejected with [`TrackError::GridCoverage`] rather than silently truncated.
//!
//! Cost: one cell solve per (ω_k, line) with |β| ≤ β_cut (lines = 2N_F + 1), rayon-parallel over
//! ω_k; memory O(N_points·N) for the spectra and histories.

use super::cell::{Cell, CellResponse};
use super::coupling::{RailSide, Wheel, WheelForces};
use super::error::TrackError;
use super::sweep::LineSweep;
use crate::model::C64;
use rayon::prelude::*;
use std::f64::consts::PI;

/// Frequency grid of the support-force spectra and time histories.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyGrid {
    /// Frequency step Δf, Hz (record length T = 1/Δf).
    pub df_hz: f64,
    /// Number of time samples N (even); spectra have N/2 + 1 bins, f_max = N·Δf/2.
    pub n_time: usize,
}

impl FrequencyGrid {
    /// Grid covering `f_max_hz` (rounded up to an even N) with step `df_hz`. For a band up to
    /// f_band at speed v with β_cut the caller should take f_max ≥ f_band + v·β_cut/2π.
    pub fn covering(f_max_hz: f64, df_hz: f64) -> Self {
        let n = (2.0 * f_max_hz / df_hz).ceil() as usize;
        FrequencyGrid { df_hz, n_time: n + n % 2 }
    }
    /// Angular frequencies ω_k ≥ 0, rad/s.
    pub fn omegas(&self) -> Vec<f64> {
        (0..=self.n_time / 2).map(|k| 2.0 * PI * self.df_hz * k as f64).collect()
    }
}

/// Track window: supports whose cell overlaps [centre − half, centre + half] (m).
#[derive(Debug, Clone, PartialEq)]
pub struct TrackWindow {
    /// Window centre (the receiver), m.
    pub centre_m: f64,
    /// Half length, m (the paper's ground model: ≥ 50).
    pub half_length_m: f64,
}

/// Which supports to report.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SupportKind {
    /// Steel springs under the slab (FST).
    Springs,
    /// Fasteners (ordinary track; on a rigid base the only supports).
    Fasteners,
}

/// Options of the support-force computation.
#[derive(Debug, Clone, PartialEq)]
pub struct SupportOptions {
    /// Which supports.
    pub kind: SupportKind,
    /// |β| above which a line's contribution is dropped, rad/m.
    pub beta_cut: f64,
}

/// One support point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportPoint {
    /// Cell index n (cell n spans [nL_s, (n+1)L_s)).
    pub cell: i64,
    /// Index within the cell.
    pub index: usize,
    /// Side.
    pub side: RailSide,
    /// Lateral position, m.
    pub x_m: f64,
    /// Position along the track, m.
    pub y_m: f64,
}

/// Support-force spectra (N·s, continuous transform) and time histories (N).
#[derive(Debug, Clone, PartialEq)]
pub struct SupportForces {
    /// ω_k, rad/s.
    pub omega: Vec<f64>,
    /// Support points.
    pub points: Vec<SupportPoint>,
    /// spectra\[p\]\[k\] = F_p(ω_k).
    pub spectra: Vec<Vec<C64>>,
    /// Time step, s.
    pub dt_s: f64,
    /// histories\[p\]\[n\] = F_p(t_n).
    pub histories: Vec<Vec<f64>>,
}

/// One excitation line: frequency and amplitude per wheel.
struct Line {
    omega_f: f64,
    amp: Vec<C64>,
}

fn lines(forces: &WheelForces, static_loads: &[f64]) -> Vec<Line> {
    let mut v =
        vec![Line { omega_f: 0.0, amp: static_loads.iter().map(|p| C64::new(*p, 0.0)).collect() }];
    for (wf, f) in forces.omega_f.iter().zip(&forces.forces) {
        v.push(Line { omega_f: *wf, amp: f.clone() });
        v.push(Line { omega_f: -*wf, amp: f.iter().map(|z| z.conj()).collect() });
    }
    v
}

/// Support points of a cell layout in the window.
pub fn window_points(cell: &Cell, kind: SupportKind, window: &TrackWindow) -> Vec<SupportPoint> {
    let ls = cell.period;
    let n0 = ((window.centre_m - window.half_length_m) / ls).floor() as i64;
    let n1 = ((window.centre_m + window.half_length_m) / ls).floor() as i64;
    let (ys, x) = support_positions(cell, kind);
    let sides: &[RailSide] =
        if cell.slab.is_some() { &[RailSide::Left, RailSide::Right] } else { &[RailSide::Left] };
    let mut pts = Vec::new();
    for n in n0..=n1 {
        for &side in sides {
            for (i, y) in ys.iter().enumerate() {
                let xs = if side == RailSide::Left { -x } else { x };
                pts.push(SupportPoint { cell: n, index: i, side, x_m: xs, y_m: n as f64 * ls + y });
            }
        }
    }
    pts
}

/// Cell-0 support forces for a unit load on the left rail, per side: (left-side, right-side).
pub(crate) fn cell_forces(r: &CellResponse, kind: SupportKind) -> (&[C64], &[C64]) {
    match kind {
        SupportKind::Springs => (&r.spring_loaded, &r.spring_other),
        SupportKind::Fasteners => (&r.fastener_loaded, &r.fastener_other),
    }
}

/// Support-force spectra and time histories over a window (Eqs. 15–17), one cell solve per
/// (ω_k, line): the reference.
#[allow(clippy::too_many_arguments)]
pub fn support_forces(
    cell: &Cell,
    v: f64,
    wheels: &[Wheel],
    static_loads_n: &[f64],
    forces: &WheelForces,
    grid: &FrequencyGrid,
    window: &TrackWindow,
    opts: &SupportOptions,
) -> Result<SupportForces, TrackError> {
    check_inputs(cell, v, wheels, static_loads_n, forces, grid, opts)?;
    let lns = lines(forces, static_loads_n);
    let solve = |_line: usize, om: f64, beta: f64, fl: &mut [C64], fo: &mut [C64]| {
        let r = cell.solve_moving(om, beta)?;
        let (l, o) = cell_forces(&r, opts.kind);
        fl.copy_from_slice(l);
        // A rigid base has one rail and no other side (assemble then reads `fl` only).
        if o.len() == fo.len() {
            fo.copy_from_slice(o);
        } else {
            fo.fill(C64::new(0.0, 0.0));
        }
        Ok(true)
    };
    assemble(cell, v, wheels, &lns, grid, window, opts, &solve)
}

/// As [`support_forces`], with the cell-0 forces interpolated from one reduced β sweep per line
/// instead of solved per (ω_k, line): `static_sweep` is the sweep of the static line ω_F = 0
/// (None only when every static load is 0) and `sweeps[f]` that of `forces.omega_f[f]`, all of
/// the kind `opts.kind` and covering the β cut.
/// The conjugate line −ω_F needs no sweep of its own: R̂(ω, β) = R̂(−ω, −β)* (sgn ω damping), and
/// (−ω_k, −β) lies on the +ω_F line.
#[allow(clippy::too_many_arguments)]
pub fn support_forces_from_sweeps(
    cell: &Cell,
    v: f64,
    wheels: &[Wheel],
    static_loads_n: &[f64],
    forces: &WheelForces,
    static_sweep: Option<&LineSweep>,
    sweeps: &[LineSweep],
    grid: &FrequencyGrid,
    window: &TrackWindow,
    opts: &SupportOptions,
) -> Result<SupportForces, TrackError> {
    check_inputs(cell, v, wheels, static_loads_n, forces, grid, opts)?;
    if sweeps.len() != forces.omega_f.len() {
        return Err(TrackError::Dimension {
            what: "line sweeps",
            expected: forces.omega_f.len(),
            got: sweeps.len(),
        });
    }
    if static_sweep.is_none() && static_loads_n.iter().any(|p| *p != 0.0) {
        return Err(TrackError::Invalid {
            key: "static_sweep".into(),
            reason: "static axle loads need the sweep of the ω_F = 0 line".into(),
        });
    }
    let per_side = support_positions(cell, opts.kind).0.len();
    let tagged = static_sweep.map(|s| (0.0, s)).into_iter();
    let tagged = tagged.chain(forces.omega_f.iter().copied().zip(sweeps));
    for (i, (want, s)) in tagged.enumerate() {
        if (s.omega_f() - want).abs() > 1e-9 * want.abs().max(1.0) {
            return Err(TrackError::Invalid {
                key: "sweeps".into(),
                reason: format!("sweep {i} is of ω_F = {} rad/s, not {want}", s.omega_f()),
            });
        }
        if s.supports_per_side() != per_side || s.cell_limit() < opts.beta_cut * (1.0 - 1e-12) {
            return Err(TrackError::Invalid {
                key: "sweeps".into(),
                reason: format!(
                    "sweep {i} holds {} supports per side up to |β| = {} rad/m; the support \
                     forces need {per_side} up to {} rad/m",
                    s.supports_per_side(),
                    s.cell_limit(),
                    opts.beta_cut
                ),
            });
        }
    }
    let lns = lines(forces, static_loads_n);
    // lines() order: the static line, then +ω_F and −ω_F per excitation line
    let interp = |line: usize, _om: f64, beta: f64, fl: &mut [C64], fo: &mut [C64]| {
        let ok = match line {
            0 => static_sweep.is_some_and(|s| s.support_forces(beta, fl, fo)),
            l if l % 2 == 1 => sweeps[(l - 1) / 2].support_forces(beta, fl, fo),
            l => {
                let ok = sweeps[(l - 2) / 2].support_forces(-beta, fl, fo);
                for z in fl.iter_mut().chain(fo.iter_mut()) {
                    *z = z.conj();
                }
                ok
            }
        };
        Ok(ok)
    };
    assemble(cell, v, wheels, &lns, grid, window, opts, &interp)
}

/// The support positions of `kind` along a cell (m) and their lateral half spacing (m).
fn support_positions(cell: &Cell, kind: SupportKind) -> (&[f64], f64) {
    match kind {
        SupportKind::Springs => (&cell.spring_y, cell.spring_x),
        SupportKind::Fasteners => (&cell.fastener_y, cell.rail_x),
    }
}

fn check_inputs(
    cell: &Cell,
    v: f64,
    wheels: &[Wheel],
    static_loads_n: &[f64],
    forces: &WheelForces,
    grid: &FrequencyGrid,
    opts: &SupportOptions,
) -> Result<(), TrackError> {
    let nw = wheels.len();
    if static_loads_n.len() != nw {
        return Err(TrackError::Dimension {
            what: "static loads per wheel",
            expected: nw,
            got: static_loads_n.len(),
        });
    }
    for f in &forces.forces {
        if f.len() != nw {
            return Err(TrackError::Dimension {
                what: "wheel forces per line",
                expected: nw,
                got: f.len(),
            });
        }
    }
    if opts.kind == SupportKind::Springs && cell.slab.is_none() {
        return Err(TrackError::Invalid {
            key: "support.kind".into(),
            reason: "a rigid base has no springs; use Fasteners".into(),
        });
    }
    if grid.n_time < 2
        || grid.n_time % 2 != 0
        || grid.df_hz.is_nan()
        || grid.df_hz <= 0.0
        || grid.df_hz.is_infinite()
    {
        return Err(TrackError::Invalid {
            key: "grid".into(),
            reason: "n_time must be even ≥ 2 and df_hz > 0".into(),
        });
    }
    // Coverage (enforced): the top line plus the β·v spread must lie on the grid.
    let line_hz = forces.omega_f.iter().fold(0.0f64, |m, w| m.max(w.abs())) / (2.0 * PI);
    let spread_hz = v * opts.beta_cut / (2.0 * PI);
    let f_max_hz = grid.df_hz * (grid.n_time / 2) as f64;
    if f_max_hz < (line_hz + spread_hz) * (1.0 - 1e-9) {
        return Err(TrackError::GridCoverage {
            f_max_hz,
            line_hz,
            spread_hz,
            required_hz: line_hz + spread_hz,
        });
    }
    Ok(())
}

/// Cell-0 forces of the loaded-side and other-side supports at (line index, ω, β) into the two
/// slices; Ok(false) skips the pair.
type CellForcesFn<'a> =
    dyn Fn(usize, f64, f64, &mut [C64], &mut [C64]) -> Result<bool, TrackError> + Sync + 'a;

/// Eqs. 15–17 over the window from per-(line, ω_k) cell-0 forces.
#[allow(clippy::too_many_arguments)]
fn assemble(
    cell: &Cell,
    v: f64,
    wheels: &[Wheel],
    lns: &[Line],
    grid: &FrequencyGrid,
    window: &TrackWindow,
    opts: &SupportOptions,
    cell_forces_at: &CellForcesFn,
) -> Result<SupportForces, TrackError> {
    let nw = wheels.len();
    let points = window_points(cell, opts.kind, window);
    let omegas = grid.omegas();
    let ls = cell.period;
    let npts = points.len();
    let per_side = support_positions(cell, opts.kind).0.len();
    // per ω_k: spectrum value for every point
    let cols: Result<Vec<Vec<C64>>, TrackError> = omegas
        .par_iter()
        .map(|&om| {
            let mut col = vec![C64::new(0.0, 0.0); npts];
            if nw == 0 {
                return Ok(col);
            }
            let mut fl = vec![C64::new(0.0, 0.0); per_side];
            let mut fo = vec![C64::new(0.0, 0.0); per_side];
            for (l, ln) in lns.iter().enumerate() {
                let beta = (om - ln.omega_f) / v;
                if beta.abs() > opts.beta_cut {
                    continue;
                }
                let mut cl = C64::new(0.0, 0.0);
                let mut cr = C64::new(0.0, 0.0);
                for (w, a) in wheels.iter().zip(&ln.amp) {
                    let t = *a * C64::new(0.0, beta * w.y_m).exp();
                    match w.side {
                        RailSide::Left => cl += t,
                        RailSide::Right => cr += t,
                    }
                }
                if cl.norm() == 0.0 && cr.norm() == 0.0 {
                    continue;
                }
                if !cell_forces_at(l, om, beta, &mut fl, &mut fo)? {
                    continue;
                }
                for (p, pt) in points.iter().enumerate() {
                    let ph = C64::new(0.0, -beta * pt.cell as f64 * ls).exp() / v;
                    let val = match (pt.side, cell.slab.is_some()) {
                        (_, false) => (cl + cr) * fl[pt.index],
                        (RailSide::Left, true) => cl * fl[pt.index] + cr * fo[pt.index],
                        (RailSide::Right, true) => cl * fo[pt.index] + cr * fl[pt.index],
                    };
                    col[p] += val * ph;
                }
            }
            Ok(col)
        })
        .collect();
    let cols = cols?;
    let mut spectra = vec![Vec::with_capacity(omegas.len()); npts];
    for col in &cols {
        for (p, z) in col.iter().enumerate() {
            spectra[p].push(*z);
        }
    }
    let histories = spectra.par_iter().map(|s| time_history(s, grid)).collect::<Vec<_>>();
    Ok(SupportForces {
        omega: omegas,
        points,
        spectra,
        dt_s: 1.0 / (grid.n_time as f64 * grid.df_hz),
        histories,
    })
}

/// Real time history from the one-sided spectrum X_k = F(2πkΔf), k = 0..N/2 (N·s):
/// f(t_n) = Δf·Σ_{k=0}^{N−1} X_k e^{i2πkn/N} with X_{N−k} = X_k*.
pub fn time_history(spec: &[C64], grid: &FrequencyGrid) -> Vec<f64> {
    let n = grid.n_time;
    let mut full = vec![C64::new(0.0, 0.0); n];
    for (k, z) in spec.iter().enumerate().take(n / 2 + 1) {
        full[k] = *z;
        if k > 0 && k < n / 2 {
            full[n - k] = z.conj();
        }
    }
    full[n / 2] = C64::new(full[n / 2].re, 0.0);
    let mut planner = rustfft::FftPlanner::<f64>::new();
    let fft = planner.plan_fft_inverse(n);
    fft.process(&mut full);
    full.iter().map(|z| z.re * grid.df_hz).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn inverse_fft_normalisation_gaussian_pulse() {
        // f(t) = exp(−(t − t0)²/(2σ²))  ↔  F(ω) = σ√(2π)·e^{−σ²ω²/2}·e^{−iωt0}
        let grid = FrequencyGrid { df_hz: 0.25, n_time: 256 };
        let (s, t0) = (0.05, 1.3);
        let spec: Vec<C64> = grid
            .omegas()
            .iter()
            .map(|&w| {
                C64::from_polar(s * (2.0 * PI).sqrt() * (-(s * w).powi(2) / 2.0).exp(), -w * t0)
            })
            .collect();
        let h = time_history(&spec, &grid);
        let dt = 1.0 / (grid.n_time as f64 * grid.df_hz);
        for (n, v) in h.iter().enumerate() {
            let t = n as f64 * dt;
            let want = (-(t - t0).powi(2) / (2.0 * s * s)).exp();
            assert!((v - want).abs() < 1e-9, "n={n}: {v} vs {want}");
        }
    }
}
