//! Body-fitted periodic meshes of 9-node quadrilaterals (Q9, tensor-product Lagrange) for the
//! unit cell, and the Bloch–Floquet master–slave map of their boundary nodes.
//!
//! The coated-cylinder cell is an O-grid: `n_theta` elements around (a multiple of 4), node
//! angles uniform, every radial surface either a circle (a ring interface) or a square (the
//! central core block of half-side 0.45·r1, and the cell boundary of half-side a/2) met along
//! the same rays; nodes between two surfaces are blended linearly along the ray, so element
//! edges follow every interface and the mapping is quadratic (isoparametric) on curved edges.
//! The core block is a tensor grid at the tangent-spaced coordinates b·tan φ that match the
//! rays. Because the node angles are symmetric about both axes, the nodes on opposite cell
//! sides coincide after a shift by a: the mesh is periodic by construction. A void innermost
//! ring simply has no elements (a traction-free hole). A striped (1D layered) cell for the
//! Rytov check is generated on a structured grid.

use super::cell::{Elastic, Fill, Lattice, UnitCell};
use super::BandgapError;
use std::collections::HashMap;
use std::f64::consts::PI;

/// Mesh resolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshOptions {
    /// Elements around the pile (multiple of 4, ≥ 8). The default 12 with 0.15 m radially puts
    /// the paper cell's out-of-plane gap edges within 0.01 % of a (24, 0.08 m) mesh (see the
    /// convergence test) at a third of the (16, 0.12 m) cost.
    pub n_theta: usize,
    /// Target radial element size, m (each zone gets ⌈thickness / size⌉ ≥ 1 elements).
    pub radial_size_m: f64,
}

impl Default for MeshOptions {
    fn default() -> Self {
        MeshOptions { n_theta: 12, radial_size_m: 0.15 }
    }
}

/// One Q9 element: node ids in tensor order (index 3·i + j ↔ ξ-node i, η-node j, each of
/// −1, 0, +1), and its material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    pub nodes: [usize; 9],
    pub material: Elastic,
}

/// A periodic mesh: of the square cell [−a/2, a/2]², of the hexagonal Wigner–Seitz cell, or of
/// a strip periodic in one direction only (the finite-row supercell).
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    pub lattice_constant_m: f64,
    pub lattice: Lattice,
    /// Translations (m) under which the mesh is periodic: the two lattice vectors of a unit
    /// cell, or one vector for a strip. Nodes related by ±1 of each are Bloch partners.
    pub periods: Vec<[f64; 2]>,
    pub nodes: Vec<[f64; 2]>,
    pub elements: Vec<Element>,
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    Square(f64),
    /// Regular hexagon of the given inradius, vertices at 30° + 60°·n.
    Hexagon(f64),
    Circle(f64),
}

impl Shape {
    fn at(self, th: f64) -> [f64; 2] {
        let (s, c) = th.sin_cos();
        match self {
            Shape::Circle(r) => [r * c, r * s],
            Shape::Square(h) => {
                let m = c.abs().max(s.abs());
                [h * c / m, h * s / m]
            }
            Shape::Hexagon(h) => {
                let sector = PI / 3.0;
                let normal = (th / sector).round() * sector;
                let r = h / (th - normal).cos();
                [r * c, r * s]
            }
        }
    }
}

/// Deduplicates nodes by position (quantum 1e-9·a), so shared nodes are created once.
pub(super) struct NodeSet {
    q: f64,
    map: HashMap<(i64, i64), usize>,
    nodes: Vec<[f64; 2]>,
}

impl NodeSet {
    pub(super) fn new(a: f64) -> Self {
        NodeSet { q: 1e-9 * a, map: HashMap::new(), nodes: Vec::new() }
    }
    pub(super) fn id(&mut self, p: [f64; 2]) -> usize {
        let key = ((p[0] / self.q).round() as i64, (p[1] / self.q).round() as i64);
        let n = self.nodes.len();
        *self.map.entry(key).or_insert_with(|| {
            self.nodes.push(p);
            n
        })
    }
    pub(super) fn into_nodes(self) -> Vec<[f64; 2]> {
        self.nodes
    }
}

