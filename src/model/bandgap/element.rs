//! Element matrices of the 9-node Lagrange quadrilateral (Q9) for the two polarisations of a
//! 2D cross-section with k_z = 0: the anti-plane (out-of-plane, scalar u_z) problem
//! ∇·(μ∇w) + ρω²w = 0 and the in-plane plane-strain problem (u_x, u_y).
//!
//! Integration: 3×3 Gauss for mass and the shear (μ) part of the stiffness; the dilatational
//! (λ) part of the in-plane stiffness is under-integrated with 2×2 Gauss (selective reduced
//! integration), which removes volumetric locking for nearly incompressible rubber (the paper's
//! Vs/Vp reading has ν = 0.4992, λ/μ ≈ 615) while the 3×3 shear part keeps the element free of
//! spurious zero-energy modes. Matrices are real, symmetric, row-major.

/// 1D quadratic Lagrange shape functions at nodes −1, 0, 1 and their derivatives.
fn lagrange(s: f64) -> ([f64; 3], [f64; 3]) {
    ([0.5 * s * (s - 1.0), 1.0 - s * s, 0.5 * s * (s + 1.0)], [s - 0.5, -2.0 * s, s + 0.5])
}

const G3: [(f64, f64); 3] =
    [(-0.774_596_669_241_483_4, 5.0 / 9.0), (0.0, 8.0 / 9.0), (0.774_596_669_241_483_4, 5.0 / 9.0)];
const G2: [(f64, f64); 2] = [(-0.577_350_269_189_625_8, 1.0), (0.577_350_269_189_625_8, 1.0)];

/// Shape values N_a and physical gradients ∇N_a at (ξ, η), and |det J|.
fn at(x: &[[f64; 2]; 9], xi: f64, eta: f64) -> ([f64; 9], [[f64; 2]; 9], f64) {
    let (lx, dx) = lagrange(xi);
    let (ly, dy) = lagrange(eta);
    let mut n = [0.0; 9];
    let mut dn = [[0.0; 2]; 9];
    for i in 0..3 {
        for j in 0..3 {
            n[3 * i + j] = lx[i] * ly[j];
            dn[3 * i + j] = [dx[i] * ly[j], lx[i] * dy[j]];
        }
    }
    // J = ∂(x, y)/∂(ξ, η)
    let mut jm = [[0.0; 2]; 2];
    for a in 0..9 {
        for r in 0..2 {
            jm[r][0] += x[a][r] * dn[a][0];
            jm[r][1] += x[a][r] * dn[a][1];
        }
    }
    let det = jm[0][0] * jm[1][1] - jm[0][1] * jm[1][0];
    // ∇N = J⁻ᵀ ∂N/∂(ξ, η)
    let inv = [[jm[1][1] / det, -jm[0][1] / det], [-jm[1][0] / det, jm[0][0] / det]];
    let mut g = [[0.0; 2]; 9];
    for a in 0..9 {
        g[a][0] = inv[0][0] * dn[a][0] + inv[1][0] * dn[a][1];
        g[a][1] = inv[0][1] * dn[a][0] + inv[1][1] * dn[a][1];
    }
    (n, g, det.abs())
}

/// Element area, m².
pub fn area(x: &[[f64; 2]; 9]) -> f64 {
    let mut s = 0.0;
    for &(xi, wx) in &G3 {
        for &(eta, wy) in &G3 {
            s += at(x, xi, eta).2 * wx * wy;
        }
    }
    s
}

/// Smallest |det J| over the 3×3 Gauss points relative to the element's mean (a distortion
/// check; ≤ 0 would mean a folded element).
pub fn min_jacobian_ratio(x: &[[f64; 2]; 9]) -> f64 {
    let mut dets = Vec::with_capacity(9);
    for &(xi, _) in &G3 {
        for &(eta, _) in &G3 {
            dets.push(at(x, xi, eta).2);
        }
    }
    let mean = dets.iter().sum::<f64>() / 9.0;
    dets.iter().copied().fold(f64::INFINITY, f64::min) / mean
}

/// Anti-plane stiffness (μ ∇N·∇N) and mass (ρ N N), 9×9 each.
pub fn antiplane(x: &[[f64; 2]; 9], mu: f64, rho: f64) -> (Vec<f64>, Vec<f64>) {
    let mut k = vec![0.0; 81];
    let mut m = vec![0.0; 81];
    for &(xi, wx) in &G3 {
        for &(eta, wy) in &G3 {
            let (n, g, det) = at(x, xi, eta);
            let w = det * wx * wy;
            for a in 0..9 {
                for b in 0..9 {
                    k[9 * a + b] += w * mu * (g[a][0] * g[b][0] + g[a][1] * g[b][1]);
                    m[9 * a + b] += w * rho * n[a] * n[b];
                }
            }
        }
    }
    (k, m)
}

/// In-plane (plane strain) stiffness and mass, 18×18, dofs ordered (u_x, u_y) per node.
pub fn inplane(x: &[[f64; 2]; 9], mu: f64, lambda: f64, rho: f64) -> (Vec<f64>, Vec<f64>) {
    let mut k = vec![0.0; 324];
    let mut m = vec![0.0; 324];
    // Shear part: μ(2ε_xx² + 2ε_yy² + γ_xy²) → full integration; and the mass.
    for &(xi, wx) in &G3 {
        for &(eta, wy) in &G3 {
            let (n, g, det) = at(x, xi, eta);
            let w = det * wx * wy;
            for a in 0..9 {
                for b in 0..9 {
                    let (ax, ay, bx, by) = (g[a][0], g[a][1], g[b][0], g[b][1]);
                    // d(ε)/d(u_a) · D_μ · d(ε)/d(u_b) for the four dof pairs.
                    let kxx = mu * (2.0 * ax * bx + ay * by);
                    let kyy = mu * (2.0 * ay * by + ax * bx);
                    let kxy = mu * ay * bx;
                    let kyx = mu * ax * by;
                    k[18 * (2 * a) + 2 * b] += w * kxx;
                    k[18 * (2 * a + 1) + 2 * b + 1] += w * kyy;
                    k[18 * (2 * a) + 2 * b + 1] += w * kxy;
                    k[18 * (2 * a + 1) + 2 * b] += w * kyx;
                    let mm = w * rho * n[a] * n[b];
                    m[18 * (2 * a) + 2 * b] += mm;
                    m[18 * (2 * a + 1) + 2 * b + 1] += mm;
                }
            }
        }
    }
    // Dilatational part λ (div u)² → 2×2 reduced integration.
    for &(xi, wx) in &G2 {
        for &(eta, wy) in &G2 {
            let (_, g, det) = at(x, xi, eta);
            let w = det * wx * wy * lambda;
            for a in 0..9 {
                for b in 0..9 {
                    for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                        k[18 * (2 * a + r) + 2 * b + c] += w * g[a][r] * g[b][c];
                    }
                }
            }
        }
    }
    (k, m)
}
