//! The Bloch–Floquet eigenproblem of a meshed cell: element matrices computed once, master–slave
//! reduction u_slave = u_master·e^{i k·s} (s the lattice shift) applied during assembly (so
//! K_red = TᴴKT and M_red = TᴴMT are Hermitian by construction), and a dense Hermitian
//! generalized eigen-solve per wavevector: Cholesky M = LLᴴ, A = L⁻¹KL⁻ᴴ, eigenvalues of A
//! (faer, no eigenvectors). Frequencies f = √max(λ, 0)/2π, ascending.
//!
//! Cost per k: dense assembly O(n²), Cholesky n³/3, two triangular solves with n right-hand
//! sides 2n³ and the tridiagonal reduction 4n³/3 (complex flops), n = reduced DOFs. Memory 3n²
//! complex values (16 B each).

use super::cell_mesh::Mesh;
use super::{element, BandgapError};
use crate::model::C64;
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::{Mat, Par, Side};
use std::f64::consts::PI;

/// Which wave family of the 2D cross-section (k_z = 0): they decouple exactly for isotropic
/// materials.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Polarisation {
    /// Vertical (anti-plane) displacement u_z: the family that carries the design gap.
    OutOfPlane,
    /// Horizontal (plane-strain) displacements u_x, u_y.
    InPlane,
}

impl Polarisation {
    pub fn name(self) -> &'static str {
        match self {
            Polarisation::OutOfPlane => "out-of-plane",
            Polarisation::InPlane => "in-plane",
        }
    }
    fn dofs_per_node(self) -> usize {
        match self {
            Polarisation::OutOfPlane => 1,
            Polarisation::InPlane => 2,
        }
    }
}

/// A meshed cell ready for eigen-solves at any k.
#[derive(Debug, Clone)]
pub struct BlochSystem {
    pol: Polarisation,
    /// Per element: the reduced index of each local dof's master, its lattice shift, and the
    /// element matrices (row-major, real).
    elems: Vec<ElementData>,
    n_red: usize,
}

#[derive(Debug, Clone)]
struct ElementData {
    red: Vec<usize>,
    shift: Vec<[f64; 2]>,
    k: Vec<f64>,
    m: Vec<f64>,
}

impl BlochSystem {
    /// Builds the element matrices and the dof map.
    pub fn new(mesh: &Mesh, pol: Polarisation) -> Result<BlochSystem, BandgapError> {
        let map = mesh.periodic_map()?;
        let (red_node, n_master) = super::cell_mesh::reduced_numbering(&map);
        let dpn = pol.dofs_per_node();
        let mut elems = Vec::with_capacity(mesh.elements.len());
        for (ie, e) in mesh.elements.iter().enumerate() {
            let x = mesh.coords(e);
            let jr = element::min_jacobian_ratio(&x);
            if jr.is_nan() || jr <= 0.05 {
                return Err(BandgapError::Mesh {
                    reason: format!(
                        "element {ie} is folded or badly distorted (Jacobian ratio {jr:.3})"
                    ),
                });
            }
            let mat = e.material;
            let (k, m) = match pol {
                Polarisation::OutOfPlane => element::antiplane(&x, mat.mu_pa, mat.rho_kg_m3),
                Polarisation::InPlane => {
                    element::inplane(&x, mat.mu_pa, mat.lambda_pa, mat.rho_kg_m3)
                }
            };
            let mut red = Vec::with_capacity(9 * dpn);
            let mut shift = Vec::with_capacity(9 * dpn);
            for &n in &e.nodes {
                let (master, sh) = map[n];
                for d in 0..dpn {
                    red.push(red_node[master] * dpn + d);
                    shift.push(sh);
                }
            }
            elems.push(ElementData { red, shift, k, m });
        }
        Ok(BlochSystem { pol, elems, n_red: n_master * dpn })
    }

    /// Reduced degrees of freedom.
    pub fn n_dofs(&self) -> usize {
        self.n_red
    }

    pub fn polarisation(&self) -> Polarisation {
        self.pol
    }

    /// Reduced Hermitian K(k), M(k) for wavevector k = (k_x, k_y) in rad/m.
    pub fn matrices(&self, k: [f64; 2]) -> (Mat<C64>, Mat<C64>) {
        let n = self.n_red;
        let mut km = Mat::<C64>::zeros(n, n);
        let mut mm = Mat::<C64>::zeros(n, n);
        let ph = |s: [f64; 2]| {
            let arg = k[0] * s[0] + k[1] * s[1];
            C64::new(arg.cos(), arg.sin())
        };
        for e in &self.elems {
            let nd = e.red.len();
            let p: Vec<C64> = e.shift.iter().map(|&s| ph(s)).collect();
            for i in 0..nd {
                let ci = p[i].conj();
                let ri = e.red[i];
                for (j, (&pj, &rj)) in p.iter().zip(&e.red).enumerate() {
                    let w = ci * pj;
                    km[(ri, rj)] += w * e.k[nd * i + j];
                    mm[(ri, rj)] += w * e.m[nd * i + j];
                }
            }
        }
        (km, mm)
    }

    /// The lowest `n_bands` frequencies (Hz, ascending) at wavevector k.
    pub fn frequencies(&self, k: [f64; 2], n_bands: usize) -> Result<Vec<f64>, BandgapError> {
        let (km, mm) = self.matrices(k);
        let eig = generalized_eigenvalues(km, mm).map_err(|reason| BandgapError::Eigen {
            k_rad_m: k,
            polarisation: self.pol.name(),
            reason,
        })?;
        Ok(eig.into_iter().take(n_bands).map(|l| l.max(0.0).sqrt() / (2.0 * PI)).collect())
    }
}

/// Eigenvalues (ascending) of K φ = λ M φ, K Hermitian, M Hermitian positive definite.
pub fn generalized_eigenvalues(k: Mat<C64>, m: Mat<C64>) -> Result<Vec<f64>, String> {
    let llt =
        m.llt(Side::Lower).map_err(|e| format!("mass matrix is not positive definite: {e:?}"))?;
    let l = llt.L();
    let mut x = k;
    solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq); // X = L⁻¹K
    let mut y = x.adjoint().to_owned(); // Xᴴ = K L⁻ᴴ
    solve_lower_triangular_in_place(l, y.as_mut(), Par::Seq); // A = L⁻¹ K L⁻ᴴ
    let mut ev = y
        .self_adjoint_eigenvalues(Side::Lower)
        .map_err(|e| format!("Hermitian eigen-solve did not converge: {e:?}"))?;
    if ev.iter().any(|v| !v.is_finite()) {
        return Err("non-finite eigenvalue".into());
    }
    ev.sort_by(f64::total_cmp);
    Ok(ev)
}
