//! A reduced β sweep along one excitation line ω = ω_F + βv, shared by Eq. 14 and the total
//! support force (the fast, calibration-grade source term; `model::source_term_swept`).
//!
//! The full model solves the Floquet cell at every node of the ᾱ quadrature (≈ 2150 per ω_F)
//! and again on the support-force grid. Here:
//! * **cell nodes** (|β| ≤ B_c, default 2 rad/m, panels 0.25 rad/m × 6 Gauss points): one
//!   cell solve each; its n = 0 rail amplitudes feed ᾱ and its total support force
//!   F_tot(β) = Σ over the cell's supports (both sides) feeds Eqs. 15–17. B_c must exceed the
//!   slab's flexural wavenumber over the band (≈ 1.3 rad/m at 105 Hz for CFST) and must reach
//!   the support β cut (2 rad/m in a passage).
//! * **rail nodes** (B_c < |β| ≤ B_out, the panels of the full quadrature): for wavelengths
//!   shorter than 2π/B_c the slab's bending stiffness EI_sβ⁴ exceeds the fasteners' k_r/L by
//!   ≥ 20× (CFST, B_c = 2 rad/m), so the slab is effectively rigid for the load and the cell reduces exactly to
//!   the rail on pads over a rigid base (the supercell test): a closed-form 2×2 bordered solve,
//!   O(1). The other rail's amplitude is neglected there (it is carried by the slab only).
//! * the free-rail tails beyond B_out, as in [`super::moving`].
//!
//! ᾱ(s) = (1/2π)Σ w·S·e^{−iβs} for all wheel offsets uses per-panel recurrences of e^{−iβs}
//! (one exp per panel-width change instead of one per node). F_tot between cell nodes is the
//! degree-(order − 1) Lagrange interpolant of F_tot(β)e^{iβc} on the panel's Gauss nodes
//! (c: centre of the supports, which removes the e^{−iβc} phase ramp of the cell load). Pure.

use super::cell::Cell;
use super::error::TrackError;
use super::moving::{free_rail_tails, BetaQuadrature, MovingReceptance};
use super::quad::gauss_legendre;
use super::rail::lattice;
use super::support::{cell_forces, SupportKind};
use crate::model::C64;
use std::f64::consts::PI;

/// Settings of the reduced sweep, rad/m.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSettings {
    /// Cell solves for |β| ≤ this.
    pub cell_limit: f64,
    /// Panel width in the cell region.
    pub cell_panel: f64,
    /// Gauss points per panel (everywhere).
    pub order: usize,
}

impl Default for SweepSettings {
    fn default() -> Self {
        SweepSettings { cell_limit: 2.0, cell_panel: 0.25, order: 6 }
    }
}

#[derive(Debug, Clone)]
struct Panel {
    centre: f64,
    half: f64,
    cell: bool,
}

/// One line's sweep: nodes, weights and the per-node values.
#[derive(Debug, Clone)]
pub struct LineSweep {
    omega_f: f64,
    v: f64,
    gx: Vec<f64>,
    bary: Vec<f64>,
    panels: Vec<Panel>,
    /// Per node (panel-major): w·S_same, w·S_other.
    ws_same: Vec<C64>,
    ws_other: Vec<C64>,
    /// Per node of cell panels (others 0): F_tot(β)·e^{iβc}.
    total: Vec<C64>,
    /// Per node of cell panels (others 0), 2·N_s values: the cell's loaded-side then
    /// other-side force of support j times e^{iβy_j} (its own phase ramp removed, so the
    /// interpolant is smooth), N_s = the supports of `kind` per side.
    supports: Vec<C64>,
    support_y: Vec<f64>,
    centre: f64,
    outer_limit: f64,
    cell_limit: f64,
}

