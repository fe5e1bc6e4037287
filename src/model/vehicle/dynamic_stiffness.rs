//! Small dense linear-algebra steps shared by the car and the half vehicle: the dynamic
//! stiffness D(ω) = K + iωC − ω²M (e^{+iωt}), the receptance T·D⁻¹·Tᵀ at a set of points (faer
//! partial-pivot LU), and the undamped eigenproblem K·φ = ω²·M·φ for a diagonal M.

use super::error::{check_omega, VehicleError};
use crate::model::C64;
use faer::linalg::solvers::Solve;
use faer::{Mat, Side};

/// D(ω) = K + iωC − ω²M, ω in rad/s.
pub(crate) fn dynamic_stiffness(
    mass: &Mat<f64>,
    damping: &Mat<f64>,
    stiffness: &Mat<f64>,
    omega_rad_s: f64,
) -> Mat<C64> {
    let w2 = omega_rad_s * omega_rad_s;
    Mat::from_fn(stiffness.nrows(), stiffness.ncols(), |i, j| {
        C64::new(stiffness[(i, j)] - w2 * mass[(i, j)], omega_rad_s * damping[(i, j)])
    })
}

/// Solves D·X = B by partial-pivot LU and checks that the result is finite.
pub(crate) fn solve(
    d: &Mat<C64>,
    rhs: &Mat<C64>,
    omega_rad_s: f64,
) -> Result<Mat<C64>, VehicleError> {
    let x = d.partial_piv_lu().solve(rhs);
    let finite = (0..x.nrows()).all(|i| (0..x.ncols()).all(|j| x[(i, j)].is_finite()));
    if finite {
        Ok(x)
    } else {
        Err(VehicleError::Singular { omega_rad_s })
    }
}

/// Receptance T·D(ω)⁻¹·Tᵀ at the points selected by the real map `t` (points × DOFs).
/// Rejects ω = 0 and non-finite ω.
pub(crate) fn point_receptance(
    mass: &Mat<f64>,
    damping: &Mat<f64>,
    stiffness: &Mat<f64>,
    t: &Mat<f64>,
    omega_rad_s: f64,
) -> Result<Mat<C64>, VehicleError> {
    check_omega(omega_rad_s)?;
    let d = dynamic_stiffness(mass, damping, stiffness, omega_rad_s);
    let tc = Mat::from_fn(t.nrows(), t.ncols(), |i, j| C64::new(t[(i, j)], 0.0));
    let tt = Mat::from_fn(t.ncols(), t.nrows(), |i, j| C64::new(t[(j, i)], 0.0));
    let x = solve(&d, &tt, omega_rad_s)?;
    Ok(&tc * &x)
}

/// One undamped mode: ω² (rad²/s²) and the mass-normalised shape (φᵀMφ = 1).
pub(crate) struct RawMode {
    pub omega_sq: f64,
    pub shape: Vec<f64>,
}

/// Solves K·φ = ω²·M·φ for symmetric K and diagonal positive M (given as its diagonal) via the
/// symmetric matrix M^{-1/2}·K·M^{-1/2}; modes in ascending ω².
pub(crate) fn undamped_modes(
    stiffness: &Mat<f64>,
    mass_diag: &[f64],
    which: &'static str,
) -> Result<Vec<RawMode>, VehicleError> {
    let n = mass_diag.len();
    let inv_sqrt: Vec<f64> = mass_diag.iter().map(|m| 1.0 / m.sqrt()).collect();
    let s = Mat::from_fn(n, n, |i, j| {
        // Symmetrise against rounding in the assembly.
        0.5 * (stiffness[(i, j)] + stiffness[(j, i)]) * inv_sqrt[i] * inv_sqrt[j]
    });
    let evd = s.self_adjoint_eigen(Side::Lower).map_err(|_| VehicleError::Eigen { which })?;
    let values = evd.S().column_vector();
    let vectors = evd.U();
    Ok((0..n)
        .map(|m| RawMode {
            omega_sq: values[m],
            shape: (0..n).map(|i| vectors[(i, m)] * inv_sqrt[i]).collect(),
        })
        .collect())
}
