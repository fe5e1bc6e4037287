//! Global assembly of Z(ω, k_y): the sparse pattern (full 3×3 node blocks of every pair of
//! nodes sharing an element; identical for every (ω, k_y), so one symbolic LU serves all), the
//! per-element scalar integrals computed once, the PML elements re-integrated per ω (their
//! stretch depends on ω inside the element, so no fixed split exists; they are ~15 % of the
//! elements and cost ≪ the LU), and the Liu viscous-spring boundary blocks.
//!
//! Measured choice: storing the seven real 8×8 integrals per element (3.6 kB) and scattering
//! the 24×24 blocks per pair costs tens of ms per pair against a numeric LU of ~1 s, and uses
//! far less memory than keeping K0, K1, K2, M as global arrays (56 B per non-zero).

use super::element::{element_z, integrals, integrals_real, Coefficients, Integrals};
use super::options::{BoundaryKind, Damping, GroundOptions};
use super::pml::Stretch;
use super::section_mesh::Mesh;
use super::shape::edge3;
use crate::model::C64;

/// The CSC pattern and where each element's node blocks land in it.
#[derive(Debug, Clone)]
pub struct Pattern {
    /// Matrix size (3 × nodes).
    pub n: usize,
    /// CSC column pointers.
    pub col_ptr: Vec<usize>,
    /// CSC row indices (sorted per column).
    pub row_idx: Vec<usize>,
    /// Per element, per (a, b): the slot of node a in node b's adjacency (row block index).
    elem_slot: Vec<[u32; 64]>,
    /// Per node: its own slot in its adjacency (the diagonal block).
    diag_slot: Vec<u32>,
}

impl Pattern {
    /// Builds the pattern of the mesh.
    pub fn new(mesh: &Mesh) -> Pattern {
        let nn = mesh.nodes.len();
        let mut adj: Vec<Vec<u32>> = vec![Vec::new(); nn];
        for e in &mesh.elements {
            for &b in &e.nodes {
                adj[b].extend(e.nodes.iter().map(|&a| a as u32));
            }
        }
        for a in adj.iter_mut() {
            a.sort_unstable();
            a.dedup();
        }
        let n = 3 * nn;
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0usize);
        let mut row_idx = Vec::new();
        for a in &adj {
            for _c in 0..3 {
                for &r in a {
                    let r = r as usize;
                    row_idx.extend([3 * r, 3 * r + 1, 3 * r + 2]);
                }
                col_ptr.push(row_idx.len());
            }
        }
        // Every node of an element is in the adjacency of every other (built just above), so
        // the search always succeeds; the fallback 0 is unreachable.
        let slot = |b: usize, a: usize| adj[b].binary_search(&(a as u32)).unwrap_or(0) as u32;
        let elem_slot = mesh
            .elements
            .iter()
            .map(|e| {
                let mut s = [0u32; 64];
                for (i, &a) in e.nodes.iter().enumerate() {
                    for (j, &b) in e.nodes.iter().enumerate() {
                        s[8 * i + j] = slot(b, a);
                    }
                }
                s
            })
            .collect();
        let diag_slot = (0..nn).map(|a| slot(a, a)).collect();
        Pattern { n, col_ptr, row_idx, elem_slot, diag_slot }
    }

    /// Number of stored non-zeros.
    pub fn nnz(&self) -> usize {
        self.row_idx.len()
    }

    /// Value index of (row node a, comp ca; column node b, comp cb) given a's slot in b.
    #[inline]
    fn index(&self, b: usize, cb: usize, slot: u32, ca: usize) -> usize {
        self.col_ptr[3 * b + cb] + 3 * slot as usize + ca
    }
}

/// A lumped Liu boundary node: 3×3 spring and dashpot blocks, N/m and N·s/m per unit length
/// along y (the 2.5D boundary is a line).
#[derive(Debug, Clone, Copy)]
struct BoundaryNode {
    node: usize,
    k: [[f64; 3]; 3],
    c: [[f64; 3]; 3],
}

/// Everything needed to produce Z(ω, k_y) values in the fixed pattern.
#[derive(Debug, Clone)]
pub struct Operator {
    pub pattern: Pattern,
    regular: Vec<Option<Integrals<f64>>>,
    boundary: Vec<BoundaryNode>,
}

impl Operator {
    /// Precomputes integrals (all non-PML elements) and the boundary blocks.
    pub fn new(mesh: &Mesh, opts: &GroundOptions) -> Operator {
        let pattern = Pattern::new(mesh);
        let regular = mesh
            .elements
            .iter()
            .map(|e| (!e.pml).then(|| integrals_real(&e.nodes.map(|i| mesh.nodes[i]))))
            .collect();
        let boundary = match opts.boundary {
            BoundaryKind::LiuViscousSpring { alpha_normal, alpha_tangential, source } => {
                liu_nodes(mesh, alpha_normal, alpha_tangential, source)
            }
            BoundaryKind::Pml(_) => Vec::new(),
        };
        Operator { pattern, regular, boundary }
    }

