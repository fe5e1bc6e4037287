//! Transmission of a plane wave through a barrier of N pile rows (`bandgap --rows`): a 2D
//! finite-element supercell, Bloch-periodic along the row (period a, phase e^{i k_y a}), N unit
//! cells across it, homogeneous soil buffers on both sides and a perfectly matched layer (PML)
//! at each end; a uniform line force in the left buffer launches the plane wave, and the
//! zeroth Floquet order of the field on a line in the right buffer is the transmitted wave.
//!
//! * Geometry (x across the rows): PML [−L_b − L_p, −L_b], buffer [−L_b, 0] with the source at
//!   −L_b/2, the rows on [0, N·a], buffer [N·a, N·a + L_b] with the receiver at N·a + L_b/2,
//!   PML beyond. The buffer columns reuse the y-nodes of the cell's x = ±a/2 faces, so the
//!   mesh is conforming. The PML's outer end is traction-free.
//! * PML (Kausel & Barbosa's direct form, ground-and-piles §2.4): s(x) = 1 − iβ(ξ/L_p)², ξ the
//!   depth into the layer, β = 3·ln(1/R)/(2·k_x·L_p) so that the design round-trip reflection
//!   is R at every frequency.
//! * Receiver: û = (1/a)∫ u(x_r, y)·e^{−i k_y y} dy (Simpson weights on the Q9 edges, exact for
//!   the element field). Every other Floquet order integrates to zero, so evanescent near
//!   fields of the rows do not bias it; below c/a (≈ 190 Hz here) no other order propagates.
//! * Reference: the analytic incident field of the same line force in the homogeneous matrix,
//!   u_inc = F/(2i·M*·k_x*)·e^{−i k_x*|x_r − x_s|}, M* = μ* (SH, SV) or λ* + 2μ* (P), with the
//!   same hysteretic loss. T = û/u_inc, transmitted-energy fraction |T|² (same medium on both
//!   sides), insertion loss IL = −20·log₁₀|T|.
//! * Waves: out-of-plane SH (normal or oblique incidence through k_y = k·sin θ); in-plane P
//!   (u_x) and SV (u_y) at normal incidence only (oblique in-plane incidence converts modes).
//!
//! A 2D model of infinitely long piles: it neglects the free surface, the finite pile length
//! and the layering (ground-and-piles §4.1, "Beyond 2D"): the real rows are 24–26 m long in a
//! layered half-space and the train's waves reach them as Rayleigh and body waves from a finite
//! source; a lossless resonator gives IL peaks of 30–100 dB that damping (η) and the third
//! dimension cap. `model::chain::pile_transmission` applies it to ground predictions as a documented
//! approximation.
//!
//! Numerics: a PML of 2a with 12 elements at both ends, a soil buffer of one lattice constant on
//! each side, design round-trip reflection R = 1e-6. Complex sparse LU (faer: one symbolic
//! analysis per polarisation, reused, and a numeric factorisation per frequency), rayon-parallel
//! over frequencies. `barrier_insertion_loss(cell, rows, polarisation, freqs)` returns
//! `(f, il_db)` pairs for the combined scenario.
//!
//! Validation (`tests/it/model_barrier.rs`):
//!
//! * 3 rows of homogeneous soil give |IL| ≤ 0.002 dB from 2 to 38 Hz for SH (normal, and 30°
//!   with η = 0.06), P and SV (test bound 0.01 dB);
//! * a 0.5 m soft layer (Vs 100, Vp 300 m/s, ρ 1500) matches the analytic layer transmission
//!   1/|cos k₂d + ½i(Z₁/Z₂ + Z₂/Z₁) sin k₂d| within 0.02 % for SH and P from 5 to 80 Hz; oblique
//!   SH at 30° through it matches the analytic |T| with Zᵢ = μᵢkᵢₓ, k₂ₓ = √(k₂² − k_y²) within
//!   0.01 % (10–60 Hz);
//! * the paper's cell, lossless, out-of-plane at normal incidence: IL maximum 9.6 / 34.3 /
//!   96.1 dB at 7.40 Hz for 1 / 3 / 8 rows, mean IL inside the Bloch gap 7.307–9.006 Hz 1.8 /
//!   8.6 / 28.2 dB (the maximum is inside the gap and the in-gap IL grows with N). In-plane,
//!   3 rows: P 26.7 dB at 20.5 Hz, SV 55.5 dB at 21.5 Hz, inside the in-plane gap 20.0–24.3 Hz.
//!
//! Time (release, the 2-core VM, load ≈ 5.9): `metrovib bandgap --pile local-resonance
//! --polarisation out-of-plane --rows 3` (bands + 181 SH frequencies, 2–20 Hz) 1.8 s wall; with
//! both polarisations (SH, P, SV: 543 solves, plus the in-plane bands) 16.5 s.
//!
//! Output: `insertion_loss[]` (`cell`, `wave`, `rows`, `frequency_hz[]`, `insertion_loss_db[]`;
//! per cell also `transmission[]`, `incidence_deg`, `loss_factor`), the summary line per wave,
//! and an IL SVG per pile (`-<pile>-il`) with the Bloch gaps shaded (display clipped at 60 dB).

