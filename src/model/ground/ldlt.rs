//! A complex-symmetric (Zᵀ = Z, not Hermitian) supernodal LDLᵀ factorisation without
//! pivoting, for the scaled 2.5D operator Z'' = D·Z·D⁻¹ (see `factor`), and its solves.
//!
//! faer's sparse Cholesky family is Hermitian only, so the older default factorises the real
//! 2n-dimensional equivalent [[B, C], [C, −B]] with Bunch–Kaufman pivoting: twice the flops
//! and twice the memory of an n-dimensional complex factor. This module reuses faer's
//! symbolic analysis (AMD ordering, supernodes, the row pattern of L) of the n-dimensional
//! pattern and does its own numeric work: a left-looking supernodal LDLᵀ (the CHOLMOD
//! scheme: each supernode gathers the updates of the descendants linked to it, dense GEMMs
//! through faer, then a blocked dense LDLᵀ of its own columns), and the forward/backward
//! solves. No pivoting: a zero or non-finite pivot is an error. Every solve is checked by its
//! normwise backward error ‖b − Zx‖∞ / (‖Z‖∞‖x‖∞ + ‖b‖∞) and refined iteratively when it is
//! above [`REFINE_ABOVE`]; a solve that stays above [`MAX_BACKWARD_ERROR`] is an error, so an
//! unstable elimination cannot pass silently.
//!
//! The numeric buffers (L, update and gather scratch, about 16 B per stored entry of L) are
//! kept in a small pool and reused by the next pair: allocating them per pair cost more
//! system time in page faults than the factorisation's own memory traffic.

use super::solver_error::SolverError;
use crate::model::C64;
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::linalg::triangular_solve::{
    solve_unit_lower_triangular_in_place, solve_unit_upper_triangular_in_place,
};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMatRef;
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};
use std::sync::Mutex;

/// Backward error above which a solve is refined (one more pair of triangular solves).
pub const REFINE_ABOVE: f64 = 1e-12;
/// Backward error a solve must reach after at most [`MAX_REFINEMENTS`] refinements.
pub const MAX_BACKWARD_ERROR: f64 = 1e-9;
/// Refinement steps at most.
pub const MAX_REFINEMENTS: usize = 3;

/// Columns per block of the dense LDLᵀ of a supernode (panel width of its trailing GEMMs).
const BLOCK: usize = 48;
const NONE: usize = usize::MAX;

/// A value's place in L and its D-scaling (an [`entry_scale`] code).
#[derive(Debug, Clone, Copy)]
struct Scatter {
    src: usize,
    dest: usize,
    scale: u8,
}

/// The symbolic factorisation and the recipes that map Z's values into L.
#[derive(Debug)]
pub struct CsLdlt {
    n: usize,
    /// Permuted index → original index.
    fwd: Vec<usize>,
    /// Supernode s owns permuted columns begin[s]..begin[s+1].
    begin: Vec<usize>,
    /// Row pattern (below the diagonal block) of supernode s: rows[row_ptr[s]..row_ptr[s+1]].
    row_ptr: Vec<usize>,
    rows: Vec<usize>,
    /// Offset of supernode s's dense (nrows × ncols, column-major) block in L.
    val_ptr: Vec<usize>,
    /// The supernode of each permuted column.
    sn_of: Vec<usize>,
    /// Z's values into L, sorted by destination; supernode s's are
    /// scatter[scatter_ptr[s]..scatter_ptr[s+1]].
    scatter: Vec<Scatter>,
    scatter_ptr: Vec<usize>,
    /// Largest supernode pattern (gather buffer rows), and the update and panel buffer
    /// sizes: max |pattern|² and max(ncols·|pattern|, BLOCK·nrows) over the supernodes.
    max_pattern: usize,
    w_len: usize,
    tmp_len: usize,
    pool: Mutex<Vec<Workspace>>,
}

/// Per-factorisation buffers, reused across pairs.
#[derive(Debug, Default)]
struct Workspace {
    l: Vec<C64>,
    w: Vec<C64>,
    tmp: Vec<C64>,
    g2l: Vec<usize>,
    rloc: Vec<usize>,
}

/// D = diag(1, i, 1) per node: is DOF `i` a y component (scaled by i).
pub(super) fn is_y(i: usize) -> bool {
    i % 3 == 1
}

