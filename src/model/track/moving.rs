//! Time-averaged moving receptance (track-model §3.5): ᾱ_jk(Ω, v) = (1/2π)∫ e^{−iβs} S(β, Ω + βv) dβ
//! with s = y_j − y_k (receiver minus source) and S the n = 0 rail amplitude of the cell solve
//! (loaded rail: "same rail"; unloaded rail: "other rail"). Not symmetric in s (Doppler).
//!
//! Quadrature over β ∈ [−B_out, B_out]: composite Gauss–Legendre with fine panels (default half a
//! cell Brillouin zone, ≤ 0.25 rad/m) for |β| ≤ B_in and coarser ones beyond, a breakpoint at
//! β = −Ω/v where sgn(ω) switches the hysteretic damping, and the analytic free-rail tail
//! ∫_{|β|>B_out} e^{−iβs}/(EI*β⁴) dβ. One β sweep serves all offsets (cost: one cell solve per β
//! point; rayon-parallel over β).
//!
//! Decision (the paper's Eq. 7 is single-frequency): A_rail is the n = 0 average. The parametric
//! harmonics ᾱ_(n), n ≠ 0 (wheel response at Ω − 2πnv/L_s from a load at Ω) are neglected in the
//! coupling; [`moving_harmonic`] evaluates them for the rigid-base single-pad cell as a diagnostic.

use super::cell::Cell;
use super::error::TrackError;
use super::quad::composite_breaks;
use crate::model::C64;
use rayon::prelude::*;
use std::f64::consts::PI;

/// β quadrature settings, rad/m.
#[derive(Debug, Clone, PartialEq)]
pub struct BetaQuadrature {
    /// Fine region |β| ≤ inner_limit.
    pub inner_limit: f64,
    /// Fine panel width.
    pub inner_panel: f64,
    /// Integration limit B_out (a free-rail tail is added beyond).
    pub outer_limit: f64,
    /// Coarse panel width.
    pub outer_panel: f64,
    /// Gauss points per panel.
    pub order: usize,
}

impl BetaQuadrature {
    /// Defaults for a cell of length `period` with fasteners at `spacing`.
    pub fn for_cell(period: f64, spacing: f64) -> Self {
        BetaQuadrature {
            inner_limit: 2.0 * PI / spacing,
            inner_panel: (PI / period).min(0.25),
            outer_limit: 10.0 * 2.0 * PI / spacing,
            outer_panel: 1.0,
            order: 6,
        }
    }

    /// Nodes and weights; `kink` adds a breakpoint (sgn ω switch).
    pub fn nodes(&self, kink: Option<f64>) -> (Vec<f64>, Vec<f64>) {
        let mut br = Vec::new();
        let bi = self.inner_limit.min(self.outer_limit);
        let ni = (2.0 * bi / self.inner_panel).ceil().max(1.0) as usize;
        for p in 0..=ni {
            br.push(-bi + 2.0 * bi * p as f64 / ni as f64);
        }
        if self.outer_limit > bi {
            let no = ((self.outer_limit - bi) / self.outer_panel).ceil().max(1.0) as usize;
            for p in 1..=no {
                let b = bi + (self.outer_limit - bi) * p as f64 / no as f64;
                br.push(b);
                br.push(-b);
            }
        }
        if let Some(k) = kink {
            if k.abs() < self.outer_limit {
                br.push(k);
            }
        }
        br.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
        br.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        composite_breaks(&br, self.order)
    }
}

/// Moving receptances at the requested offsets (m/N).
#[derive(Debug, Clone, PartialEq)]
pub struct MovingReceptance {
    /// Excitation frequency Ω = ω_F, rad/s.
    pub omega_f: f64,
    /// Speed, m/s.
    pub speed: f64,
    /// Offsets s = y_receiver − y_source, m.
    pub offsets_m: Vec<f64>,
    /// Same-rail ᾱ(s).
    pub same_rail: Vec<C64>,
    /// Other-rail ᾱ(s) (zero on a rigid base, where the rails are independent).
    pub other_rail: Vec<C64>,
}

