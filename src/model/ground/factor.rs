//! The sparse direct solvers behind `GroundModel`, all with a symbolic analysis computed once
//! for the fixed pattern and a numeric factorisation per (ω, k_y), sequential inside (`Par::Seq`).
//!
//! * [`SparseSolver::ComplexLdlt`] (default): Z is not symmetric (Z(k)ᵀ = Z(−k)), but with
//!   D = diag(1, i, 1) per node Z'' = D·Z·D⁻¹ is complex symmetric (the ik·K1 couplings become
//!   k·K1, real and symmetric). `ldlt` factorises Z'' = LDLᵀ directly, complex and without
//!   pivoting, on faer's AMD/supernodal symbolic analysis, and checks every solve's backward
//!   error (refining it if needed). 2.4× faster per pair than the LBLᵀ below on one core, and
//!   half its memory.
//! * [`SparseSolver::SymmetricLblt`]: the same Z'' = B + iC as the real symmetric indefinite
//!   system [[B, C], [C, −B]]·[x_r; −x_i] = [b_r; b_i], factorised by faer's supernodal
//!   Bunch–Kaufman LBLᵀ (pivoting within supernodes) with an AMD ordering: twice the flops and
//!   memory of the complex factor, kept as an independent check with pivoting.
//! * [`SparseSolver::Lu`]: faer's complex supernodal LU with partial pivoting. Its symbolic
//!   structure is the George–Ng bound from a COLAMD ordering of AᵀA, which for these 2D FE
//!   patterns fills heavily (9.6 GB peak RSS for two concurrent factorisations at 134k DOFs).

use super::assembly::Pattern;
use super::ldlt::{d_div, d_mul, entry_scale, scaled, supernodal_amd_symbolic, CsLdlt};
use super::solver_error::SolverError;
use crate::model::C64;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::SymbolicCholesky;
use faer::sparse::linalg::lu::{factorize_symbolic_lu, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, Mat, Par, Side};

/// Which sparse direct solver to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SparseSolver {
    /// Complex LU with partial pivoting (COLAMD).
    Lu,
    /// Real symmetric indefinite LBLᵀ of the equivalent 2n system (AMD).
    SymmetricLblt,
    /// Complex-symmetric supernodal LDLᵀ of Z'' without pivoting (AMD; `ldlt`), checked by
    /// its backward error and refined; the default.
    ComplexLdlt,
}

/// The symbolic analysis of one of the two solvers.
#[derive(Debug)]
pub(super) enum Symbolic {
    Lu { pattern: SymbolicSparseColMat<usize>, symbolic: SymbolicLu<usize> },
    Lblt { n: usize, pattern: SymbolicSparseColMat<usize>, symbolic: SymbolicCholesky<usize> },
    Cs(CsLdlt),
}

impl Symbolic {
    pub fn new(p: &Pattern, kind: SparseSolver) -> Result<Symbolic, SolverError> {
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
                    .map_err(|e| SolverError::Faer(format!("{e:?}")))?;
                Ok(Symbolic::Lu { pattern, symbolic })
            }
            SparseSolver::ComplexLdlt => {
                Ok(Symbolic::Cs(CsLdlt::new(p.n, &p.col_ptr, &p.row_idx)?))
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
                let symbolic = supernodal_amd_symbolic(pattern.as_ref())?;
                Ok(Symbolic::Lblt { n, pattern, symbolic })
            }
        }
    }

    /// Bytes of one numeric factor: complex entries of L for the LDLᵀ, real entries of the
    /// 2n factor for the LBLᵀ; `None` for the LU.
    pub fn factor_bytes(&self) -> Option<usize> {
        match self {
            Symbolic::Cs(f) => Some(16 * f.len_val()),
            Symbolic::Lblt { symbolic, .. } => Some(8 * symbolic.len_val()),
            Symbolic::Lu { .. } => None,
        }
    }

    /// Solves Z·X = B in place (`rhs` n × k) for the values `vals` of Z in pattern order.
    pub fn solve(&self, p: &Pattern, vals: &[C64], rhs: &mut Mat<C64>) -> Result<(), SolverError> {
        match self {
            Symbolic::Cs(f) => f.solve(&p.col_ptr, &p.row_idx, vals, rhs).map(|_| ()),
            Symbolic::Lu { pattern, symbolic } => {
                let a = SparseColMatRef::<usize, C64>::new(pattern.as_ref(), vals);
                let mut numeric = NumericLu::<usize, C64>::new();
                let req =
                    symbolic.factorize_numeric_lu_scratch::<C64>(Par::Seq, Default::default());
                let mut buf =
                    MemBuffer::try_new(req).map_err(|e| SolverError::Scratch(format!("{e:?}")))?;
                let lu = symbolic
                    .factorize_numeric_lu(
                        &mut numeric,
                        a,
                        Par::Seq,
                        MemStack::new(&mut buf),
                        Default::default(),
                    )
                    .map_err(|e| SolverError::Faer(format!("{e:?}")))?;
                let req = symbolic.solve_in_place_scratch::<C64>(rhs.ncols(), Par::Seq);
                let mut buf =
                    MemBuffer::try_new(req).map_err(|e| SolverError::Scratch(format!("{e:?}")))?;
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
                // Real values of [[B, C], [C, −B]] for Z'' = D Z D⁻¹.
                let mut rv = Vec::with_capacity(4 * vals.len());
                for j in 0..n {
                    let (a, b) = (p.col_ptr[j], p.col_ptr[j + 1]);
                    let scaled = |k: usize| scaled(vals[k], entry_scale(p.row_idx[k], j));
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
                let mut buf =
                    MemBuffer::try_new(req).map_err(|e| SolverError::Scratch(format!("{e:?}")))?;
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
                        let b = d_mul(r, rhs[(r, c)]);
                        x[(2 * r, c)] = b.re;
                        x[(2 * r + 1, c)] = b.im;
                    }
                }
                let req = symbolic.solve_in_place_scratch::<f64>(k, Par::Seq);
                let mut buf =
                    MemBuffer::try_new(req).map_err(|e| SolverError::Scratch(format!("{e:?}")))?;
                lblt.solve_in_place_with_conj(
                    Conj::No,
                    x.as_mut(),
                    Par::Seq,
                    MemStack::new(&mut buf),
                );
                for c in 0..k {
                    for r in 0..n {
                        let z = C64::new(x[(2 * r, c)], -x[(2 * r + 1, c)]);
                        rhs[(r, c)] = d_div(r, z);
                    }
                }
                Ok(())
            }
        }
    }
}