/// How Z[i, j] becomes Z''[i, j] = D_ii·Z[i, j]/D_jj, as a code for [`scaled`]: 0 (×1),
/// 1 (×i: i is a y DOF, j not), 2 (×(−i): j is a y DOF, i not).
pub(super) fn entry_scale(i: usize, j: usize) -> u8 {
    match (is_y(i), is_y(j)) {
        (true, false) => 1,
        (false, true) => 2,
        _ => 0,
    }
}

/// `v` scaled by the code of [`entry_scale`].
pub(super) fn scaled(v: C64, code: u8) -> C64 {
    match code {
        1 => C64::new(-v.im, v.re),
        2 => C64::new(v.im, -v.re),
        _ => v,
    }
}

/// (D·b)_i for DOF `i`: a right-hand side entry into the scaled system.
pub(super) fn d_mul(i: usize, b: C64) -> C64 {
    scaled(b, if is_y(i) { 1 } else { 0 })
}

/// (D⁻¹·z)_i for DOF `i`: a solution entry of the scaled system back to Z's.
pub(super) fn d_div(i: usize, z: C64) -> C64 {
    scaled(z, if is_y(i) { 2 } else { 0 })
}

/// faer's symbolic Cholesky analysis of the lower triangle of `pattern`, AMD-ordered and
/// forced supernodal: the structure both symmetric factorisations work on.
pub(super) fn supernodal_amd_symbolic(
    pattern: SymbolicSparseColMatRef<'_, usize>,
) -> Result<SymbolicCholesky<usize>, SolverError> {
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SUPERNODAL,
        ..Default::default()
    };
    factorize_symbolic_cholesky(pattern, Side::Lower, SymmetricOrdering::Amd, params)
        .map_err(|e| SolverError::Faer(format!("{e:?}")))
}

impl CsLdlt {
    /// The symbolic analysis of the (structurally symmetric) CSC pattern `col_ptr`/`row_idx`
    /// of dimension `n`.
    pub fn new(n: usize, col_ptr: &[usize], row_idx: &[usize]) -> Result<CsLdlt, SolverError> {
        let symbolic = supernodal_amd_symbolic(SymbolicSparseColMatRef::new_checked(
            n, n, col_ptr, None, row_idx,
        ))?;
        let (fwd, inv): (Vec<usize>, Vec<usize>) = match symbolic.perm() {
            Some(p) => {
                let (f, i) = p.arrays();
                (f.to_vec(), i.to_vec())
            }
            None => ((0..n).collect(), (0..n).collect()),
        };
        let SymbolicCholeskyRaw::Supernodal(sn) = symbolic.raw() else {
            return Err(SolverError::Simplicial);
        };
        let ns = sn.n_supernodes();
        let begin: Vec<usize> =
            (0..=ns).map(|s| if s < ns { sn.supernode_begin()[s] } else { n }).collect();
        let mut row_ptr = Vec::with_capacity(ns + 1);
        let mut rows = Vec::new();
        let mut val_ptr = Vec::with_capacity(ns + 1);
        let mut sn_of = vec![0usize; n];
        let (mut max_pattern, mut w_len, mut tmp_len) = (0usize, 0usize, 0usize);
        row_ptr.push(0);
        val_ptr.push(0);
        for s in 0..ns {
            let p = sn.supernode(s).pattern();
            rows.extend_from_slice(p);
            row_ptr.push(rows.len());
            let nc = begin[s + 1] - begin[s];
            let nr = nc + p.len();
            val_ptr.push(val_ptr[s] + nr * nc);
            sn_of[begin[s]..begin[s + 1]].fill(s);
            max_pattern = max_pattern.max(p.len());
            w_len = w_len.max(p.len() * p.len());
            tmp_len = tmp_len.max(nc * p.len()).max(BLOCK * nr);
        }
        // Where each stored value of Z lands: permuted (ip, jp) with ip ≥ jp.
        let mut scatter = Vec::with_capacity(col_ptr[n] / 2 + n);
        let mut g2l = vec![NONE; n];
        // Group by permuted column's supernode: build the local row map per supernode once.
        let mut by_col: Vec<Vec<(usize, usize, u8)>> = vec![Vec::new(); n];
        for j in 0..n {
            let jp = inv[j];
            for (k, &i) in row_idx.iter().enumerate().take(col_ptr[j + 1]).skip(col_ptr[j]) {
                let ip = inv[i];
                if ip >= jp {
                    by_col[jp].push((ip, k, entry_scale(i, j)));
                }
            }
        }
        for s in 0..ns {
            let (b, e) = (begin[s], begin[s + 1]);
            let nc = e - b;
            let nr = nc + row_ptr[s + 1] - row_ptr[s];
            for (q, &r) in rows[row_ptr[s]..row_ptr[s + 1]].iter().enumerate() {
                g2l[r] = nc + q;
            }
            for (jp, entries) in by_col.iter().enumerate().take(e).skip(b) {
                for &(ip, src, scale) in entries {
                    let local = if ip < e { ip - b } else { g2l[ip] };
                    if local == NONE || local >= nr {
                        return Err(SolverError::OutsidePattern { row: ip, col: jp, supernode: s });
                    }
                    scatter.push(Scatter { src, dest: val_ptr[s] + (jp - b) * nr + local, scale });
                }
            }
            for &r in &rows[row_ptr[s]..row_ptr[s + 1]] {
                g2l[r] = NONE;
            }
        }
        scatter.sort_unstable_by_key(|s| s.dest);
        let scatter_ptr: Vec<usize> =
            val_ptr.iter().map(|&v| scatter.partition_point(|sc| sc.dest < v)).collect();
        Ok(CsLdlt {
            n,
            fwd,
            begin,
            row_ptr,
            rows,
            val_ptr,
            sn_of,
            scatter,
            scatter_ptr,
            max_pattern,
            w_len,
            tmp_len,
            pool: Mutex::new(Vec::new()),
        })
    }