use super::cell::{Elastic, Lattice, UnitCell};
use super::cell_mesh::{Element, Mesh, MeshOptions, NodeSet};
use super::solve::Polarisation;
use super::{element, BandgapError};
use crate::model::C64;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use rayon::prelude::*;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// The incident wave.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Incident {
    /// Out-of-plane (vertical u_z) shear wave: the family of the design gap.
    Sh,
    /// In-plane compressional wave (u_x, along the propagation direction).
    P,
    /// In-plane shear wave (u_y, along the row).
    Sv,
}

impl Incident {
    pub fn name(self) -> &'static str {
        match self {
            Incident::Sh => "out-of-plane (SH)",
            Incident::P => "in-plane P",
            Incident::Sv => "in-plane SV",
        }
    }
    pub fn polarisation(self) -> Polarisation {
        match self {
            Incident::Sh => Polarisation::OutOfPlane,
            Incident::P | Incident::Sv => Polarisation::InPlane,
        }
    }
    /// The displacement component driven and measured (0 = x/z, 1 = y).
    fn component(self) -> usize {
        usize::from(self == Incident::Sv)
    }
}

/// Barrier model settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarrierOptions {
    /// The unit-cell mesh.
    pub mesh: MeshOptions,
    /// Angle of incidence from the row normal, degrees (SH only).
    pub incidence_deg: f64,
    /// Hysteretic loss factor η of every material (μ, λ → ·(1 + iη)); 0 = lossless.
    pub loss_factor: f64,
    /// Buffer length L_b on each side, in lattice constants.
    pub buffer_cells: f64,
    /// PML thickness L_p, in lattice constants.
    pub pml_cells: f64,
    /// Elements across each PML.
    pub pml_elements: usize,
    /// Design round-trip reflection of each PML.
    pub pml_reflection: f64,
    /// Buffer elements per wavelength of the incident wave at the highest frequency.
    pub elements_per_wavelength: f64,
}

impl Default for BarrierOptions {
    fn default() -> Self {
        BarrierOptions {
            mesh: MeshOptions::default(),
            incidence_deg: 0.0,
            loss_factor: 0.0,
            buffer_cells: 1.0,
            pml_cells: 2.0,
            pml_elements: 12,
            pml_reflection: 1e-6,
            elements_per_wavelength: 8.0,
        }
    }
}

/// The barrier's response at one frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarrierPoint {
    pub frequency_hz: f64,
    /// Transmitted-energy fraction |T|².
    pub transmission: f64,
    /// Insertion loss −20·log₁₀|T|, dB.
    pub insertion_loss_db: f64,
}

/// A meshed N-row supercell, ready to solve at any frequency.
#[derive(Debug, Clone)]
pub struct Barrier {
    mesh: Mesh,
    map: Vec<(usize, [f64; 2])>,
    red_node: Vec<usize>,
    n_master: usize,
    matrix: Elastic,
    a: f64,
    x_source: f64,
    x_receiver: f64,
    /// Inner edges of the left and right PMLs, and their thickness, m.
    pml: (f64, f64, f64),
    /// (node, Simpson weight in m) on the source and receiver lines.
    source: Vec<(usize, f64)>,
    receiver: Vec<(usize, f64)>,
    pub rows: usize,
    /// The sparse LU's symbolic analysis per polarisation (out-of-plane, in-plane): the
    /// pattern depends on neither the frequency nor k_y, so the first solve computes it once.
    symbolic: [OnceLock<SymbolicLu<usize>>; 2],
}

fn invalid(key: &str, reason: String) -> BandgapError {
    BandgapError::Invalid { key: key.to_string(), reason }
}

