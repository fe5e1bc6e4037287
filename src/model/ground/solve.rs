//! The 2.5D ground model: mesh + assembled operator + one symbolic sparse factorisation, and
//! the solves per (ω, k_y) pair (a numeric factorisation with the shared symbolic analysis,
//! several right-hand sides per factorisation; `factor`), batched over pairs with rayon
//! (faer sequential inside: nested parallelism was 2.5× slower in this project).
//!
//! Reciprocity. Z(k_y)ᵀ = Z(−k_y) and P·Z(k_y)·P = Z(−k_y) with P flipping u_y (see
//! `element`), so the transfer G_ij(B ← A; k_y) from a unit load in direction j at A to the
//! displacement component i at B satisfies
//! **G_ij(B ← A; k_y) = s_i·s_j·G_ji(A ← B; k_y)**, s = (1, −1, 1) for (x, y, z):
//! swapping source and receiver keeps the wavenumber and flips the sign when exactly one of
//! the two directions is y. [`GroundModel::solve_grid_reciprocal`] uses it: with few
//! receivers and many loads it puts the unit loads at the receivers (3 right-hand sides per
//! receiver) and reads the response at the load points.

use super::assembly::Operator;
use super::factor::Symbolic;
use super::locate::{locate, Location, PointWeights};
use super::options::GroundOptions;
use super::section::Section;
use super::section_mesh::{build_mesh, Mesh};
use super::solver_error::SolverError;
use super::GroundError;
use crate::model::site::ModelSite;
use crate::model::C64;
use faer::Mat;
use rayon::prelude::*;

/// A force direction / displacement component.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Lateral.
    X = 0,
    /// Along the track.
    Y = 1,
    /// Vertical (positive downward).
    Z = 2,
}

impl Direction {
    /// All three, in component order.
    pub const ALL: [Direction; 3] = [Direction::X, Direction::Y, Direction::Z];
    /// The reciprocity sign s (−1 for y).
    pub fn sign(self) -> f64 {
        if self == Direction::Y {
            -1.0
        } else {
            1.0
        }
    }
}

/// A unit point load (1 N at y = 0; flat spectrum 1 in k_y) at (x, z) in `direction`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load {
    /// Lateral position, m.
    pub x_m: f64,
    /// Depth, m.
    pub z_m: f64,
    /// Force direction.
    pub direction: Direction,
}

/// A receiver point (x, z), m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Receiver {
    /// Lateral position, m.
    pub x_m: f64,
    /// Depth, m (0 on the surface).
    pub z_m: f64,
}

/// Responses of one (ω, k_y) pair: the transformed displacement (u_x, u_y, u_z) at each
/// receiver for each unit load, m²/N (i.e. m/N per rad/m; u(y) = (1/2π)∫û dk_y).
#[derive(Debug, Clone, PartialEq)]
pub struct Transfer {
    /// Angular frequency, rad/s.
    pub omega: f64,
    /// Along-track wavenumber, rad/m.
    pub k_y: f64,
    /// Number of receivers.
    pub n_receivers: usize,
    /// u[load · n_receivers + receiver] = [u_x, u_y, u_z].
    pub u: Vec<[C64; 3]>,
}

impl Transfer {
    /// Response at `receiver` to `load`.
    pub fn get(&self, load: usize, receiver: usize) -> [C64; 3] {
        self.u[load * self.n_receivers + receiver]
    }
}

/// The assembled model.
#[derive(Debug)]
pub struct GroundModel {
    /// The cross-section.
    pub section: Section,
    /// Numerical settings.
    pub options: GroundOptions,
    /// The mesh.
    pub mesh: Mesh,
    operator: Operator,
    symbolic: Symbolic,
}

impl GroundModel {
    /// The site's model (section from `[model.soil]`, `[model.tunnel]`).
    pub fn new(site: &ModelSite, opts: &GroundOptions) -> Result<GroundModel, GroundError> {
        GroundModel::from_section(Section::from_site(site, opts.fill_depth_m)?, *opts)
    }

