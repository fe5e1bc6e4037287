//! The small dense symmetric algebra the estimators need, on nalgebra's `DMatrix`: the
//! eigen-decomposition, the inverse of a symmetric positive (semi-)definite matrix, and Cholesky
//! solves. The matrices are n×n with n the number of calibrated parameters (tens) or m×m with m
//! the band levels of one passage (at most a few hundred); faer stays with the large sparse and
//! dense solves of the ground model (`lib.rs` says which library owns which matrix).

use super::CalibError;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Sweeps the symmetric QR iteration may take per row before it is called non-convergent.
const EIGEN_SWEEPS_PER_ROW: usize = 200;

/// Eigenvalues (ascending) and the matching unit eigenvectors (as columns) of the symmetric
/// part (A + Aᵀ)/2 of `a`.
pub fn sym_eigen(a: &DMatrix<f64>) -> Result<(DVector<f64>, DMatrix<f64>), CalibError> {
    let n = a.nrows();
    let sym = (a + a.transpose()) * 0.5;
    let evd = SymmetricEigen::try_new(sym, f64::EPSILON, EIGEN_SWEEPS_PER_ROW * n.max(1))
        .ok_or_else(|| {
            CalibError::Numerical(format!(
                "symmetric eigen decomposition of a {n}×{n} matrix did not converge"
            ))
        })?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| evd.eigenvalues[x].total_cmp(&evd.eigenvalues[y]));
    let vals = DVector::from_iterator(n, order.iter().map(|&k| evd.eigenvalues[k]));
    let vecs = DMatrix::from_fn(n, n, |i, col| evd.eigenvectors[(i, order[col])]);
    Ok((vals, vecs))
}

/// Inverse of a symmetric positive-definite matrix by its eigen-decomposition; eigenvalues
/// below `floor`·λ_max are raised to it (a pseudo-inverse that stays finite).
pub fn sym_inverse(a: &DMatrix<f64>, floor: f64) -> Result<DMatrix<f64>, CalibError> {
    let (vals, vecs) = sym_eigen(a)?;
    let top = vals.iter().next_back().copied().unwrap_or(0.0).max(f64::MIN_POSITIVE);
    let inv_vals =
        DVector::from_iterator(vals.len(), vals.iter().map(|&l| 1.0 / l.max(floor * top)));
    Ok(&vecs * DMatrix::from_diagonal(&inv_vals) * vecs.transpose())
}

/// Solves A X = B for a symmetric positive-definite A by Cholesky; `None` if A is not positive
/// definite or the solution is not finite.
pub fn chol_solve(a: DMatrix<f64>, b: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let x = a.cholesky()?.solve(b);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigen_inverse_and_solve_agree_with_hand_values() {
        // [[2, 1], [1, 2]]: eigenvalues 1 and 3, inverse [[2, −1], [−1, 2]]/3.
        let a = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
        let (vals, vecs) = sym_eigen(&a).unwrap();
        assert!((vals[0] - 1.0).abs() < 1e-14 && (vals[1] - 3.0).abs() < 1e-14);
        let back = &vecs * DMatrix::from_diagonal(&vals) * vecs.transpose();
        assert!((back - &a).abs().max() < 1e-14);
        let inv = sym_inverse(&a, 1e-300).unwrap();
        let want = DMatrix::from_row_slice(2, 2, &[2.0, -1.0, -1.0, 2.0]) / 3.0;
        assert!((inv - want).abs().max() < 1e-14);
        let x = chol_solve(a.clone(), &DMatrix::from_column_slice(2, 1, &[3.0, 3.0])).unwrap();
        assert!((x[0] - 1.0).abs() < 1e-14 && (x[1] - 1.0).abs() < 1e-14);
        // Not positive definite: eigenvalues 3 and −1.
        let indefinite = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(chol_solve(indefinite, &DMatrix::from_column_slice(2, 1, &[1.0, 1.0])).is_none());
    }
}
