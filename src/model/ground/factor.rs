//! The sparse direct solvers behind `GroundModel`, both with a symbolic analysis computed once
//! for the fixed pattern and a numeric factorisation per (ω, k_y), sequential inside (`Par::Seq`).
//!
//! * [`SparseSolver::Lu`]: faer's complex supernodal LU with partial pivoting. Its symbolic
//!   structure is the George–Ng bound from a COLAMD ordering of AᵀA, which for these 2D FE
//!   patterns fills heavily (9.6 GB peak RSS for two concurrent factorisations at 134k DOFs).
//! * [`SparseSolver::SymmetricLblt`] (default): Z is not symmetric (Z(k)ᵀ = Z(−k)), but with
//!   D = diag(1, i, 1) per node Z'' = D·Z·D⁻¹ is complex symmetric (the ik·K1 couplings become
//!   k·K1, real and symmetric), Z'' = B + iC with B, C real symmetric. The real symmetric
//!   indefinite system [[B, C], [C, −B]]·[x_r; −x_i] = [b_r; b_i] (for Z''x'' = Db) is then
//!   factorised by faer's supernodal Bunch–Kaufman LBLᵀ (pivoting within supernodes) with an
//!   AMD ordering of the symmetric pattern, whose fill is that of a Cholesky factor.

use super::assembly::Pattern;
use crate::model::C64;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, NumericLu, SymbolicLu};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Mat, Par, Side};

/// Which sparse direct solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SparseSolver {
    /// Complex LU with partial pivoting (COLAMD).
    Lu,
    /// Real symmetric indefinite LBLᵀ of the equivalent 2n system (AMD); the default.
    SymmetricLblt,
}

/// The symbolic analysis of one of the two solvers.
#[derive(Debug)]
pub(super) enum Symbolic {
    Lu { pattern: SymbolicSparseColMat<usize>, symbolic: SymbolicLu<usize> },
    Lblt { n: usize, pattern: SymbolicSparseColMat<usize>, symbolic: SymbolicCholesky<usize> },
}

/// D = diag(1, i, 1): the scale of DOF `i` (component i mod 3).
fn is_y(i: usize) -> bool {
    i % 3 == 1
}

impl Symbolic {
    pub fn new(p: &Pattern, kind: SparseSolver) -> Result<Symbolic, String> {
        match kind {
            SparseSolver::Lu => {
                let pattern = SymbolicSparseColMat::new_checked(
                    p.n,
                    p.n,
                    p.col_ptr.clone(),
                    None,
                    p.row_idx.clone(),
                );
                let symbolic = factorize_symbolic_lu(pattern.as_ref(), Default::default())
                    .map_err(|e| format!("{e:?}"))?;
                Ok(Symbolic::Lu { pattern, symbolic })
            }
            SparseSolver::SymmetricLblt => {
                let n = p.n;
                let mut col_ptr = Vec::with_capacity(2 * n + 1);
                let mut row_idx = Vec::with_capacity(4 * p.nnz());
                col_ptr.push(0);
                for j in 0..n {
                    let rows = &p.row_idx[p.col_ptr[j]..p.col_ptr[j + 1]];
                    for _ in 0..2 {
                        for &i in rows {
                            row_idx.push(2 * i);
                            row_idx.push(2 * i + 1);
                        }
                        col_ptr.push(row_idx.len());
                    }
                }
                let pattern =
                    SymbolicSparseColMat::new_checked(2 * n, 2 * n, col_ptr, None, row_idx);
                let params = CholeskySymbolicParams {
                    supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
                    ..Default::default()
                };
                let symbolic = factorize_symbolic_cholesky(
                    pattern.as_ref(),
                    Side::Lower,
                    SymmetricOrdering::Amd,
                    params,
                )
                .map_err(|e| format!("{e:?}"))?;
                Ok(Symbolic::Lblt { n, pattern, symbolic })
            }
        }
    }