/// ᾱ(Ω, v) at `offsets` for a cell.
pub fn moving_receptance(
    cell: &Cell,
    omega_f: f64,
    v: f64,
    offsets: &[f64],
    quad: &BetaQuadrature,
) -> Result<MovingReceptance, TrackError> {
    let kink = if v > 0.0 { Some(-omega_f / v) } else { None };
    let (bs, ws) = quad.nodes(kink);
    let vals: Result<Vec<(C64, C64)>, TrackError> = bs
        .par_iter()
        .map(|&b| {
            let r = cell.solve_moving(omega_f + b * v, b)?;
            Ok((r.s_loaded, r.s_other))
        })
        .collect();
    let vals = vals?;
    let b_out = quad.outer_limit;
    let mut same = Vec::with_capacity(offsets.len());
    let mut other = Vec::with_capacity(offsets.len());
    for &s in offsets {
        let mut a = C64::new(0.0, 0.0);
        let mut o = C64::new(0.0, 0.0);
        for ((b, w), (sl, so)) in bs.iter().zip(&ws).zip(&vals) {
            let e = C64::new(0.0, -b * s).exp() * *w;
            a += e * sl;
            o += e * so;
        }
        a += free_rail_tails(cell, omega_f, v, b_out, s);
        same.push(a / (2.0 * PI));
        other.push(o / (2.0 * PI));
    }
    if same.iter().chain(&other).any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(TrackError::NonFinite {
            context: "moving receptance",
            omega: omega_f,
            beta: 0.0,
        });
    }
    Ok(MovingReceptance {
        omega_f,
        speed: v,
        offsets_m: offsets.to_vec(),
        same_rail: same,
        other_rail: other,
    })
}

/// The free-rail tails ∫_{|β|>B} e^{−iβs}/(EI*β⁴) dβ of the ᾱ integral, both sides (m/N·2π).
pub(crate) fn free_rail_tails(cell: &Cell, omega_f: f64, v: f64, b_out: f64, s: f64) -> C64 {
    let mut a = C64::new(0.0, 0.0);
    for sign in [1.0, -1.0] {
        let ei = cell.rail.ei_star(omega_f + sign * b_out * v);
        let t = if s.abs() * b_out < 1.0 {
            C64::new(1.0 / (3.0 * b_out.powi(3)), 0.0)
        } else {
            // leading term of integration by parts
            C64::new(0.0, -sign * b_out * s).exp() / (C64::new(0.0, sign * s) * b_out.powi(4))
        };
        a += t / ei;
    }
    a
}

/// Diagnostic: n-th parametric harmonic ᾱ_(n) (track-model §3.5) of the single-pad rigid-base
/// cell (`cell` must have one fastener per period): the wheel's rail displacement at frequency
/// Ω − 2πnv/L from a unit load at Ω, time-averaged. n = 0 reproduces [`moving_receptance`].
pub fn moving_harmonic(
    cell: &Cell,
    omega_f: f64,
    v: f64,
    n: i64,
    quad: &BetaQuadrature,
) -> Result<C64, TrackError> {
    if cell.fastener_y.len() != 1 || cell.slab.is_some() {
        return Err(TrackError::Invalid {
            key: "moving_harmonic".into(),
            reason: "defined here for the rigid-base single-pad cell only".into(),
        });
    }
    let kink = if v > 0.0 { Some(-omega_f / v) } else { None };
    let (bs, ws) = quad.nodes(kink);
    let l = cell.period;
    let vals: Result<Vec<C64>, TrackError> = bs
        .par_iter()
        .zip(ws.par_iter())
        .map(|(&b, &w)| {
            let om = omega_f + b * v;
            let r = cell.solve_moving(om, b)?;
            if n == 0 {
                return Ok(r.s_loaded * w);
            }
            // u(y) = S e^{−iβy} − R0 G'(y)/EI*; harmonic n of e^{iβy}u(y) along y:
            // −R0·H(β + 2πn/L)/L (Poisson term n of G', with e^{−i2πny/L}).
            let xi = b + 2.0 * PI * n as f64 / l;
            let h = cell.rail.h(xi, om);
            Ok(-r.fastener_loaded[0] * h / l * w)
        })
        .collect();
    Ok(vals?.iter().sum::<C64>() / (2.0 * PI))
}