impl Mesh {
    /// The O-grid mesh of `cell`.
    pub fn o_grid(cell: &UnitCell, opts: &MeshOptions) -> Result<Mesh, BandgapError> {
        cell.validate()?;
        let (sides, min) = match cell.lattice {
            Lattice::Square => (4, 8),
            Lattice::Triangular => (6, 12),
        };
        if opts.n_theta < min || opts.n_theta % sides != 0 {
            return Err(BandgapError::Invalid {
                key: "mesh.n_theta".into(),
                reason: format!(
                    "{} must be a multiple of {sides} and at least {min} ({} lattice)",
                    opts.n_theta,
                    cell.lattice.name()
                ),
            });
        }
        if !(opts.radial_size_m.is_finite() && opts.radial_size_m > 0.0) {
            return Err(BandgapError::Invalid {
                key: "mesh.radial_size_m".into(),
                reason: format!("{} must be positive", opts.radial_size_m),
            });
        }
        let a = cell.lattice_constant_m;
        let h = a / 2.0;
        let nt = opts.n_theta;
        let mut ns = NodeSet::new(a);
        let mut elements = Vec::new();
        // Surfaces and the material of the zone outside each (the last zone is the matrix).
        let mut surfaces = Vec::new();
        let mut zones = Vec::new();
        let first = cell.rings[0];
        match (first.fill, cell.lattice) {
            (Fill::Solid(m), Lattice::Triangular) => {
                let b = 0.6 * first.outer_radius_m;
                surfaces.push(Shape::Hexagon(b));
                zones.push(m);
                hex_core_block(b, nt / 6, m, &mut ns, &mut elements);
            }
            (Fill::Solid(m), Lattice::Square) => {
                let b = 0.45 * first.outer_radius_m;
                surfaces.push(Shape::Square(b));
                zones.push(m);
                // The core block: tensor grid at b·tan φ, m = n_theta/4 elements per side.
                let mb = nt / 4;
                let coord: Vec<f64> = (0..=2 * mb)
                    .map(|p| b * (-PI / 4.0 + p as f64 * PI / (4.0 * mb as f64)).tan())
                    .collect();
                for ex in 0..mb {
                    for ey in 0..mb {
                        let mut nodes = [0usize; 9];
                        for i in 0..3 {
                            for j in 0..3 {
                                nodes[3 * i + j] = ns.id([coord[2 * ex + i], coord[2 * ey + j]]);
                            }
                        }
                        elements.push(Element { nodes, material: m });
                    }
                }
            }
            (Fill::Void, _) => {}
        }
        for (i, r) in cell.rings.iter().enumerate() {
            surfaces.push(Shape::Circle(r.outer_radius_m));
            match cell.rings.get(i + 1) {
                Some(next) => zones.push(match next.fill {
                    Fill::Solid(m) => m,
                    Fill::Void => unreachable_void()?,
                }),
                None => zones.push(cell.matrix),
            }
        }
        let theta0 = match cell.lattice {
            Lattice::Square => {
                surfaces.push(Shape::Square(h));
                -PI / 4.0
            }
            Lattice::Triangular => {
                surfaces.push(Shape::Hexagon(h));
                PI / 6.0
            }
        };
        debug_assert_eq!(surfaces.len(), zones.len() + 1);
        let n_ang = 2 * nt;
        let theta = |j: usize| theta0 + (j % n_ang) as f64 * PI / nt as f64;
        for (z, mat) in zones.iter().enumerate() {
            let (s0, s1) = (surfaces[z], surfaces[z + 1]);
            let thick = mean_gap(s0, s1);
            let nr = ((thick / opts.radial_size_m).ceil() as usize).max(1);
            let rows = 2 * nr;
            let point = |k: usize, j: usize| {
                let t = k as f64 / rows as f64;
                let (p0, p1) = (s0.at(theta(j)), s1.at(theta(j)));
                [(1.0 - t) * p0[0] + t * p1[0], (1.0 - t) * p0[1] + t * p1[1]]
            };
            for er in 0..nr {
                for c in 0..nt {
                    let mut nodes = [0usize; 9];
                    for i in 0..3 {
                        for j in 0..3 {
                            nodes[3 * i + j] = ns.id(point(2 * er + i, 2 * c + j));
                        }
                    }
                    elements.push(Element { nodes, material: *mat });
                }
            }
        }
        let periods = cell.lattice.vectors(a).to_vec();
        Ok(Mesh {
            lattice_constant_m: a,
            lattice: cell.lattice,
            periods,
            nodes: ns.nodes,
            elements,
        })
    }