    /// Stored entries of L (complex).
    pub fn len_val(&self) -> usize {
        self.val_ptr[self.val_ptr.len() - 1]
    }

    /// Number of supernodes.
    pub fn n_supernodes(&self) -> usize {
        self.begin.len() - 1
    }

    /// Columns of the widest supernode.
    #[cfg(test)]
    pub fn max_supernode_cols(&self) -> usize {
        self.begin.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0)
    }

    fn take_workspace(&self) -> Workspace {
        let mut ws = match self.pool.lock() {
            Ok(mut p) => p.pop().unwrap_or_default(),
            Err(_) => Workspace::default(),
        };
        ws.l.resize(self.len_val(), C64::new(0.0, 0.0));
        ws.w.resize(self.w_len, C64::new(0.0, 0.0));
        ws.tmp.resize(self.tmp_len, C64::new(0.0, 0.0));
        ws.g2l.resize(self.n, NONE);
        ws.rloc.resize(self.max_pattern.max(1), 0);
        ws
    }

    fn give_workspace(&self, ws: Workspace) {
        if let Ok(mut p) = self.pool.lock() {
            p.push(ws);
        }
    }

    /// Solves Z·X = B in place (`rhs` n × k) for the values `vals` of Z in the pattern's
    /// order (both triangles stored; Z'' = DZD⁻¹ symmetric).
    pub fn solve(
        &self,
        col_ptr: &[usize],
        row_idx: &[usize],
        vals: &[C64],
        rhs: &mut Mat<C64>,
    ) -> Result<SolveInfo, SolverError> {
        if vals.len() != col_ptr[self.n] || rhs.nrows() != self.n {
            return Err(SolverError::Dimensions {
                values: vals.len(),
                stored: col_ptr[self.n],
                rhs_rows: rhs.nrows(),
                n: self.n,
            });
        }
        let mut ws = self.take_workspace();
        let result = self.factor(vals, &mut ws).and_then(|()| {
            let b = rhs.clone();
            self.apply(&ws, rhs);
            let z_norm = inf_norm(self.n, col_ptr, row_idx, vals);
            let mut info = SolveInfo { backward_error: 0.0, refinements: 0 };
            loop {
                let (err, resid) = backward_error(z_norm, col_ptr, row_idx, vals, rhs, &b);
                info.backward_error = err;
                if err <= REFINE_ABOVE || info.refinements == MAX_REFINEMENTS {
                    break;
                }
                let mut dx = resid;
                self.apply(&ws, &mut dx);
                *rhs += &dx;
                info.refinements += 1;
            }
            if info.backward_error > MAX_BACKWARD_ERROR || !info.backward_error.is_finite() {
                return Err(SolverError::Unstable {
                    backward_error: info.backward_error,
                    refinements: info.refinements,
                    limit: MAX_BACKWARD_ERROR,
                });
            }
            Ok(info)
        });
        self.give_workspace(ws);
        result
    }

    /// The numeric factorisation into `ws.l`.
    fn factor(&self, vals: &[C64], ws: &mut Workspace) -> Result<(), SolverError> {
        let l = &mut ws.l;
        let ns = self.n_supernodes();
        let mut head = vec![NONE; ns];
        let mut next = vec![NONE; ns];
        let mut ptr = vec![0usize; ns];
        for s in 0..ns {
            let (sb, se) = (self.begin[s], self.begin[s + 1]);
            let s_nc = se - sb;
            let s_pat = &self.rows[self.row_ptr[s]..self.row_ptr[s + 1]];
            let s_nr = s_nc + s_pat.len();
            for (q, &r) in s_pat.iter().enumerate() {
                ws.g2l[r] = s_nc + q;
            }
            let (done, rest) = l.split_at_mut(self.val_ptr[s]);
            let ls = &mut rest[..s_nr * s_nc];
            ls.fill(C64::new(0.0, 0.0));
            let base = self.val_ptr[s];
            for sc in &self.scatter[self.scatter_ptr[s]..self.scatter_ptr[s + 1]] {
                ls[sc.dest - base] += scaled(vals[sc.src], sc.scale);
            }
            let mut d = head[s];
            head[s] = NONE;
            while d != NONE {
                let dn = next[d];
                let d_nc = self.begin[d + 1] - self.begin[d];
                let d_pat = &self.rows[self.row_ptr[d]..self.row_ptr[d + 1]];
                let d_nr = d_nc + d_pat.len();
                let p0 = ptr[d];
                let p1 = p0 + d_pat[p0..].partition_point(|&r| r < se);
                let (mid, bot) = (p1 - p0, d_pat.len() - p0);
                let ld = MatRef::from_column_major_slice(
                    &done[self.val_ptr[d]..self.val_ptr[d] + d_nr * d_nc],
                    d_nr,
                    d_nc,
                );
                // tmp = diag(D_d) · L_mid ᵀ (d_nc × mid); W = L_bot · tmp (bot × mid).
                let mut tmp =
                    MatMut::from_column_major_slice_mut(&mut ws.tmp[..d_nc * mid], d_nc, mid);
                for j in 0..mid {
                    for c in 0..d_nc {
                        tmp[(c, j)] = ld[(d_nc + p0 + j, c)] * ld[(c, c)];
                    }
                }
                let mut w = MatMut::from_column_major_slice_mut(&mut ws.w[..bot * mid], bot, mid);
                matmul(
                    w.as_mut(),
                    Accum::Replace,
                    ld.subrows(d_nc + p0, bot),
                    tmp.as_ref(),
                    C64::new(1.0, 0.0),
                    Par::Seq,
                );
                for (i, &r) in d_pat[p0..].iter().enumerate() {
                    ws.rloc[i] = if r < se { r - sb } else { ws.g2l[r] };
                }
                for j in 0..mid {
                    let cl = d_pat[p0 + j] - sb;
                    let col = &mut ls[cl * s_nr..(cl + 1) * s_nr];
                    let wc = &ws.w[j * bot + j..(j + 1) * bot];
                    for (&r, &v) in ws.rloc[j..bot].iter().zip(wc) {
                        col[r] -= v;
                    }
                }
                ptr[d] = p1;
                if p1 < d_pat.len() {
                    let t = self.sn_of[d_pat[p1]];
                    next[d] = head[t];
                    head[t] = d;
                }
                d = dn;
            }
            dense_ldlt(MatMut::from_column_major_slice_mut(ls, s_nr, s_nc), &mut ws.tmp, sb)?;
            if !s_pat.is_empty() {
                let t = self.sn_of[s_pat[0]];
                next[s] = head[t];
                head[t] = s;
            }
        }
        Ok(())
    }

    /// x ← Z⁻¹x with the factor in `ws` (x in original order).
    fn apply(&self, ws: &Workspace, x: &mut Mat<C64>) {
        let (n, k) = (self.n, x.ncols());
        let mut xp = Mat::<C64>::zeros(n, k);
        for c in 0..k {
            for (ip, &i) in self.fwd.iter().enumerate() {
                xp[(ip, c)] = d_mul(i, x[(i, c)]);
            }
        }
        let ns = self.n_supernodes();
        let mut gather = Mat::<C64>::zeros(self.max_pattern, k);
        let block = |s: usize| {
            let nc = self.begin[s + 1] - self.begin[s];
            let nr = nc + self.row_ptr[s + 1] - self.row_ptr[s];
            MatRef::from_column_major_slice(
                &ws.l[self.val_ptr[s]..self.val_ptr[s] + nr * nc],
                nr,
                nc,
            )
        };
        for s in 0..ns {
            let (sb, se) = (self.begin[s], self.begin[s + 1]);
            let nc = se - sb;
            let pat = &self.rows[self.row_ptr[s]..self.row_ptr[s + 1]];
            let ls = block(s);
            solve_unit_lower_triangular_in_place(
                ls.subrows(0, nc),
                xp.as_mut().subrows_mut(sb, nc),
                Par::Seq,
            );
            if !pat.is_empty() {
                let mut g = gather.as_mut().subrows_mut(0, pat.len());
                matmul(
                    g.as_mut(),
                    Accum::Replace,
                    ls.subrows(nc, pat.len()),
                    xp.as_ref().subrows(sb, nc),
                    C64::new(1.0, 0.0),
                    Par::Seq,
                );
                for c in 0..k {
                    for (q, &r) in pat.iter().enumerate() {
                        xp[(r, c)] -= g[(q, c)];
                    }
                }
            }
        }
        for s in 0..ns {
            let ls = block(s);
            for j in 0..self.begin[s + 1] - self.begin[s] {
                let d = ls[(j, j)];
                for c in 0..k {
                    xp[(self.begin[s] + j, c)] /= d;
                }
            }
        }
        for s in (0..ns).rev() {
            let (sb, se) = (self.begin[s], self.begin[s + 1]);
            let nc = se - sb;
            let pat = &self.rows[self.row_ptr[s]..self.row_ptr[s + 1]];
            let ls = block(s);
            if !pat.is_empty() {
                let mut g = gather.as_mut().subrows_mut(0, pat.len());
                for c in 0..k {
                    for (q, &r) in pat.iter().enumerate() {
                        g[(q, c)] = xp[(r, c)];
                    }
                }
                matmul(
                    xp.as_mut().subrows_mut(sb, nc),
                    Accum::Add,
                    ls.subrows(nc, pat.len()).transpose(),
                    g.as_ref(),
                    C64::new(-1.0, 0.0),
                    Par::Seq,
                );
            }
            solve_unit_upper_triangular_in_place(
                ls.subrows(0, nc).transpose(),
                xp.as_mut().subrows_mut(sb, nc),
                Par::Seq,
            );
        }
        for c in 0..k {
            for (ip, &i) in self.fwd.iter().enumerate() {
                x[(i, c)] = d_div(i, xp[(ip, c)]);
            }
        }
    }
}

