//! The Kirchhoff slab with free edges (track-model §4.1): an orthonormal Legendre product Ritz
//! basis p_i(ξ)p_j(η) on the rectangle (ξ along the track, η across), which contains the three
//! rigid-body modes exactly and satisfies the free-edge (natural) conditions variationally. The
//! full energy U = (D/2)∫∫[w_xx² + w_yy² + 2ν w_xx w_yy + 2(1−ν)w_xy²]dA is used, so the ν and
//! twist terms are included. Free-plate modes (and slab-on-springs modes) come from the real
//! symmetric eigenproblem; the mass matrix of the orthonormal basis is ρh·(l·B/4)·I.
//!
//! Coordinates: y ∈ [0, l] along the track (cell coordinates), x ∈ [−B/2, B/2] across; SI units.

use super::error::TrackError;
use faer::{Mat, Side};

/// Orthonormal Legendre values, first and second derivatives at ξ ∈ [−1, 1] for degrees 0..n.
pub fn legendre_all(n: usize, xi: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut p = vec![0.0; n];
    let mut d1 = vec![0.0; n];
    let mut d2 = vec![0.0; n];
    if n == 0 {
        return (p, d1, d2);
    }
    p[0] = 1.0;
    if n > 1 {
        p[1] = xi;
        d1[1] = 1.0;
    }
    for k in 1..n.saturating_sub(1) {
        let kf = k as f64;
        p[k + 1] = ((2.0 * kf + 1.0) * xi * p[k] - kf * p[k - 1]) / (kf + 1.0);
        d1[k + 1] = d1[k - 1] + (2.0 * kf + 1.0) * p[k];
        d2[k + 1] = d2[k - 1] + (2.0 * kf + 1.0) * d1[k];
    }
    for k in 0..n {
        let s = ((2 * k + 1) as f64 / 2.0).sqrt();
        p[k] *= s;
        d1[k] *= s;
        d2[k] *= s;
    }
    (p, d1, d2)
}

/// 1-D integrals on [−1, 1] of the orthonormal basis: (∫p_i'p_k', ∫p_i''p_k'', ∫p_i''p_k),
/// each n×n row-major.
fn beam_integrals(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (gx, gw) = super::quad::gauss_legendre(n + 2);
    let mut i1 = vec![0.0; n * n];
    let mut i2 = vec![0.0; n * n];
    let mut i20 = vec![0.0; n * n];
    for (x, w) in gx.iter().zip(&gw) {
        let (p, d1, d2) = legendre_all(n, *x);
        for i in 0..n {
            for k in 0..n {
                i1[i * n + k] += w * d1[i] * d1[k];
                i2[i * n + k] += w * d2[i] * d2[k];
                i20[i * n + k] += w * d2[i] * p[k];
            }
        }
    }
    (i1, i2, i20)
}

/// Free rectangular plate in the Legendre Ritz basis.
#[derive(Debug, Clone)]
pub struct PlateRitz {
    /// Length along the track l, m.
    pub length: f64,
    /// Width across B, m.
    pub width: f64,
    /// Bending stiffness D, N·m.
    pub d: f64,
    /// Mass per area ρh, kg/m².
    pub rho_h: f64,
    /// Basis size along (polynomial degrees 0..n_along).
    pub n_along: usize,
    /// Basis size across.
    pub n_across: usize,
    /// Stiffness matrix (N×N, N = n_along·n_across, index i·n_across + j), N/m per unit coefficient².
    pub k: Vec<f64>,
    /// Diagonal mass of the orthonormal basis, ρh·l·B/4, kg.
    pub m0: f64,
}