    /// A model of any section (validation cases).
    pub fn from_section(
        section: Section,
        options: GroundOptions,
    ) -> Result<GroundModel, GroundError> {
        let mesh = build_mesh(&section, &options)?;
        let operator = Operator::new(&mesh, &options);
        let symbolic = Symbolic::new(&operator.pattern, options.solver).map_err(|e| {
            GroundError::Factorisation { omega: 0.0, k_y: 0.0, detail: format!("symbolic: {e}") }
        })?;
        Ok(GroundModel { section, options, mesh, operator, symbolic })
    }

    /// Number of DOFs.
    pub fn n_dofs(&self) -> usize {
        self.operator.pattern.n
    }

    /// Stored non-zeros of Z.
    pub fn nnz(&self) -> usize {
        self.operator.pattern.nnz()
    }

    /// Bytes of one numeric factor (the memory each concurrent pair needs for it), where
    /// the symbolic analysis knows it (`None` for the LU, whose fill is decided numerically).
    pub fn factor_bytes(&self) -> Option<usize> {
        self.symbolic.factor_bytes()
    }

    /// The support-level point of tube `tube` (0-based, sorted by x as in the section) at
    /// lateral offset `offset_m` from its axis: on the flat top of the invert fill.
    pub fn support_point(&self, tube: usize, offset_m: f64) -> Option<[f64; 2]> {
        let t = self.section.tubes.get(tube)?;
        (offset_m.abs() <= t.support_half_width_m())
            .then(|| [t.x_m + offset_m, t.support_depth_m()])
    }

    fn weights(
        &self,
        what: &'static str,
        index: usize,
        p: [f64; 2],
    ) -> Result<PointWeights, GroundError> {
        let err =
            |reason: String| GroundError::BadPoint { what, index, x_m: p[0], z_m: p[1], reason };
        match locate(&self.mesh, p) {
            Location::Inside(w) => Ok(w),
            Location::InPml => Err(err("inside the PML (outside the physical domain)".into())),
            Location::Outside => match self.section.tubes.iter().position(|t| t.in_air(p[0], p[1]))
            {
                Some(t) => Err(err(format!("inside tunnel {} (its air space)", t + 1))),
                None => Err(err("outside the mesh".into())),
            },
        }
    }

    /// Solves one pair for unit loads, returning the receiver responses.
    pub fn solve(
        &self,
        omega: f64,
        k_y: f64,
        loads: &[Load],
        receivers: &[Receiver],
    ) -> Result<Transfer, GroundError> {
        let lw = self.load_weights(loads)?;
        let rw = self.receiver_weights(receivers)?;
        self.solve_weighted(omega, k_y, &lw, &rw)
    }

    /// Solves many pairs in parallel (rayon over pairs), same loads and receivers.
    pub fn solve_grid(
        &self,
        pairs: &[(f64, f64)],
        loads: &[Load],
        receivers: &[Receiver],
    ) -> Result<Vec<Transfer>, GroundError> {
        let lw = self.load_weights(loads)?;
        let rw = self.receiver_weights(receivers)?;
        pairs.par_iter().map(|&(w, k)| self.solve_weighted(w, k, &lw, &rw)).collect()
    }