    /// Solves Z·X = B in place (`rhs` n × k) for the values `vals` of Z in pattern order.
    pub fn solve(&self, p: &Pattern, vals: &[C64], rhs: &mut Mat<C64>) -> Result<(), String> {
        match self {
            Symbolic::Lu { pattern, symbolic } => {
                let a = SparseColMatRef::<usize, C64>::new(pattern.as_ref(), vals);
                let mut numeric = NumericLu::<usize, C64>::new();
                let req =
                    symbolic.factorize_numeric_lu_scratch::<C64>(Par::Seq, Default::default());
                let mut buf = MemBuffer::try_new(req).map_err(|e| format!("scratch: {e:?}"))?;
                let lu = symbolic
                    .factorize_numeric_lu(
                        &mut numeric,
                        a,
                        Par::Seq,
                        MemStack::new(&mut buf),
                        Default::default(),
                    )
                    .map_err(|e| format!("{e:?}"))?;
                let req = symbolic.solve_in_place_scratch::<C64>(rhs.ncols(), Par::Seq);
                let mut buf = MemBuffer::try_new(req).map_err(|e| format!("scratch: {e:?}"))?;
                lu.solve_in_place_with_conj(
                    Conj::No,
                    rhs.as_mut(),
                    Par::Seq,
                    MemStack::new(&mut buf),
                );
                Ok(())
            }
            Symbolic::Lblt { n, pattern, symbolic } => {
                let n = *n;
                let i = C64::new(0.0, 1.0);
                // Real values of [[B, C], [C, −B]] for Z'' = D Z D⁻¹.
                let mut rv = Vec::with_capacity(4 * vals.len());
                for j in 0..n {
                    let (a, b) = (p.col_ptr[j], p.col_ptr[j + 1]);
                    let scaled = |k: usize| {
                        let r = p.row_idx[k];
                        match (is_y(r), is_y(j)) {
                            (true, false) => vals[k] * i,
                            (false, true) => vals[k] * (-i),
                            _ => vals[k],
                        }
                    };
                    for k in a..b {
                        let z = scaled(k);
                        rv.push(z.re);
                        rv.push(z.im);
                    }
                    for k in a..b {
                        let z = scaled(k);
                        rv.push(z.im);
                        rv.push(-z.re);
                    }
                }
                let a = SparseColMatRef::<usize, f64>::new(pattern.as_ref(), &rv);
                let mut l_values = vec![0.0f64; symbolic.len_val()];
                let mut subdiag = vec![0.0f64; 2 * n];
                let (mut pf, mut pi) = (vec![0usize; 2 * n], vec![0usize; 2 * n]);
                let req = symbolic
                    .factorize_numeric_intranode_lblt_scratch::<f64>(Par::Seq, Default::default());
                let mut buf = MemBuffer::try_new(req).map_err(|e| format!("scratch: {e:?}"))?;
                let k = rhs.ncols();
                let lblt = symbolic.factorize_numeric_intranode_lblt(
                    &mut l_values,
                    &mut subdiag,
                    &mut pf,
                    &mut pi,
                    a,
                    Side::Lower,
                    Par::Seq,
                    MemStack::new(&mut buf),
                    Default::default(),
                );
                let mut x = Mat::<f64>::zeros(2 * n, k);
                for c in 0..k {
                    for r in 0..n {
                        let b = if is_y(r) { rhs[(r, c)] * i } else { rhs[(r, c)] };
                        x[(2 * r, c)] = b.re;
                        x[(2 * r + 1, c)] = b.im;
                    }
                }
                let req = symbolic.solve_in_place_scratch::<f64>(k, Par::Seq);
                let mut buf = MemBuffer::try_new(req).map_err(|e| format!("scratch: {e:?}"))?;
                lblt.solve_in_place_with_conj(
                    Conj::No,
                    x.as_mut(),
                    Par::Seq,
                    MemStack::new(&mut buf),
                );
                for c in 0..k {
                    for r in 0..n {
                        let z = C64::new(x[(2 * r, c)], -x[(2 * r + 1, c)]);
                        rhs[(r, c)] = if is_y(r) { z * (-i) } else { z };
                    }
                }
                Ok(())
            }
        }
    }
}
