//! The dense symmetric linear algebra the estimators need (faer): eigen-decomposition,
//! inverse of a symmetric positive (semi-)definite matrix, Cholesky solves. Matrices are
//! row-major `Vec<f64>` of n×n (small: tens of parameters, at most a few hundred rows).

use super::CalibError;
use faer::{Mat, Side};

/// Eigenvalues (ascending) and eigenvectors (columns, `vecs[i * n + k]` = component i of
/// vector k) of the symmetric matrix `a` (n×n, row-major; the lower triangle is used).
pub fn sym_eigen(a: &[f64], n: usize) -> Result<(Vec<f64>, Vec<f64>), CalibError> {
    let m = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (a[i * n + j] + a[j * n + i]));
    let evd = m
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| CalibError::Numerical(format!("symmetric eigen decomposition: {e:?}")))?;
    let s = evd.S().column_vector();
    let u = evd.U();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&x, &y| s[x].total_cmp(&s[y]));
    let vals = order.iter().map(|&k| s[k]).collect();
    let mut vecs = vec![0.0; n * n];
    for (col, &k) in order.iter().enumerate() {
        for i in 0..n {
            vecs[i * n + col] = u[(i, k)];
        }
    }
    Ok((vals, vecs))
}

/// Inverse of a symmetric positive-definite matrix by its eigen-decomposition; eigenvalues
/// below `floor`·λ_max are raised to it (a pseudo-inverse that stays finite).
pub fn sym_inverse(a: &[f64], n: usize, floor: f64) -> Result<Vec<f64>, CalibError> {
    let (vals, vecs) = sym_eigen(a, n)?;
    let top = vals.last().copied().unwrap_or(0.0).max(f64::MIN_POSITIVE);
    let mut inv = vec![0.0; n * n];
    for (k, &l) in vals.iter().enumerate() {
        let l = l.max(floor * top);
        for i in 0..n {
            let vi = vecs[i * n + k] / l;
            for j in 0..n {
                inv[i * n + j] += vi * vecs[j * n + k];
            }
        }
    }
    Ok(inv)
}

/// Solves a x = b for a symmetric positive-definite `a` by Cholesky; `None` if it is not
/// positive definite.
pub fn chol_solve(a: &[f64], n: usize, b: &[f64]) -> Option<Vec<f64>> {
    let m = Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j]);
    let llt = m.llt(Side::Lower).ok()?;
    let rhs = Mat::<f64>::from_fn(n, 1, |i, _| b[i]);
    let x = faer::linalg::solvers::Solve::solve(&llt, &rhs);
    let out: Vec<f64> = (0..n).map(|i| x[(i, 0)]).collect();
    out.iter().all(|v| v.is_finite()).then_some(out)
}

/// c = a·b for row-major a (r×k) and b (k×c).
pub fn matmul(a: &[f64], b: &[f64], r: usize, k: usize, c: usize) -> Vec<f64> {
    let mut out = vec![0.0; r * c];
    for i in 0..r {
        for l in 0..k {
            let x = a[i * k + l];
            if x != 0.0 {
                for j in 0..c {
                    out[i * c + j] += x * b[l * c + j];
                }
            }
        }
    }
    out
}

/// Solves a X = B for symmetric positive-definite `a` (n×n) and B (n×k, row-major); `None`
/// if `a` is not positive definite.
pub fn chol_solve_multi(a: &[f64], n: usize, b: &[f64], k: usize) -> Option<Vec<f64>> {
    let m = Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j]);
    let llt = m.llt(Side::Lower).ok()?;
    let rhs = Mat::<f64>::from_fn(n, k, |i, j| b[i * k + j]);
    let x = faer::linalg::solvers::Solve::solve(&llt, &rhs);
    let mut out = vec![0.0; n * k];
    for i in 0..n {
        for j in 0..k {
            out[i * k + j] = x[(i, j)];
        }
    }
    out.iter().all(|v| v.is_finite()).then_some(out)
}