/// n = 0 rail amplitude S (m/N·m) of the rail on pads over a rigid base (one pad per period L)
/// for the unit moving Floquet load: the cell's bordered system with one fastener,
/// S̃(EI*β⁴ − mω²)L/k0 + R = L, −S̃ + (k0G'_β(0)/EI* + k0/k_r*)R = 0.
pub fn rigid_pad_amplitude(cell: &Cell, omega: f64, beta: f64) -> Result<C64, TrackError> {
    let k0 = cell.kr;
    let l = cell.fastener_spacing;
    let krs = C64::new(cell.kr, omega * cell.cr);
    let ei = cell.rail.ei_star(omega);
    let lam = cell.rail.lambda(omega);
    let (_, gp) = lattice(0.0, beta, lam, l);
    let a00 = (ei * beta.powi(4) - cell.rail.mass * omega * omega) * (l / k0);
    let a11 = gp * k0 / ei + k0 / krs;
    let s = C64::new(l, 0.0) / ((a00 + a11.inv()) * k0);
    if !(s.re.is_finite() && s.im.is_finite()) {
        return Err(TrackError::NonFinite { context: "rigid-pad amplitude", omega, beta });
    }
    Ok(s)
}

impl LineSweep {
    /// Sweep the line ω = ω_F + βv of `cell`; `outer` supplies the rail-node panels (its fine
    /// region and limit) and `kind` the supports summed into F_tot.
    pub fn new(
        cell: &Cell,
        omega_f: f64,
        v: f64,
        kind: SupportKind,
        set: &SweepSettings,
        outer: &BetaQuadrature,
    ) -> Result<Self, TrackError> {
        super::error::positive("sweep.cell_limit", set.cell_limit, "cell-solve β limit")?;
        super::error::positive("sweep.cell_panel", set.cell_panel, "cell panel width")?;
        if set.order < 2 {
            return Err(TrackError::Invalid {
                key: "sweep.order".into(),
                reason: "at least 2 Gauss points per panel".into(),
            });
        }
        let bc = set.cell_limit.min(outer.outer_limit);
        let mut br = Vec::new();
        let nc = (2.0 * bc / set.cell_panel).ceil().max(1.0) as usize;
        for p in 0..=nc {
            br.push(-bc + 2.0 * bc * p as f64 / nc as f64);
        }
        let mut push_region = |a: f64, b: f64, width: f64| {
            if b > a {
                let n = ((b - a) / width).ceil().max(1.0) as usize;
                for p in 1..=n {
                    let x = a + (b - a) * p as f64 / n as f64;
                    br.push(x);
                    br.push(-x);
                }
            }
        };
        let fine_to = outer.inner_limit.min(outer.outer_limit);
        push_region(bc, fine_to, outer.inner_panel);
        push_region(bc.max(fine_to), outer.outer_limit, outer.outer_panel);
        let kink = -omega_f / v;
        if kink.abs() < outer.outer_limit {
            br.push(kink);
        }
        br.sort_by(f64::total_cmp);
        br.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        let (gx, gw) = gauss_legendre(set.order);
        let panels: Vec<Panel> = br
            .windows(2)
            .map(|w| Panel {
                centre: 0.5 * (w[0] + w[1]),
                half: 0.5 * (w[1] - w[0]),
                cell: w[0] >= -bc - 1e-12 && w[1] <= bc + 1e-12,
            })
            .collect();
        let support_y = match kind {
            SupportKind::Springs => cell.spring_y.clone(),
            SupportKind::Fasteners => cell.fastener_y.clone(),
        };
        let ns = support_y.len();
        let centre = mean(&support_y);
        let nodes: Vec<(f64, f64, bool)> = panels
            .iter()
            .flat_map(|p| {
                gx.iter().zip(&gw).map(move |(x, w)| (p.centre + p.half * x, p.half * w, p.cell))
            })
            .collect();
        use rayon::prelude::*;
        let zero = C64::new(0.0, 0.0);
        type NodeValues = (C64, C64, C64, Vec<C64>);
        let vals: Result<Vec<NodeValues>, TrackError> = nodes
            .par_iter()
            .map(|&(b, w, in_cell)| {
                let om = omega_f + b * v;
                if in_cell {
                    let r = cell.solve_moving(om, b)?;
                    let (fl, fo) = cell_forces(&r, kind);
                    if fl.len() != ns || !(fo.is_empty() || fo.len() == ns) {
                        return Err(TrackError::Dimension {
                            what: "support forces per cell solve",
                            expected: ns,
                            got: fl.len().max(fo.len()),
                        });
                    }
                    let tot: C64 = fl.iter().chain(fo).sum();
                    let ramps: Vec<C64> =
                        support_y.iter().map(|&y| C64::new(0.0, b * y).exp()).collect();
                    let mut per: Vec<C64> = fl
                        .iter()
                        .zip(&ramps)
                        .chain(fo.iter().zip(&ramps))
                        .map(|(f, e)| f * e)
                        .collect();
                    // A rigid base has no other side: its forces are 0.
                    per.resize(2 * ns, zero);
                    Ok((r.s_loaded * w, r.s_other * w, tot * C64::new(0.0, b * centre).exp(), per))
                } else {
                    let s = rigid_pad_amplitude(cell, om, b)?;
                    Ok((s * w, zero, zero, vec![zero; 2 * ns]))
                }
            })
            .collect();
        let vals = vals?;
        let n = gx.len();
        let bary: Vec<f64> = (0..n)
            .map(|j| 1.0 / (0..n).filter(|&m| m != j).map(|m| gx[j] - gx[m]).product::<f64>())
            .collect();
        Ok(LineSweep {
            omega_f,
            v,
            gx,
            bary,
            panels,
            ws_same: vals.iter().map(|x| x.0).collect(),
            ws_other: vals.iter().map(|x| x.1).collect(),
            total: vals.iter().map(|x| x.2).collect(),
            supports: vals.iter().flat_map(|x| x.3.iter().copied()).collect(),
            support_y,
            centre,
            outer_limit: outer.outer_limit,
            cell_limit: bc,
        })
    }

