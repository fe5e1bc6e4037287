//! Element matrices of the 9-node Lagrange quadrilateral (Q9) for the two polarisations of a
//! 2D cross-section with k_z = 0: the anti-plane (out-of-plane, scalar u_z) problem
//! ∇·(μ∇w) + ρω²w = 0 and the in-plane plane-strain problem (u_x, u_y).
//!
//! Integration: 3×3 Gauss for mass and the shear (μ) part of the stiffness; the dilatational
//! (λ) part of the in-plane stiffness is under-integrated with 2×2 Gauss (selective reduced
//! integration), which removes volumetric locking for nearly incompressible rubber (the paper's
//! Vs/Vp reading has ν = 0.4992, λ/μ ≈ 615) while the 3×3 shear part keeps the element free of
//! spurious zero-energy modes. Matrices are symmetric, row-major; real for the band structure,
//! complex (hysteretic moduli, PML stretch) for the finite-row barrier.

use crate::model::C64;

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
    let (k, m) = antiplane_stretched(x, C64::new(mu, 0.0), rho, &|_| C64::new(1.0, 0.0));
    (re(k), re(m))
}

/// In-plane (plane strain) stiffness and mass, 18×18, dofs ordered (u_x, u_y) per node.
pub fn inplane(x: &[[f64; 2]; 9], mu: f64, lambda: f64, rho: f64) -> (Vec<f64>, Vec<f64>) {
    let one = |_: f64| C64::new(1.0, 0.0);
    let (k, m) = inplane_stretched(x, C64::new(mu, 0.0), C64::new(lambda, 0.0), rho, &one);
    (re(k), re(m))
}

fn re(v: Vec<C64>) -> Vec<f64> {
    v.into_iter().map(|z| z.re).collect()
}

/// Physical x-coordinate at a Gauss point.
fn x_at(x: &[[f64; 2]; 9], n: &[f64; 9]) -> f64 {
    (0..9).map(|a| n[a] * x[a][0]).sum()
}

/// Anti-plane matrices with complex moduli and a complex coordinate stretch s(x) along x (a
/// PML, Kausel & Barbosa's direct form: ∂/∂x → (1/s)∂/∂x, dx → s dx):
/// K = ∫ μ (∂ₓN ∂ₓN / s + ∂ᵧN ∂ᵧN s) dA, M = ∫ ρ s N N dA. With s ≡ 1 the plain matrices.
pub fn antiplane_stretched(
    x: &[[f64; 2]; 9],
    mu: C64,
    rho: f64,
    s: &dyn Fn(f64) -> C64,
) -> (Vec<C64>, Vec<C64>) {
    let mut k = vec![C64::new(0.0, 0.0); 81];
    let mut m = vec![C64::new(0.0, 0.0); 81];
    for &(xi, wx) in &G3 {
        for &(eta, wy) in &G3 {
            let (n, g, det) = at(x, xi, eta);
            let sx = s(x_at(x, &n));
            let w = det * wx * wy;
            let (kx, ky) = (mu * w / sx, mu * w * sx);
            let mw = sx * (w * rho);
            for a in 0..9 {
                for b in 0..9 {
                    k[9 * a + b] += kx * (g[a][0] * g[b][0]) + ky * (g[a][1] * g[b][1]);
                    m[9 * a + b] += mw * (n[a] * n[b]);
                }
            }
        }
    }
    (k, m)
}

/// In-plane (plane strain) matrices, 18×18, dofs (u_x, u_y) per node, with complex moduli and
/// the stretch s(x) along x: the strains use ∂ₓ/s, the integrals carry s. Shear part and mass
/// at 3×3 Gauss points, the λ (div u)² part at 2×2 (selective reduced integration).
pub fn inplane_stretched(
    x: &[[f64; 2]; 9],
    mu: C64,
    lambda: C64,
    rho: f64,
    s: &dyn Fn(f64) -> C64,
) -> (Vec<C64>, Vec<C64>) {
    let z = C64::new(0.0, 0.0);
    let mut k = vec![z; 324];
    let mut m = vec![z; 324];
    // Stretched gradients at one Gauss point, and the weight with s.
    let grads = |xi: f64, eta: f64, wq: f64| {
        let (n, g, det) = at(x, xi, eta);
        let sx = s(x_at(x, &n));
        let gs: Vec<[C64; 2]> =
            g.iter().map(|d| [C64::new(d[0], 0.0) / sx, C64::new(d[1], 0.0)]).collect();
        (n, gs, sx * (det * wq))
    };
    // Shear part: μ(2ε_xx² + 2ε_yy² + γ_xy²) → full integration; and the mass.
    for &(xi, wx) in &G3 {
        for &(eta, wy) in &G3 {
            let (n, g, w) = grads(xi, eta, wx * wy);
            let wm = w * mu;
            for a in 0..9 {
                for b in 0..9 {
                    let (ax, ay, bx, by) = (g[a][0], g[a][1], g[b][0], g[b][1]);
                    k[18 * (2 * a) + 2 * b] += wm * (2.0 * ax * bx + ay * by);
                    k[18 * (2 * a + 1) + 2 * b + 1] += wm * (2.0 * ay * by + ax * bx);
                    k[18 * (2 * a) + 2 * b + 1] += wm * (ay * bx);
                    k[18 * (2 * a + 1) + 2 * b] += wm * (ax * by);
                    let mm = w * (rho * n[a] * n[b]);
                    m[18 * (2 * a) + 2 * b] += mm;
                    m[18 * (2 * a + 1) + 2 * b + 1] += mm;
                }
            }
        }
    }
    // Dilatational part λ (div u)² → 2×2 reduced integration.
    for &(xi, wx) in &G2 {
        for &(eta, wy) in &G2 {
            let (_, g, w) = grads(xi, eta, wx * wy);
            let wl = w * lambda;
            for a in 0..9 {
                for b in 0..9 {
                    for (r, c) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                        k[18 * (2 * a + r) + 2 * b + c] += wl * g[a][r] * g[b][c];
                    }
                }
            }
        }
    }
    (k, m)
}