impl PlateRitz {
    /// Assemble the Ritz stiffness of a free plate.
    pub fn new(
        length: f64,
        width: f64,
        d: f64,
        rho_h: f64,
        nu: f64,
        n_along: usize,
        n_across: usize,
    ) -> Self {
        let (ny, nx) = (n_along, n_across);
        let (i1y, i2y, i20y) = beam_integrals(ny);
        let (i1x, i2x, i20x) = beam_integrals(nx);
        let cy = 2.0 / length;
        let cx = 2.0 / width;
        let jac = length * width / 4.0;
        let n = ny * nx;
        let mut k = vec![0.0; n * n];
        for i in 0..ny {
            for j in 0..nx {
                let a = i * nx + j;
                for kk in 0..ny {
                    for l in 0..nx {
                        let b = kk * nx + l;
                        let djl = if j == l { 1.0 } else { 0.0 };
                        let dik = if i == kk { 1.0 } else { 0.0 };
                        let mut v = cy.powi(4) * i2y[i * ny + kk] * djl
                            + cx.powi(4) * dik * i2x[j * nx + l];
                        v += nu
                            * cx
                            * cx
                            * cy
                            * cy
                            * (i20y[kk * ny + i] * i20x[j * nx + l]
                                + i20y[i * ny + kk] * i20x[l * nx + j]);
                        v += 2.0
                            * (1.0 - nu)
                            * cx
                            * cx
                            * cy
                            * cy
                            * i1y[i * ny + kk]
                            * i1x[j * nx + l];
                        k[a * n + b] = d * jac * v;
                    }
                }
            }
        }
        PlateRitz { length, width, d, rho_h, n_along, n_across, k, m0: rho_h * jac }
    }

    /// Basis size N.
    pub fn size(&self) -> usize {
        self.n_along * self.n_across
    }

    /// Basis function values ψ_a(x, y) at a point (y along from 0, x across from the centre).
    pub fn basis_at(&self, x: f64, y: f64) -> Vec<f64> {
        let xi = 2.0 * y / self.length - 1.0;
        let eta = 2.0 * x / self.width;
        let (py, _, _) = legendre_all(self.n_along, xi);
        let (px, _, _) = legendre_all(self.n_across, eta);
        let mut out = Vec::with_capacity(self.size());
        for a in &py {
            for b in &px {
                out.push(a * b);
            }
        }
        out
    }

    /// Modes of the plate with extra point springs (stiffness, x, y): angular frequencies ω
    /// (rad/s, ascending) and mode shapes as basis coefficients normalised to modal mass ρh·l·B
    /// (so that the mean square of the shape over the plate is 1). Column m of the returned
    /// row-major N×N matrix is mode m.
    pub fn modes(&self, springs: &[(f64, f64, f64)]) -> Result<(Vec<f64>, Vec<f64>), TrackError> {
        let n = self.size();
        let mut kt = self.k.clone();
        for &(ks, x, y) in springs {
            let psi = self.basis_at(x, y);
            for a in 0..n {
                for b in 0..n {
                    kt[a * n + b] += ks * psi[a] * psi[b];
                }
            }
        }
        let m0 = self.m0;
        let mat = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (kt[i * n + j] + kt[j * n + i]) / m0);
        let evd = mat.self_adjoint_eigen(Side::Lower).map_err(|_| TrackError::Invalid {
            key: "slab.ritz".into(),
            reason: "symmetric eigen decomposition of the plate did not converge".into(),
        })?;
        let s = evd.S().column_vector();
        let u = evd.U();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| s[a].partial_cmp(&s[b]).unwrap_or(std::cmp::Ordering::Equal));
        let mut omega = Vec::with_capacity(n);
        let mut shapes = vec![0.0; n * n];
        for (col, &m) in order.iter().enumerate() {
            omega.push(s[m].max(0.0).sqrt());
            for a in 0..n {
                // unit eigenvector · 2 → modal mass m0·4 = ρh·l·B
                shapes[a * n + col] = 2.0 * u[(a, m)];
            }
        }
        Ok((omega, shapes))
    }
}

/// Leissa's non-dimensional frequencies λ = ω a²√(ρh/D) of the free square plate (side a).
pub fn free_square_plate_lambdas(nu: f64, n: usize) -> Result<Vec<f64>, TrackError> {
    let p = PlateRitz::new(1.0, 1.0, 1.0, 1.0, nu, n, n);
    Ok(p.modes(&[])?.0)
}