/// Sorted distinct y of the nodes on the line x = x0.
fn face_ys(mesh: &Mesh, x0: f64) -> Vec<f64> {
    let tol = 1e-7 * mesh.lattice_constant_m;
    let mut ys: Vec<f64> =
        mesh.nodes.iter().filter(|p| (p[0] - x0).abs() < tol).map(|p| p[1]).collect();
    ys.sort_by(f64::total_cmp);
    ys
}

/// Simpson weights of consecutive Q9 edge triples along sorted coordinates.
fn line_weights(ys: &[f64]) -> Vec<f64> {
    let mut w = vec![0.0; ys.len()];
    for e in (0..ys.len().saturating_sub(2)).step_by(2) {
        let h = ys[e + 2] - ys[e];
        w[e] += h / 6.0;
        w[e + 1] += 4.0 * h / 6.0;
        w[e + 2] += h / 6.0;
    }
    w
}

impl Barrier {
    /// The supercell of `rows` copies of `cell_mesh` (a square-lattice cell on [−a/2, a/2]²)
    /// in the matrix `matrix`, meshed for frequencies up to `f_max_hz`.
    pub fn new(
        cell_mesh: &Mesh,
        matrix: Elastic,
        rows: usize,
        f_max_hz: f64,
        opts: &BarrierOptions,
    ) -> Result<Barrier, BandgapError> {
        if cell_mesh.lattice != Lattice::Square {
            return Err(invalid("lattice", "finite rows need the square lattice".into()));
        }
        if rows == 0 {
            return Err(invalid("rows", "must be at least 1".into()));
        }
        if !(f_max_hz.is_finite() && f_max_hz > 0.0) {
            return Err(invalid("frequencies", format!("highest {f_max_hz} Hz must be positive")));
        }
        let pos = |v: f64| v.is_finite() && v > 0.0;
        if !(pos(opts.buffer_cells)
            && pos(opts.pml_cells)
            && opts.pml_elements > 0
            && pos(opts.elements_per_wavelength)
            && opts.pml_reflection > 0.0
            && opts.pml_reflection < 1.0
            && opts.loss_factor >= 0.0)
        {
            return Err(invalid("barrier options", format!("{opts:?} out of range")));
        }
        let a = cell_mesh.lattice_constant_m;
        let h = a / 2.0;
        let ys = face_ys(cell_mesh, -h);
        let ys_r = face_ys(cell_mesh, h);
        let same =
            ys.len() == ys_r.len() && ys.iter().zip(&ys_r).all(|(p, q)| (p - q).abs() < 1e-7 * a);
        if ys.len() < 3 || ys.len() % 2 == 0 || !same {
            return Err(BandgapError::Mesh {
                reason: format!(
                    "cell faces x = ±a/2 carry {} / {} nodes: not a periodic Q9 face",
                    ys.len(),
                    ys_r.len()
                ),
            });
        }
        let mut ns = NodeSet::new(a);
        let mut elements = Vec::new();
        let n_a = a * rows as f64;
        for i in 0..rows {
            let dx = (i as f64 + 0.5) * a;
            for e in &cell_mesh.elements {
                let nodes = e.nodes.map(|n| {
                    let p = cell_mesh.nodes[n];
                    ns.id([p[0] + dx, p[1]])
                });
                elements.push(Element { nodes, material: e.material });
            }
        }
        // Buffer columns: element size from the slowest wave (shear) at f_max.
        let lb = opts.buffer_cells * a;
        let lp = opts.pml_cells * a;
        let hx = (matrix.vs() / f_max_hz / opts.elements_per_wavelength).min(a / 2.0);
        let half = ((lb / 2.0 / hx).ceil() as usize).max(1);
        let mut column = |x0: f64, x1: f64, n: usize, ns: &mut NodeSet| {
            for ex in 0..n {
                for ey in (0..ys.len() - 2).step_by(2) {
                    let mut nodes = [0usize; 9];
                    for i in 0..3 {
                        let x = x0 + (x1 - x0) * (2 * ex + i) as f64 / (2 * n) as f64;
                        for j in 0..3 {
                            nodes[3 * i + j] = ns.id([x, ys[ey + j]]);
                        }
                    }
                    elements.push(Element { nodes, material: matrix });
                }
            }
        };
        let (xs, xr) = (-lb / 2.0, n_a + lb / 2.0);
        column(-lb - lp, -lb, opts.pml_elements, &mut ns);
        column(-lb, xs, half, &mut ns);
        column(xs, 0.0, half, &mut ns);
        column(n_a, xr, half, &mut ns);
        column(xr, n_a + lb, half, &mut ns);
        column(n_a + lb, n_a + lb + lp, opts.pml_elements, &mut ns);
        let mesh = Mesh {
            lattice_constant_m: a,
            lattice: Lattice::Square,
            periods: vec![[0.0, a]],
            nodes: ns.into_nodes(),
            elements,
        };
        for (ie, e) in mesh.elements.iter().enumerate() {
            let jr = element::min_jacobian_ratio(&mesh.coords(e));
            if jr.is_nan() || jr <= 0.05 {
                return Err(BandgapError::Mesh {
                    reason: format!("supercell element {ie}: Jacobian ratio {jr:.3}"),
                });
            }
        }
        let map = mesh.periodic_map()?;
        let (red_node, n_master) = super::cell_mesh::reduced_numbering(&map);
        let line = |x0: f64| -> Vec<(usize, f64)> {
            let tol = 1e-7 * a;
            let mut pts: Vec<(usize, f64)> = mesh
                .nodes
                .iter()
                .enumerate()
                .filter(|(_, p)| (p[0] - x0).abs() < tol)
                .map(|(i, p)| (i, p[1]))
                .collect();
            pts.sort_by(|p, q| p.1.total_cmp(&q.1));
            let y: Vec<f64> = pts.iter().map(|p| p.1).collect();
            pts.iter().zip(line_weights(&y)).map(|(p, w)| (p.0, w)).collect()
        };
        let (source, receiver) = (line(xs), line(xr));
        Ok(Barrier {
            map,
            red_node,
            n_master,
            matrix,
            a,
            x_source: xs,
            x_receiver: xr,
            pml: (-lb, n_a + lb, lp),
            source,
            receiver,
            rows,
            mesh,
            symbolic: [OnceLock::new(), OnceLock::new()],
        })
    }

