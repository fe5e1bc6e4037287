//! Points in the mesh: the element containing a physical point, its natural coordinates and
//! the shape-function weights, so loads are distributed (consistent nodal forces N_a(ξ)) and
//! responses interpolated (Σ N_a u_a) with the same weights, which keeps reciprocity exact.

use super::section_mesh::Mesh;
use super::shape::{q8_inverse, q8_natural};

/// Shape-function weights of a point: (node, N_a) for the 8 nodes of its element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointWeights {
    /// Element index.
    pub element: usize,
    /// (node id, weight).
    pub weights: [(usize, f64); 8],
}

/// Where a point falls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Location {
    /// Inside a physical (non-PML) element.
    Inside(PointWeights),
    /// Only inside PML elements.
    InPml,
    /// Outside every element (a tunnel's air space, or beyond the mesh).
    Outside,
}

/// Locates p = (x, z), preferring physical elements (a point on a PML interface counts as
/// physical).
pub fn locate(mesh: &Mesh, p: [f64; 2]) -> Location {
    let mut in_pml = false;
    for (k, e) in mesh.elements.iter().enumerate() {
        let x = e.nodes.map(|i| mesh.nodes[i]);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in &x {
            for d in 0..2 {
                lo[d] = lo[d].min(q[d]);
                hi[d] = hi[d].max(q[d]);
            }
        }
        let pad = 1e-9 * (1.0 + (hi[0] - lo[0]) + (hi[1] - lo[1]));
        if p[0] < lo[0] - pad || p[0] > hi[0] + pad || p[1] < lo[1] - pad || p[1] > hi[1] + pad {
            continue;
        }
        let Some((xi, eta)) = q8_inverse(&x, p, 1e-9) else { continue };
        if e.pml {
            in_pml = true;
            continue;
        }
        let (n, _) = q8_natural(xi, eta);
        let mut weights = [(0usize, 0.0); 8];
        for a in 0..8 {
            weights[a] = (e.nodes[a], n[a]);
        }
        return Location::Inside(PointWeights { element: k, weights });
    }
    if in_pml {
        Location::InPml
    } else {
        Location::Outside
    }
}