    /// Number of cell solves the sweep made.
    pub fn cell_solves(&self) -> usize {
        self.panels.iter().filter(|p| p.cell).count() * self.gx.len()
    }

    /// β range [−B_c, B_c] over which [`Self::total_force`] is defined, rad/m.
    pub fn cell_limit(&self) -> f64 {
        self.cell_limit
    }

    /// Time-averaged moving receptances at `offsets` (same and other rail), m/N.
    pub fn receptance(&self, cell: &Cell, offsets: &[f64]) -> MovingReceptance {
        use rayon::prelude::*;
        let n = self.gx.len();
        let pairs: Vec<(C64, C64)> = offsets
            .par_iter()
            .map(|&s| {
                let (mut a, mut o) = (C64::new(0.0, 0.0), C64::new(0.0, 0.0));
                let mut ex = vec![C64::new(0.0, 0.0); n];
                let (mut cur_half, mut step_dc): (Option<f64>, Option<f64>) = (None, None);
                let (mut e_c, mut step) = (C64::new(1.0, 0.0), C64::new(1.0, 0.0));
                for (p, pan) in self.panels.iter().enumerate() {
                    if p == 0 {
                        e_c = C64::new(0.0, -pan.centre * s).exp();
                    } else {
                        let dc = pan.centre - self.panels[p - 1].centre;
                        if step_dc.is_none_or(|d| (dc - d).abs() > 1e-12) {
                            step_dc = Some(dc);
                            step = C64::new(0.0, -dc * s).exp();
                            e_c = C64::new(0.0, -pan.centre * s).exp();
                        } else {
                            e_c *= step;
                        }
                    }
                    if cur_half.is_none_or(|h| (pan.half - h).abs() > 1e-12) {
                        cur_half = Some(pan.half);
                        for (e, x) in ex.iter_mut().zip(&self.gx) {
                            *e = C64::new(0.0, -pan.half * x * s).exp();
                        }
                    }
                    let k0 = p * n;
                    let same = &self.ws_same[k0..k0 + n];
                    if pan.cell {
                        let other = &self.ws_other[k0..k0 + n];
                        for ((e, ws), wo) in ex.iter().zip(same).zip(other) {
                            let e = e_c * e;
                            a += e * ws;
                            o += e * wo;
                        }
                    } else {
                        // rail nodes carry no other-rail amplitude
                        for (e, ws) in ex.iter().zip(same) {
                            a += e_c * e * ws;
                        }
                    }
                }
                a += free_rail_tails(cell, self.omega_f, self.v, self.outer_limit, s);
                (a / (2.0 * PI), o / (2.0 * PI))
            })
            .collect();
        MovingReceptance {
            omega_f: self.omega_f,
            speed: self.v,
            offsets_m: offsets.to_vec(),
            same_rail: pairs.iter().map(|p| p.0).collect(),
            other_rail: pairs.iter().map(|p| p.1).collect(),
        }
    }