    /// The values of Z(ω, k_y) in pattern order.
    pub fn values(&self, mesh: &Mesh, opts: &GroundOptions, omega: f64, k_y: f64) -> Vec<C64> {
        let p = &self.pattern;
        let mut vals = vec![C64::new(0.0, 0.0); p.nnz()];
        let (fk, fm) = match opts.damping {
            Damping::Hysteretic => (C64::new(1.0, 0.0), C64::new(-omega * omega, 0.0)),
            Damping::Rayleigh { alpha_per_s, beta_s } => {
                (C64::new(1.0, omega * beta_s), C64::new(-omega * omega, omega * alpha_per_s))
            }
        };
        let hyst = matches!(opts.damping, Damping::Hysteretic);
        let mut ze = [C64::new(0.0, 0.0); 576];
        for (k, e) in mesh.elements.iter().enumerate() {
            let md = &mesh.media[e.material];
            let f = if hyst { C64::new(1.0, md.loss_factor()) } else { C64::new(1.0, 0.0) };
            let c = Coefficients {
                lambda: f * md.lambda_pa(),
                mu: f * md.mu_pa(),
                rho: md.density_kg_m3,
                k_y,
                fk,
                fm,
            };
            match (&self.regular[k], opts.boundary) {
                (Some(s), _) => element_z(s, &c, &mut ze),
                (None, BoundaryKind::Pml(po)) => {
                    let st = Stretch::new(mesh.domain, &po, md, omega);
                    let s = integrals(&e.nodes.map(|i| mesh.nodes[i]), |x| st.at(x));
                    element_z(&s, &c, &mut ze);
                }
                (None, BoundaryKind::LiuViscousSpring { .. }) => continue, // no PML elements then
            }
            let slots = &p.elem_slot[k];
            for (a, _) in e.nodes.iter().enumerate() {
                for (b, &nb) in e.nodes.iter().enumerate() {
                    let slot = slots[8 * a + b];
                    for cb in 0..3 {
                        let base = p.index(nb, cb, slot, 0);
                        for ca in 0..3 {
                            vals[base + ca] += ze[(3 * a + ca) * 24 + 3 * b + cb];
                        }
                    }
                }
            }
        }
        for bn in &self.boundary {
            let slot = p.diag_slot[bn.node];
            for cb in 0..3 {
                for ca in 0..3 {
                    vals[p.index(bn.node, cb, slot, ca)] +=
                        C64::new(bn.k[ca][cb], omega * bn.c[ca][cb]);
                }
            }
        }
        vals
    }
}

/// Liu et al. (2006) springs and dashpots, lumped on the nodes of the element edges lying on
/// the left, right and bottom sides of the physical box (quadratic-edge weights L/6, 4L/6, L/6).
fn liu_nodes(mesh: &Mesh, alpha_n: f64, alpha_t: f64, source: [f64; 2]) -> Vec<BoundaryNode> {
    let d = mesh.domain;
    let mut out: Vec<BoundaryNode> = Vec::new();
    let on = |p: [f64; 2], side: usize| match side {
        0 => (p[0] - d.x_min_m).abs() < 1e-7,
        1 => (p[0] - d.x_max_m).abs() < 1e-7,
        _ => (p[1] - d.z_max_m).abs() < 1e-7,
    };
    const EDGES: [[usize; 3]; 4] = [[0, 4, 1], [1, 5, 2], [2, 6, 3], [3, 7, 0]];
    for e in &mesh.elements {
        let md = &mesh.media[e.material];
        let (g, rho) = (md.mu_pa(), md.density_kg_m3);
        for ed in EDGES {
            let pts = ed.map(|i| mesh.nodes[e.nodes[i]]);
            for side in 0..3 {
                if !pts.iter().all(|&p| on(p, side)) {
                    continue;
                }
                let nrm = match side {
                    0 => [-1.0, 0.0, 0.0],
                    1 => [1.0, 0.0, 0.0],
                    _ => [0.0, 0.0, 1.0],
                };
                // Edge length by 3-point Gauss on the quadratic edge.
                let mut len = 0.0;
                for &(s, w) in &super::shape::GAUSS3 {
                    let (_, dn) = edge3(s);
                    let dx: f64 = (0..3).map(|i| dn[i] * pts[i][0]).sum();
                    let dz: f64 = (0..3).map(|i| dn[i] * pts[i][1]).sum();
                    len += w * (dx * dx + dz * dz).sqrt();
                }
                for (i, &w) in [1.0 / 6.0, 4.0 / 6.0, 1.0 / 6.0].iter().enumerate() {
                    let p = pts[i];
                    let r =
                        ((p[0] - source[0]).powi(2) + (p[1] - source[1]).powi(2)).sqrt().max(1e-3);
                    let a = w * len;
                    let (kn, kt) = (alpha_n * g / r * a, alpha_t * g / r * a);
                    let (cn, ct) = (rho * md.cp_m_s() * a, rho * md.cs_m_s() * a);
                    let mut k = [[0.0; 3]; 3];
                    let mut c = [[0.0; 3]; 3];
                    for (r_, row) in k.iter_mut().enumerate() {
                        for (c_, v) in row.iter_mut().enumerate() {
                            let nn = nrm[r_] * nrm[c_];
                            let id = if r_ == c_ { 1.0 } else { 0.0 };
                            *v = kt * id + (kn - kt) * nn;
                            c[r_][c_] = ct * id + (cn - ct) * nn;
                        }
                    }
                    out.push(BoundaryNode { node: e.nodes[ed[i]], k, c });
                }
            }
        }
    }
    out
}