    /// Nodes of the supercell mesh.
    pub fn n_nodes(&self) -> usize {
        self.mesh.nodes.len()
    }

    /// The transmitted wave at `f_hz` for `inc` (see the module doc).
    pub fn solve(
        &self,
        inc: Incident,
        f_hz: f64,
        opts: &BarrierOptions,
    ) -> Result<BarrierPoint, BandgapError> {
        let w = 2.0 * PI * f_hz;
        let eta = C64::new(1.0, opts.loss_factor);
        let m = self.matrix;
        let modulus = match inc {
            Incident::P => m.lambda_pa + 2.0 * m.mu_pa,
            Incident::Sh | Incident::Sv => m.mu_pa,
        };
        let k_real = w * (m.rho_kg_m3 / modulus).sqrt();
        let theta = if inc == Incident::Sh { opts.incidence_deg.to_radians() } else { 0.0 };
        if inc != Incident::Sh && opts.incidence_deg != 0.0 {
            return Err(invalid("incidence_deg", "oblique incidence is SH only".into()));
        }
        let ky = k_real * theta.sin();
        let kx_real = k_real * theta.cos();
        if kx_real.is_nan() || kx_real <= 0.0 {
            return Err(invalid(
                "incidence_deg",
                format!("{} gives no propagation", opts.incidence_deg),
            ));
        }
        let (xl, xr, lp) = self.pml;
        let beta = 3.0 * (1.0 / opts.pml_reflection).ln() / (2.0 * kx_real * lp);
        let stretch = move |x: f64| {
            let xi = if x < xl {
                (xl - x) / lp
            } else if x > xr {
                (x - xr) / lp
            } else {
                0.0
            };
            C64::new(1.0, -beta * xi * xi)
        };
        let dpn = match inc.polarisation() {
            Polarisation::OutOfPlane => 1,
            Polarisation::InPlane => 2,
        };
        let n = self.n_master * dpn;
        let phase = |node: usize| {
            let s = self.map[node].1;
            C64::from_polar(1.0, ky * s[1])
        };
        let dof = |node: usize, d: usize| self.red_node[self.map[node].0] * dpn + d;
        let w2 = w * w;
        let mut trip = Vec::with_capacity(self.mesh.elements.len() * 81 * dpn * dpn);
        for e in &self.mesh.elements {
            let x = self.mesh.coords(e);
            let mat = e.material;
            let (ke, me) = match inc.polarisation() {
                Polarisation::OutOfPlane => {
                    element::antiplane_stretched(&x, eta * mat.mu_pa, mat.rho_kg_m3, &stretch)
                }
                Polarisation::InPlane => element::inplane_stretched(
                    &x,
                    eta * mat.mu_pa,
                    eta * mat.lambda_pa,
                    mat.rho_kg_m3,
                    &stretch,
                ),
            };
            let nd = 9 * dpn;
            let idx: Vec<(usize, C64)> = (0..nd)
                .map(|i| (dof(e.nodes[i / dpn], i % dpn), phase(e.nodes[i / dpn])))
                .collect();
            for i in 0..nd {
                let (ri, pi) = idx[i];
                for j in 0..nd {
                    let (rj, pj) = idx[j];
                    let v = pi.conj() * pj * (ke[nd * i + j] - me[nd * i + j] * w2);
                    trip.push(Triplet::new(ri, rj, v));
                }
            }
        }
        let eig = |reason: String| BandgapError::Eigen {
            k_rad_m: [kx_real, ky],
            polarisation: inc.polarisation().name(),
            reason,
        };
        let a_mat = SparseColMat::<usize, C64>::try_new_from_triplets(n, n, &trip)
            .map_err(|e| eig(format!("assembly: {e:?}")))?;
        let mut rhs = Mat::<C64>::zeros(n, 1);
        let comp = inc.component();
        for &(node, wt) in &self.source {
            let y = self.mesh.nodes[node][1];
            rhs[(dof(node, comp), 0)] += phase(node).conj() * C64::from_polar(wt, ky * y);
        }
        let slot = &self.symbolic[usize::from(dpn == 2)];
        let symb = match slot.get() {
            Some(sy) => sy.clone(),
            None => {
                let sy = SymbolicLu::try_new(a_mat.symbolic())
                    .map_err(|e| eig(format!("sparse LU analysis: {e:?}")))?;
                // A concurrent first solve may have stored an equal analysis already.
                slot.get_or_init(|| sy).clone()
            }
        };
        let lu = Lu::try_new_with_symbolic(symb, a_mat.as_ref())
            .map_err(|e| eig(format!("sparse LU: {e:?}")))?;
        let u = lu.solve(&rhs);
        let mut u_r = C64::new(0.0, 0.0);
        for &(node, wt) in &self.receiver {
            let y = self.mesh.nodes[node][1];
            u_r += u[(dof(node, comp), 0)] * phase(node) * C64::from_polar(wt, -ky * y);
        }
        u_r /= self.a;
        // Analytic incident field of the unit line force in the lossy matrix.
        let mstar = eta * modulus;
        let kstar = w * (C64::new(m.rho_kg_m3, 0.0) / mstar).sqrt();
        let kx = (kstar * kstar - ky * ky).sqrt();
        let dist = self.x_receiver - self.x_source;
        let u_inc = (C64::new(0.0, -1.0) * kx * dist).exp() / (C64::new(0.0, 2.0) * mstar * kx);
        let t = (u_r / u_inc).norm();
        if !t.is_finite() {
            return Err(eig(format!("non-finite transmission at {f_hz} Hz")));
        }
        Ok(BarrierPoint {
            frequency_hz: f_hz,
            transmission: t * t,
            insertion_loss_db: -20.0 * t.log10(),
        })
    }
}