/// What a solve reached.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveInfo {
    /// Largest normwise backward error over the right-hand sides.
    pub backward_error: f64,
    /// Iterative-refinement steps taken.
    pub refinements: usize,
}

/// In-place LDLᵀ (no conjugation, no pivoting) of the tall block `a` (nr × nc, nr ≥ nc):
/// the lower triangle of the top nc × nc holds the diagonal block, the rows below it the
/// off-diagonal block. On exit: D on the diagonal, unit L strictly below it (in all rows).
/// Blocked: per panel of [`BLOCK`] columns an unblocked LDLᵀ of its diagonal block, a
/// triangular solve (faer) for the rows below, and GEMM updates of the columns to its right.
/// `scratch` needs nr × BLOCK entries. `col0` is the global column of column 0 (errors).
fn dense_ldlt(mut a: MatMut<'_, C64>, scratch: &mut [C64], col0: usize) -> Result<(), SolverError> {
    let (nr, nc) = (a.nrows(), a.ncols());
    let one = C64::new(1.0, 0.0);
    let mut k0 = 0;
    while k0 < nc {
        let k1 = (k0 + BLOCK).min(nc);
        let nb = k1 - k0;
        // Unblocked LDLᵀ of the diagonal block a[k0..k1, k0..k1] (lower triangle).
        for j in k0..k1 {
            let d = a[(j, j)];
            if !(d.norm() > 0.0 && d.re.is_finite() && d.im.is_finite()) {
                return Err(SolverError::Pivot { column: col0 + j });
            }
            let inv_d = one / d;
            for jj in j + 1..k1 {
                let f = a[(jj, j)] * inv_d;
                for i in jj..k1 {
                    let v = a[(i, j)];
                    a[(i, jj)] -= v * f;
                }
            }
            for i in j + 1..k1 {
                a[(i, j)] *= inv_d;
            }
        }
        let below = nr - k1;
        if below == 0 {
            break;
        }
        // Rows below: X = A21 · L11⁻ᵀ (= L21 · D1), kept in `w`; then L21 = X · D1⁻¹.
        let (top, mut rest) = a.as_mut().split_at_row_mut(k1);
        let l11 = top.as_ref().get(k0..k1, k0..k1);
        solve_unit_lower_triangular_in_place(
            l11,
            rest.as_mut().get_mut(.., k0..k1).transpose_mut(),
            Par::Seq,
        );
        let mut w = MatMut::from_column_major_slice_mut(&mut scratch[..below * nb], below, nb);
        for c in 0..nb {
            let inv_d = one / l11[(c, c)];
            for i in 0..below {
                let x = rest[(i, k0 + c)];
                w[(i, c)] = x;
                rest[(i, k0 + c)] = x * inv_d;
            }
        }
        if k1 < nc {
            // Trailing update of columns k1..nc: A[k1.., k1..nc] -= L21 · (L21_top · D1)ᵀ.
            let m = nc - k1;
            let (left, mut right) = rest.split_at_col_mut(k1);
            let l21 = left.as_ref().get(.., k0..k1);
            let w_top = w.as_ref().subrows(0, m);
            triangular::matmul(
                right.as_mut().get_mut(0..m, 0..m),
                BlockStructure::TriangularLower,
                Accum::Add,
                l21.subrows(0, m),
                BlockStructure::Rectangular,
                w_top.transpose(),
                BlockStructure::Rectangular,
                -one,
                Par::Seq,
            );
            if below > m {
                matmul(
                    right.as_mut().get_mut(m.., 0..m),
                    Accum::Add,
                    l21.subrows(m, below - m),
                    w_top.transpose(),
                    -one,
                    Par::Seq,
                );
            }
        }
        k0 = k1;
    }
    Ok(())
}

