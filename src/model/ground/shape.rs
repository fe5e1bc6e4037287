//! Shape functions of the 8-node serendipity quad (Q8) and of its 3-node edges, their
//! isoparametric Jacobian and physical gradients, and the Gauss rules used with them.

/// Natural coordinates of the Q8 nodes: corners counter-clockwise, then mid-sides 0–1, 1–2,
/// 2–3, 3–0.
pub const Q8_NODES: [(f64, f64); 8] = [
    (-1.0, -1.0),
    (1.0, -1.0),
    (1.0, 1.0),
    (-1.0, 1.0),
    (0.0, -1.0),
    (1.0, 0.0),
    (0.0, 1.0),
    (-1.0, 0.0),
];

/// 3-point Gauss–Legendre rule on [−1, 1]: (point, weight).
pub const GAUSS3: [(f64, f64); 3] =
    [(-0.774_596_669_241_483_4, 5.0 / 9.0), (0.0, 8.0 / 9.0), (0.774_596_669_241_483_4, 5.0 / 9.0)];

/// Shape values, physical gradients (∂/∂x, ∂/∂z) and det J at one point.
#[derive(Debug, Clone, Copy)]
pub struct ShapeAt {
    /// N_a.
    pub n: [f64; 8],
    /// (∂N_a/∂x, ∂N_a/∂z).
    pub grad: [[f64; 2]; 8],
    /// det ∂(x, z)/∂(ξ, η).
    pub det: f64,
    /// Physical position (x, z).
    pub x: [f64; 2],
}

/// Q8 shape values and natural derivatives at (ξ, η).
pub fn q8_natural(xi: f64, eta: f64) -> ([f64; 8], [[f64; 2]; 8]) {
    let mut n = [0.0; 8];
    let mut d = [[0.0; 2]; 8];
    for (a, &(xa, ea)) in Q8_NODES.iter().enumerate() {
        if a < 4 {
            let (p, q) = (1.0 + xi * xa, 1.0 + eta * ea);
            n[a] = 0.25 * p * q * (xi * xa + eta * ea - 1.0);
            d[a] = [
                0.25 * xa * q * (2.0 * xi * xa + eta * ea),
                0.25 * ea * p * (xi * xa + 2.0 * eta * ea),
            ];
        } else if xa == 0.0 {
            n[a] = 0.5 * (1.0 - xi * xi) * (1.0 + eta * ea);
            d[a] = [-xi * (1.0 + eta * ea), 0.5 * ea * (1.0 - xi * xi)];
        } else {
            n[a] = 0.5 * (1.0 + xi * xa) * (1.0 - eta * eta);
            d[a] = [0.5 * xa * (1.0 - eta * eta), -eta * (1.0 + xi * xa)];
        }
    }
    (n, d)
}

/// Shape data of the element with node positions `x` at (ξ, η). A non-positive `det` means an
/// inverted element; the gradients are then meaningless.
pub fn q8_at(x: &[[f64; 2]; 8], xi: f64, eta: f64) -> ShapeAt {
    let (n, d) = q8_natural(xi, eta);
    let mut j = [[0.0; 2]; 2]; // j[r][c] = ∂x_r/∂ξ_c
    let mut pos = [0.0; 2];
    for a in 0..8 {
        for r in 0..2 {
            j[r][0] += x[a][r] * d[a][0];
            j[r][1] += x[a][r] * d[a][1];
            pos[r] += x[a][r] * n[a];
        }
    }
    let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
    let inv = if det != 0.0 { 1.0 / det } else { 0.0 };
    let mut grad = [[0.0; 2]; 8];
    for a in 0..8 {
        // ∇N = J⁻ᵀ ∂N/∂ξ
        grad[a][0] = inv * (j[1][1] * d[a][0] - j[1][0] * d[a][1]);
        grad[a][1] = inv * (-j[0][1] * d[a][0] + j[0][0] * d[a][1]);
    }
    ShapeAt { n, grad, det, x: pos }
}

/// Natural coordinates (ξ, η) of physical point p in the element, by Newton iteration from the
/// centre; `None` if it does not converge or lands outside [−1, 1]² (with tolerance `tol`).
pub fn q8_inverse(x: &[[f64; 2]; 8], p: [f64; 2], tol: f64) -> Option<(f64, f64)> {
    let (mut xi, mut eta) = (0.0, 0.0);
    for _ in 0..30 {
        let (n, d) = q8_natural(xi, eta);
        let mut j = [[0.0; 2]; 2];
        let mut f = [-p[0], -p[1]];
        for a in 0..8 {
            for r in 0..2 {
                j[r][0] += x[a][r] * d[a][0];
                j[r][1] += x[a][r] * d[a][1];
                f[r] += x[a][r] * n[a];
            }
        }
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if det.abs() < 1e-300 {
            return None;
        }
        let dxi = (j[1][1] * f[0] - j[0][1] * f[1]) / det;
        let deta = (-j[1][0] * f[0] + j[0][0] * f[1]) / det;
        xi = (xi - dxi).clamp(-3.0, 3.0);
        eta = (eta - deta).clamp(-3.0, 3.0);
        if dxi.abs() + deta.abs() < 1e-13 {
            break;
        }
    }
    let q = q8_at(x, xi, eta).x;
    let scale = (x[0][0] - x[2][0]).abs() + (x[0][1] - x[2][1]).abs() + (x[1][0] - x[3][0]).abs();
    let close = ((q[0] - p[0]).abs() + (q[1] - p[1]).abs()) < 1e-9 * scale.max(1e-12);
    (close && xi.abs() <= 1.0 + tol && eta.abs() <= 1.0 + tol).then_some((xi, eta))
}

/// 1D quadratic shape functions on an edge (nodes at s = −1, 0, +1) and their derivatives.
pub fn edge3(s: f64) -> ([f64; 3], [f64; 3]) {
    ([0.5 * s * (s - 1.0), 1.0 - s * s, 0.5 * s * (s + 1.0)], [s - 0.5, -2.0 * s, s + 0.5])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partition_of_unity_and_kronecker() {
        for (a, &(xa, ea)) in Q8_NODES.iter().enumerate() {
            let (n, _) = q8_natural(xa, ea);
            for (b, v) in n.iter().enumerate() {
                assert!((v - if a == b { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        let (n, d) = q8_natural(0.3, -0.7);
        assert!((n.iter().sum::<f64>() - 1.0).abs() < 1e-14);
        assert!(d.iter().map(|g| g[0]).sum::<f64>().abs() < 1e-14);
        // Inverse map of a distorted element.
        let x = [
            [0.0, 0.0],
            [2.0, 0.1],
            [2.2, 1.9],
            [0.1, 1.5],
            [1.0, 0.0],
            [2.15, 1.0],
            [1.1, 1.75],
            [0.0, 0.8],
        ];
        let p = q8_at(&x, 0.25, -0.4).x;
        let (xi, eta) = q8_inverse(&x, p, 1e-9).expect("inside");
        assert!((xi - 0.25).abs() < 1e-10 && (eta + 0.4).abs() < 1e-10);
    }
}