/// The transmission spectrum of `rows` rows of `cell` for `inc` at `freqs_hz` (in parallel).
pub fn barrier_transmission(
    cell: &UnitCell,
    rows: usize,
    inc: Incident,
    freqs_hz: &[f64],
    opts: &BarrierOptions,
) -> Result<Vec<BarrierPoint>, BandgapError> {
    let mesh = Mesh::o_grid(cell, &opts.mesh)?;
    let f_max = freqs_hz.iter().copied().fold(0.0, f64::max);
    let b = Barrier::new(&mesh, cell.matrix, rows, f_max, opts)?;
    freqs_hz.par_iter().map(|&f| b.solve(inc, f, opts)).collect()
}

/// The insertion-loss spectrum (f Hz, IL dB) of `rows` rows of `cell` at normal incidence with
/// the default [`BarrierOptions`]: out-of-plane = SH, in-plane = P. For applying the barrier to
/// a ground prediction (`model::chain::pile_transmission`).
pub fn barrier_insertion_loss(
    cell: &UnitCell,
    rows: usize,
    polarisation: Polarisation,
    freqs_hz: &[f64],
) -> Result<Vec<(f64, f64)>, BandgapError> {
    let inc = match polarisation {
        Polarisation::OutOfPlane => Incident::Sh,
        Polarisation::InPlane => Incident::P,
    };
    let pts = barrier_transmission(cell, rows, inc, freqs_hz, &BarrierOptions::default())?;
    Ok(pts.into_iter().map(|p| (p.frequency_hz, p.insertion_loss_db)).collect())
}