    /// Total support force of cell 0 (both sides) for the unit moving Floquet load on the left
    /// rail at β (rad/m, |β| ≤ B_c), interpolated; None outside the cell region.
    pub fn total_force(&self, beta: f64) -> Option<C64> {
        if beta.abs() > self.cell_limit + 1e-12 {
            return None;
        }
        let idx = self.panels.partition_point(|p| p.centre + p.half < beta);
        let p = self.panels.get(idx.min(self.panels.len().saturating_sub(1)))?;
        if !p.cell {
            return None;
        }
        let xi = (beta - p.centre) / p.half;
        let k0 = idx.min(self.panels.len() - 1) * self.gx.len();
        let vals = &self.total[k0..k0 + self.gx.len()];
        // barycentric Lagrange interpolation on the panel's Gauss nodes
        let (mut num, mut den) = (C64::new(0.0, 0.0), 0.0);
        for (j, (&x, &b)) in self.gx.iter().zip(&self.bary).enumerate() {
            let d = xi - x;
            if d.abs() < 1e-14 {
                return Some(vals[j] * C64::new(0.0, -beta * self.centre).exp());
            }
            num += vals[j] * (b / d);
            den += b / d;
        }
        Some(num / den * C64::new(0.0, -beta * self.centre).exp())
    }

    /// Cell-0 force of every support of the sweep's kind (loaded side into `loaded`, other
    /// side into `other`, N per (N/m), as [`super::cell::CellResponse`]) for the unit moving
    /// Floquet load on the left rail at β (rad/m, |β| ≤ B_c), interpolated per support on the
    /// panel's Gauss nodes with its phase ramp e^{−iβy_j} restored; false outside the cell
    /// region (the outputs are then untouched). Both slices must hold N_s values.
    pub fn support_forces(&self, beta: f64, loaded: &mut [C64], other: &mut [C64]) -> bool {
        let ns = self.support_y.len();
        if beta.abs() > self.cell_limit + 1e-12 || loaded.len() != ns || other.len() != ns {
            return false;
        }
        let idx = self.panels.partition_point(|p| p.centre + p.half < beta);
        let idx = idx.min(self.panels.len().saturating_sub(1));
        let Some(p) = self.panels.get(idx) else { return false };
        if !p.cell {
            return false;
        }
        let n = self.gx.len();
        let xi = (beta - p.centre) / p.half;
        // barycentric weights of the panel's Gauss nodes at ξ (exact node: weight 1)
        let mut wts = vec![0.0; n];
        match self.gx.iter().position(|&x| (xi - x).abs() < 1e-14) {
            Some(j) => wts[j] = 1.0,
            None => {
                let mut den = 0.0;
                for ((w, &x), &b) in wts.iter_mut().zip(&self.gx).zip(&self.bary) {
                    *w = b / (xi - x);
                    den += *w;
                }
                for w in &mut wts {
                    *w /= den;
                }
            }
        }
        loaded.fill(C64::new(0.0, 0.0));
        other.fill(C64::new(0.0, 0.0));
        for (j, w) in wts.iter().enumerate() {
            let node = &self.supports[(idx * n + j) * 2 * ns..(idx * n + j + 1) * 2 * ns];
            for (o, z) in loaded.iter_mut().zip(&node[..ns]) {
                *o += z * *w;
            }
            for (o, z) in other.iter_mut().zip(&node[ns..]) {
                *o += z * *w;
            }
        }
        for ((l, o), &y) in loaded.iter_mut().zip(other.iter_mut()).zip(&self.support_y) {
            let e = C64::new(0.0, -beta * y).exp();
            *l *= e;
            *o *= e;
        }
        true
    }

    /// Supports per side in [`Self::support_forces`].
    pub fn supports_per_side(&self) -> usize {
        self.support_y.len()
    }

    /// Excitation frequency ω_F of the line, rad/s.
    pub fn omega_f(&self) -> f64 {
        self.omega_f
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}