/// ‖Z‖∞ with |re| + |im| per entry (within √2 of the modulus, and no hypot).
fn inf_norm(n: usize, col_ptr: &[usize], row_idx: &[usize], vals: &[C64]) -> f64 {
    let mut row_sum = vec![0.0f64; n];
    for j in 0..n {
        for k in col_ptr[j]..col_ptr[j + 1] {
            row_sum[row_idx[k]] += vals[k].re.abs() + vals[k].im.abs();
        }
    }
    row_sum.iter().copied().fold(0.0f64, f64::max)
}

/// Largest normwise backward error over the columns of X for Z·X = B (‖Z‖∞ = `z_norm`),
/// and the residual.
fn backward_error(
    z_norm: f64,
    col_ptr: &[usize],
    row_idx: &[usize],
    vals: &[C64],
    x: &Mat<C64>,
    b: &Mat<C64>,
) -> (f64, Mat<C64>) {
    let n = x.nrows();
    let mut r = b.clone();
    for c in 0..x.ncols() {
        let xc = x.col(c);
        let mut rc = r.col_mut(c);
        for j in 0..n {
            let xj = xc[j];
            for k in col_ptr[j]..col_ptr[j + 1] {
                rc[row_idx[k]] -= vals[k] * xj;
            }
        }
    }
    let mut worst = 0.0f64;
    for c in 0..x.ncols() {
        let inf = |m: &Mat<C64>| (0..n).map(|i| m[(i, c)].norm()).fold(0.0f64, f64::max);
        let denom = z_norm * inf(x) + inf(b);
        let e = if denom > 0.0 { inf(&r) / denom } else { 0.0 };
        worst = worst.max(if e.is_nan() { f64::INFINITY } else { e });
    }
    (worst, r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::prelude::Solve;

    /// A complex-symmetric (after D-scaling) random sparse matrix whose widest supernode
    /// spans several dense blocks: compare the LDLᵀ solve with a dense LU.
    #[test]
    fn matches_dense_solve() {
        let nodes = 160usize;
        let n = 3 * nodes;
        // Pattern: node blocks of a path graph with skip links (structurally symmetric).
        let mut adj: Vec<Vec<usize>> = vec![Vec::new(); nodes];
        for a in 0..nodes {
            for b in [a, (a + 1) % nodes, (a + 7) % nodes, (a + 45) % nodes] {
                adj[a].push(b);
                adj[b].push(a);
            }
        }
        let mut z = Mat::<C64>::zeros(n, n);
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let i_unit = C64::new(0.0, 1.0);
        for (a, links) in adj.iter().enumerate() {
            for &b in links {
                for ca in 0..3 {
                    for cb in 0..3 {
                        let (i, j) = (3 * a + ca, 3 * b + cb);
                        if i > j || z[(i, j)] != C64::new(0.0, 0.0) {
                            continue;
                        }
                        // A symmetric Z'' entry, then un-scaled to Z = D⁻¹ Z'' D.
                        let mut v = C64::new(rnd(), 0.2 * rnd());
                        if i == j {
                            v += C64::new(4.0, 0.5);
                        }
                        let (di, dj) = (
                            if is_y(i) { i_unit } else { C64::new(1.0, 0.0) },
                            if is_y(j) { i_unit } else { C64::new(1.0, 0.0) },
                        );
                        z[(i, j)] = v / di * dj;
                        z[(j, i)] = v / dj * di;
                    }
                }
            }
        }
        let mut col_ptr = vec![0usize];
        let mut row_idx = Vec::new();
        let mut vals = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let node_link = adj[i / 3].contains(&(j / 3));
                if node_link {
                    row_idx.push(i);
                    vals.push(z[(i, j)]);
                }
            }
            col_ptr.push(row_idx.len());
        }
        let f = CsLdlt::new(n, &col_ptr, &row_idx).expect("symbolic");
        assert!(f.max_supernode_cols() > BLOCK, "the blocked path must run");
        let mut b = Mat::<C64>::zeros(n, 2);
        for i in 0..n {
            b[(i, 0)] = C64::new(rnd(), rnd());
            b[(i, 1)] = C64::new(rnd(), 0.0);
        }
        let mut x = b.clone();
        let info = f.solve(&col_ptr, &row_idx, &vals, &mut x).expect("solve");
        assert!(info.backward_error < 1e-14, "{info:?}");
        let x_ref = z.partial_piv_lu().solve(&b);
        let err = (&x - &x_ref).norm_l2() / x_ref.norm_l2();
        assert!(err < 1e-12, "relative error {err:e}");
    }

    /// A zero pivot (no pivoting is done) is an error naming the column, not a silent
    /// garbage solution: [[0, 1], [1, 0]] per x–z pair (y decoupled and regular).
    #[test]
    fn zero_pivot_is_an_error() {
        let n = 3;
        let col_ptr = vec![0, 2, 3, 5];
        let row_idx = vec![0, 2, 1, 0, 2];
        let one = C64::new(1.0, 0.0);
        let vals = vec![C64::new(0.0, 0.0), one, one, one, C64::new(0.0, 0.0)];
        let f = CsLdlt::new(n, &col_ptr, &row_idx).expect("symbolic");
        let mut b = Mat::<C64>::zeros(n, 1);
        b[(0, 0)] = one;
        let e = f.solve(&col_ptr, &row_idx, &vals, &mut b).unwrap_err();
        assert!(matches!(e, SolverError::Pivot { .. }), "{e}");
    }

    /// The factorisation reads only the lower triangle, so a matrix that is not symmetric
    /// after D-scaling would be solved as a different matrix: the backward-error check
    /// against the full Z catches it (refinement cannot converge for a large asymmetry).
    #[test]
    fn an_unsymmetric_matrix_fails_the_backward_error_check() {
        // Tridiagonal 3 × 3 x-only pattern (no y DOF coupling): Z[0,1] ≠ Z[1,0].
        let n = 3;
        let col_ptr = vec![0, 2, 5, 7];
        let row_idx = vec![0, 1, 0, 1, 2, 1, 2];
        let c = |re: f64| C64::new(re, 0.0);
        // Columns: (Z00, Z10), (Z01, Z11, Z21), (Z12, Z22); Z'' scaling flips signs only.
        let vals = vec![c(2.0), c(1.9), c(-1.7), c(2.0), c(0.1), c(-1.8), c(2.0)];
        let f = CsLdlt::new(n, &col_ptr, &row_idx).expect("symbolic");
        let mut b = Mat::<C64>::zeros(n, 1);
        b[(0, 0)] = c(1.0);
        b[(2, 0)] = c(-0.5);
        let e = f.solve(&col_ptr, &row_idx, &vals, &mut b).unwrap_err();
        assert!(matches!(e, SolverError::Unstable { .. }), "{e}");
    }
}