    /// A striped cell for the 1D (Rytov) check: layers across x with the given thicknesses
    /// (summing to a) and materials, `ny` elements along y, radial size as element width.
    pub fn striped(
        layers: &[(f64, Elastic)],
        ny: usize,
        size_m: f64,
    ) -> Result<Mesh, BandgapError> {
        let a: f64 = layers.iter().map(|l| l.0).sum();
        if layers.is_empty()
            || a.is_nan()
            || a <= 0.0
            || ny == 0
            || size_m.is_nan()
            || size_m <= 0.0
        {
            return Err(BandgapError::Invalid {
                key: "striped".into(),
                reason: "needs layers of positive thickness, ny ≥ 1 and a positive size".into(),
            });
        }
        let h = a / 2.0;
        let mut ns = NodeSet::new(a);
        let mut elements = Vec::new();
        let mut x0 = -h;
        for &(d, m) in layers {
            let nx = ((d / size_m).ceil() as usize).max(1);
            for ex in 0..nx {
                for ey in 0..ny {
                    let mut nodes = [0usize; 9];
                    for i in 0..3 {
                        for j in 0..3 {
                            let x = x0 + d * (2 * ex + i) as f64 / (2 * nx) as f64;
                            let y = -h + a * (2 * ey + j) as f64 / (2 * ny) as f64;
                            nodes[3 * i + j] = ns.id([x, y]);
                        }
                    }
                    elements.push(Element { nodes, material: m });
                }
            }
            x0 += d;
        }
        let periods = Lattice::Square.vectors(a).to_vec();
        Ok(Mesh {
            lattice_constant_m: a,
            lattice: Lattice::Square,
            periods,
            nodes: ns.nodes,
            elements,
        })
    }

    /// The Bloch map: for every node, the index of its master node and the lattice shift s
    /// (m) such that node = master + s. The nodes of one class of Bloch partners (related by
    /// ±1 of each period) share the lowest-numbered one as master; every other node is its own
    /// master with shift (0, 0).
    pub fn periodic_map(&self) -> Result<Vec<(usize, [f64; 2])>, BandgapError> {
        let a = self.lattice_constant_m;
        let q = 1e-9 * a;
        let key = |p: [f64; 2]| ((p[0] / q).round() as i64, (p[1] / q).round() as i64);
        let index: HashMap<(i64, i64), usize> =
            self.nodes.iter().enumerate().map(|(i, &p)| (key(p), i)).collect();
        let mut shifts: Vec<[f64; 2]> = Vec::new();
        match self.periods.as_slice() {
            [p] => shifts.extend([[p[0], p[1]], [-p[0], -p[1]]]),
            [p, r] => {
                for n1 in -1i32..=1 {
                    for n2 in -1i32..=1 {
                        if n1 != 0 || n2 != 0 {
                            let (f1, f2) = (f64::from(n1), f64::from(n2));
                            shifts.push([f1 * p[0] + f2 * r[0], f1 * p[1] + f2 * r[1]]);
                        }
                    }
                }
            }
            _ => {
                return Err(BandgapError::Mesh {
                    reason: format!("{} periods: one or two are supported", self.periods.len()),
                })
            }
        }
        let mut out = Vec::with_capacity(self.nodes.len());
        for (i, &p) in self.nodes.iter().enumerate() {
            // The lowest-numbered partner p − s of node i (p = master + s).
            let mut best = (i, [0.0, 0.0]);
            for s in &shifts {
                if let Some(&j) = index.get(&key([p[0] - s[0], p[1] - s[1]])) {
                    if j < best.0 {
                        best = (j, *s);
                    }
                }
            }
            out.push(best);
        }
        // Every class must have a single master: a partner's master is its own.
        for (i, &(m, _)) in out.iter().enumerate() {
            if out[m].0 != m {
                return Err(BandgapError::Mesh {
                    reason: format!(
                        "node {i}: its partner {m} has master {} (partners not transitive)",
                        out[m].0
                    ),
                });
            }
        }
        Ok(out)
    }