    /// As [`solve_grid`](Self::solve_grid) but by reciprocity: unit loads at the receivers
    /// (3 per receiver), responses read at the load points; cheaper when receivers × 3 <
    /// loads. Same output layout.
    pub fn solve_grid_reciprocal(
        &self,
        pairs: &[(f64, f64)],
        loads: &[Load],
        receivers: &[Receiver],
    ) -> Result<Vec<Transfer>, GroundError> {
        let mut rec_loads = Vec::with_capacity(3 * receivers.len());
        for r in receivers {
            for d in Direction::ALL {
                rec_loads.push(Load { x_m: r.x_m, z_m: r.z_m, direction: d });
            }
        }
        let load_points: Vec<Receiver> =
            loads.iter().map(|l| Receiver { x_m: l.x_m, z_m: l.z_m }).collect();
        let lw = self.load_weights(&rec_loads)?;
        let rw = self.receiver_weights(&load_points)?;
        pairs
            .par_iter()
            .map(|&(w, k)| {
                let t = self.solve_weighted(w, k, &lw, &rw)?;
                let nr = receivers.len();
                let mut u = vec![[C64::new(0.0, 0.0); 3]; loads.len() * nr];
                for (l, ld) in loads.iter().enumerate() {
                    let j = ld.direction;
                    for r in 0..nr {
                        for i in Direction::ALL {
                            // G_ij(B_r ← A_l) = s_i s_j G_ji(A_l ← B_r)
                            let g = t.get(3 * r + i as usize, l)[j as usize];
                            u[l * nr + r][i as usize] = g * (i.sign() * j.sign());
                        }
                    }
                }
                Ok(Transfer { omega: w, k_y: k, n_receivers: nr, u })
            })
            .collect()
    }

    fn load_weights(&self, loads: &[Load]) -> Result<Vec<(PointWeights, Direction)>, GroundError> {
        loads
            .iter()
            .enumerate()
            .map(|(i, l)| Ok((self.weights("load", i, [l.x_m, l.z_m])?, l.direction)))
            .collect()
    }

    fn receiver_weights(&self, receivers: &[Receiver]) -> Result<Vec<PointWeights>, GroundError> {
        receivers
            .iter()
            .enumerate()
            .map(|(i, r)| self.weights("receiver", i, [r.x_m, r.z_m]))
            .collect()
    }

    fn solve_weighted(
        &self,
        omega: f64,
        k_y: f64,
        loads: &[(PointWeights, Direction)],
        receivers: &[PointWeights],
    ) -> Result<Transfer, GroundError> {
        if !(omega.is_finite() && omega > 0.0) {
            return Err(GroundError::BadPair {
                field: "omega",
                value: omega,
                expected: "must be finite and > 0 rad/s",
            });
        }
        if !k_y.is_finite() {
            return Err(GroundError::BadPair {
                field: "k_y",
                value: k_y,
                expected: "must be finite",
            });
        }
        let fail =
            |e: SolverError| GroundError::Factorisation { omega, k_y, detail: e.to_string() };
        let vals = self.operator.values(&self.mesh, &self.options, omega, k_y);
        let n = self.n_dofs();
        let mut rhs = Mat::<C64>::zeros(n, loads.len());
        for (j, (w, d)) in loads.iter().enumerate() {
            for &(node, v) in &w.weights {
                rhs[(3 * node + *d as usize, j)] += C64::new(v, 0.0);
            }
        }
        self.symbolic.solve(&self.operator.pattern, &vals, &mut rhs).map_err(fail)?;
        let nr = receivers.len();
        let mut u = vec![[C64::new(0.0, 0.0); 3]; loads.len() * nr];
        for j in 0..loads.len() {
            for (r, w) in receivers.iter().enumerate() {
                let out = &mut u[j * nr + r];
                for &(node, v) in &w.weights {
                    for (c, o) in out.iter_mut().enumerate() {
                        *o += rhs[(3 * node + c, j)] * v;
                    }
                }
            }
        }
        if u.iter().flatten().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
            return Err(fail(SolverError::NonFinite));
        }
        Ok(Transfer { omega, k_y, n_receivers: nr, u })
    }
}

/// The default receivers: the 36 m detection point and a surface line every 5 m from 10 to
/// 60 m, x measured from the line centreline, z = 0.
pub fn default_receivers() -> Vec<Receiver> {
    let mut v: Vec<Receiver> =
        (0..=10).map(|i| Receiver { x_m: 10.0 + 5.0 * i as f64, z_m: 0.0 }).collect();
    v.push(Receiver { x_m: 36.0, z_m: 0.0 });
    v.sort_by(|a, b| a.x_m.total_cmp(&b.x_m));
    v
}
