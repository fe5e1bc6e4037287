//! Dense complex LU (faer, partial pivoting) with row equilibration, used for the cell
//! (2 + 2N_r + N_m unknowns) and Eq. 14 (N wheels) solves. A pivot ratio below
//! [`PIVOT_RATIO_MIN`] is reported as [`TrackError::Singular`], never as a NaN.
//!
//! The factorisation and the solves run sequentially (`Par::Seq`): every caller already runs
//! many small systems in parallel over ω or β with rayon, and faer's default (global rayon)
//! parallelism nested inside those loops made a 160-unknown cell solve ≈ 2.5× slower.

use super::error::TrackError;
use crate::model::C64;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{Conj, Mat, Par};

/// Smallest admissible ratio of smallest to largest pivot modulus (after row equilibration).
pub const PIVOT_RATIO_MIN: f64 = 1e-14;

/// LU factors of a row-equilibrated square matrix (faer partial-pivoting LU).
#[derive(Debug)]
pub struct Lu {
    n: usize,
    /// L (strictly lower, unit diagonal implied) and U (upper) in one matrix.
    lu: Mat<C64>,
    perm_fwd: Vec<usize>,
    perm_bwd: Vec<usize>,
    row_scale: Vec<f64>,
}

/// Factor the row-major n×n matrix `a`; `context`, `omega`, `beta` label errors.
pub fn lu_factor(
    n: usize,
    mut a: Vec<C64>,
    context: &'static str,
    omega: f64,
    beta: f64,
) -> Result<Lu, TrackError> {
    if a.len() != n * n {
        return Err(TrackError::Dimension {
            what: "lu_factor matrix",
            expected: n * n,
            got: a.len(),
        });
    }
    let mut row_scale = vec![1.0; n];
    for i in 0..n {
        // max(|re|, |im|) is within √2 of |z|, which is all an equilibration needs, and avoids
        // a hypot per entry (11 % of a reduced passage's CPU, perf 2026-12-24).
        let m =
            a[i * n..(i + 1) * n].iter().map(|z| z.re.abs().max(z.im.abs())).fold(0.0, f64::max);
        if !m.is_finite() {
            return Err(TrackError::NonFinite { context, omega, beta });
        }
        if m == 0.0 {
            return Err(TrackError::Singular { context, omega, beta, pivot_ratio: 0.0 });
        }
        row_scale[i] = 1.0 / m;
        for z in &mut a[i * n..(i + 1) * n] {
            *z *= 1.0 / m;
        }
    }
    let mut lu = Mat::<C64>::from_fn(n, n, |i, j| a[i * n + j]);
    let mut perm_fwd = vec![0usize; n];
    let mut perm_bwd = vec![0usize; n];
    let par = Par::Seq;
    let mut buf =
        MemBuffer::new(factor::lu_in_place_scratch::<usize, C64>(n, n, par, Default::default()));
    factor::lu_in_place(
        lu.as_mut(),
        &mut perm_fwd,
        &mut perm_bwd,
        par,
        MemStack::new(&mut buf),
        Default::default(),
    );
    let (mut pmax, mut pmin) = (0.0f64, f64::INFINITY);
    for k in 0..n {
        let p = lu[(k, k)].norm();
        if !p.is_finite() {
            return Err(TrackError::NonFinite { context, omega, beta });
        }
        pmax = pmax.max(p);
        pmin = pmin.min(p);
    }
    if n > 0 && (pmin == 0.0 || pmin < PIVOT_RATIO_MIN * pmax) {
        return Err(TrackError::Singular { context, omega, beta, pivot_ratio: pmin / pmax });
    }
    Ok(Lu { n, lu, perm_fwd, perm_bwd, row_scale })
}

impl Lu {
    /// Dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Solve A x = b for one right-hand side.
    pub fn solve(&self, b: &[C64]) -> Vec<C64> {
        let mut rhs = Mat::<C64>::from_fn(self.n, 1, |i, _| b[i] * self.row_scale[i]);
        let par = Par::Seq;
        let mut buf = MemBuffer::new(solve::solve_in_place_scratch::<usize, C64>(self.n, 1, par));
        // The permutation came from lu_in_place over this n, so forward/inverse are consistent.
        let perm = PermRef::new_checked(&self.perm_fwd, &self.perm_bwd, self.n);
        solve::solve_in_place_with_conj(
            self.lu.as_ref(),
            self.lu.as_ref(),
            perm,
            Conj::No,
            rhs.as_mut(),
            par,
            MemStack::new(&mut buf),
        );
        (0..self.n).map(|i| rhs[(i, 0)]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn solves_and_detects_singular() {
        let n = 4;
        let mut a = vec![C64::new(0.0, 0.0); 16];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] =
                    C64::new(1.0 / (1.0 + i as f64 + j as f64), 0.1 * (i as f64 - j as f64));
            }
            a[i * n + i] += C64::new(2.0, 0.0);
        }
        let x0: Vec<C64> = (0..n).map(|i| C64::new(i as f64, 1.0)).collect();
        let b: Vec<C64> = (0..n).map(|i| (0..n).map(|j| a[i * n + j] * x0[j]).sum()).collect();
        let lu = lu_factor(n, a.clone(), "test", 0.0, 0.0).expect("regular");
        let x = lu.solve(&b);
        for (u, v) in x.iter().zip(&x0) {
            assert!((u - v).norm() < 1e-12);
        }
        let mut s = a;
        for j in 0..n {
            s[3 * n + j] = s[2 * n + j] * 2.0;
        }
        assert!(matches!(lu_factor(n, s, "test", 0.0, 0.0), Err(TrackError::Singular { .. })));
    }
}