    /// Total area of the elements, m² (a check: a² minus any void).
    pub fn area(&self) -> f64 {
        self.elements.iter().map(|e| super::element::area(&self.coords(e))).sum()
    }

    /// Nodal coordinates of an element in its local order.
    pub fn coords(&self, e: &Element) -> [[f64; 2]; 9] {
        e.nodes.map(|n| self.nodes[n])
    }
}

/// Reduced numbering over the master nodes of a [`Mesh::periodic_map`], in node order
/// (deterministic): the reduced index of every master (`usize::MAX` for slaves) and the count.
pub fn reduced_numbering(map: &[(usize, [f64; 2])]) -> (Vec<usize>, usize) {
    let mut red_node = vec![usize::MAX; map.len()];
    let mut n_master = 0;
    for (i, &(m, _)) in map.iter().enumerate() {
        if m == i {
            red_node[i] = n_master;
            n_master += 1;
        }
    }
    (red_node, n_master)
}

fn unreachable_void() -> Result<Elastic, BandgapError> {
    // UnitCell::validate rejects a void that is not the innermost ring.
    Err(BandgapError::Mesh { reason: "a void ring outside the innermost position".into() })
}

/// Mean distance between two surfaces along the rays (for the radial element count).
fn mean_gap(s0: Shape, s1: Shape) -> f64 {
    let n = 32;
    (0..n)
        .map(|i| {
            let th = 2.0 * PI * (i as f64 + 0.5) / n as f64;
            let (p, q) = (s0.at(th), s1.at(th));
            ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt()
        })
        .sum::<f64>()
        / n as f64
}

/// The central hexagonal block of a triangular-lattice O-grid: three rhombi O–V₂ₖ–V₂ₖ₊₁–V₂ₖ₊₂
/// (V_n at 30° + 60°·n on the hexagon of inradius `b`), each an m × m tensor grid at parameters
/// ½(1 + tan ψ / tan 30°), ψ uniform in [−30°, 30°], so that its boundary nodes lie on the
/// uniform rays of the surrounding rings.
fn hex_core_block(b: f64, m: usize, mat: Elastic, ns: &mut NodeSet, out: &mut Vec<Element>) {
    let rc = b * 2.0 / 3f64.sqrt();
    let v = |n: usize| {
        let th = PI / 6.0 + n as f64 * PI / 3.0;
        [rc * th.cos(), rc * th.sin()]
    };
    let t30 = (PI / 6.0).tan();
    let par: Vec<f64> = (0..=2 * m)
        .map(|p| {
            let psi = -PI / 6.0 + p as f64 * (PI / 3.0) / (2 * m) as f64;
            0.5 * (1.0 + psi.tan() / t30)
        })
        .collect();
    for k in 0..3 {
        let (e1, e2) = (v(2 * k), v(2 * k + 2));
        for ex in 0..m {
            for ey in 0..m {
                let mut nodes = [0usize; 9];
                for i in 0..3 {
                    for j in 0..3 {
                        let (s, t) = (par[2 * ex + i], par[2 * ey + j]);
                        nodes[3 * i + j] = ns.id([s * e1[0] + t * e2[0], s * e1[1] + t * e2[1]]);
                    }
                }
                // (s, t) with e1 → e2 counter-clockwise keeps det J > 0.
                out.push(Element { nodes, material: mat });
            }
        }
    }
}
