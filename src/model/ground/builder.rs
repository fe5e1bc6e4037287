//! The linear-quad scaffold every mesh block writes into (nodes merged by position, corner
//! quads with a material), and its conversion to 8-node serendipity quads (Q8): one mid-side
//! node per edge, on the arc when both ends lie on the same tube circle (lining faces), else at
//! the straight midpoint; element orientation made counter-clockwise in (ξ, η) → (x, z).

use super::section_mesh::Element;
use std::collections::HashMap;

/// Position quantum for merging nodes, m (grid and O-grid blocks compute shared nodes from
/// the same line coordinates, so they agree to rounding).
const MERGE_QUANTUM_M: f64 = 1e-7;

/// A circle a node lies on: (tube index, centre, radius).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Circle {
    pub tube: usize,
    pub centre: [f64; 2],
    pub radius: f64,
}

#[derive(Debug, Default)]
pub(super) struct Builder {
    pub nodes: Vec<[f64; 2]>,
    circle: Vec<Option<Circle>>,
    index: HashMap<(i64, i64), usize>,
    pub quads: Vec<([usize; 4], usize)>,
}

impl Builder {
    /// The node at p (merged with an existing one at the same position).
    pub fn node(&mut self, p: [f64; 2]) -> usize {
        let key =
            ((p[0] / MERGE_QUANTUM_M).round() as i64, (p[1] / MERGE_QUANTUM_M).round() as i64);
        if let Some(&i) = self.index.get(&key) {
            return i;
        }
        let i = self.nodes.len();
        self.nodes.push(p);
        self.circle.push(None);
        self.index.insert(key, i);
        i
    }

    /// A node on a tube circle at angle φ (x = xc + r cos φ, z = zc + r sin φ).
    pub fn circle_node(&mut self, c: Circle, phi: f64) -> usize {
        let i = self.node([c.centre[0] + c.radius * phi.cos(), c.centre[1] + c.radius * phi.sin()]);
        self.circle[i] = Some(c);
        i
    }

    /// A corner quad of material `material` (any orientation).
    pub fn quad(&mut self, c: [usize; 4], material: usize) {
        self.quads.push((c, material));
    }

    /// The Q8 mesh: nodes (corner nodes first, then mid-side nodes) and elements with their
    /// material (the PML flag is left false for the caller to set).
    pub fn into_q8(self) -> (Vec<[f64; 2]>, Vec<Element>) {
        let mut nodes = self.nodes.clone();
        let mut mids: HashMap<(usize, usize), usize> = HashMap::new();
        let mut elements = Vec::with_capacity(self.quads.len());
        for &(c, material) in &self.quads {
            let p = |i: usize| self.nodes[c[i]];
            let area2: f64 = (0..4)
                .map(|i| {
                    let (a, b) = (p(i), p((i + 1) % 4));
                    a[0] * b[1] - b[0] * a[1]
                })
                .sum();
            let c = if area2 < 0.0 { [c[0], c[3], c[2], c[1]] } else { c };
            let mut e = [0usize; 8];
            e[..4].copy_from_slice(&c);
            for k in 0..4 {
                let (a, b) = (c[k], c[(k + 1) % 4]);
                let key = (a.min(b), a.max(b));
                let id = *mids.entry(key).or_insert_with(|| {
                    nodes.push(self.midpoint(a, b));
                    nodes.len() - 1
                });
                e[4 + k] = id;
            }
            elements.push(Element { nodes: e, material, pml: false });
        }
        (nodes, elements)
    }

    fn midpoint(&self, a: usize, b: usize) -> [f64; 2] {
        let (pa, pb) = (self.nodes[a], self.nodes[b]);
        let straight = [(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0];
        match (self.circle[a], self.circle[b]) {
            (Some(ca), Some(cb)) if ca == cb => {
                let (ux, uz) = (straight[0] - ca.centre[0], straight[1] - ca.centre[1]);
                let len = (ux * ux + uz * uz).sqrt();
                // Only an arc between neighbours (the chord midpoint is well inside the circle
                // but not at its centre); a diameter-like edge stays straight.
                if len > 0.5 * ca.radius {
                    [ca.centre[0] + ca.radius * ux / len, ca.centre[1] + ca.radius * uz / len]
                } else {
                    straight
                }
            }
            _ => straight,
        }
    }
}

/// Coordinates of `count` uniform intervals over [a, b], appended without the first point.
pub(super) fn push_uniform(lines: &mut Vec<f64>, a: f64, b: f64, count: usize) {
    for k in 1..=count {
        lines.push(if k == count { b } else { a + (b - a) * k as f64 / count as f64 });
    }
}

/// Intervals needed to cover `len` with elements no longer than `h` (at least 1).
pub(super) fn count_for(len: f64, h: f64) -> usize {
    ((len / h) - 1e-9).ceil().max(1.0) as usize
}
