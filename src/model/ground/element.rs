//! 2.5D element matrices of the Q8 quad with three displacement components (u_x, u_y, u_z)
//! per node, for the dynamic stiffness Z(ω, k_y) = K0 + i·k_y·K1 + k_y²·K2 − ω²M.
//!
//! With ∂/∂y → −ik_y (module conventions) the strain is ε = (B0 − ik_y·B1)u, B0 holding the
//! in-plane derivatives and B1 the shape values. The virtual work with test fields ∝ e^{+ik_y y}
//! gives K0 = ∫B0ᵀDB0, K1 = ∫(B1ᵀDB0 − B0ᵀDB1) (antisymmetric: iK1 is Hermitian for real
//! moduli), K2 = ∫B1ᵀDB1 and M = ∫ρNᵀN, so Z(k_y)ᵀ = Z(−k_y) (reciprocity) and, because K1 only
//! couples u_y with (u_x, u_z) while K0, K2, M never do, P·Z(k_y)·P = Z(−k_y) with P = diag(1,
//! −1, 1) per node.
//!
//! For isotropic D every block is a combination of seven scalar 8×8 integrals, e.g.
//! S_xx = ∫∂_xN_a ∂_xN_b, P_x = ∫N_a ∂_xN_b (see [`Integrals`]); a PML element uses the
//! stretched derivatives ∂_x/s_x, ∂_z/s_z and the measure s_x s_z dx dz (complex coordinate
//! stretching), which only reweights those integrals per Gauss point.

use super::shape::{q8_at, GAUSS3};
use crate::model::C64;

/// The seven scalar integrals of one element (row a, column b, index 8a + b), each with the
/// PML weights folded in: S_xx = ∫∂xN_a∂xN_b·s_z/s_x, S_zz = ∫∂zN_a∂zN_b·s_x/s_z,
/// S_xz = ∫∂xN_a∂zN_b, S_zx = ∫∂zN_a∂xN_b, S_nn = ∫N_aN_b·s_x s_z, P_x = ∫N_a∂xN_b·s_z,
/// P_z = ∫N_a∂zN_b·s_x.
#[derive(Debug, Clone, PartialEq)]
pub struct Integrals<T> {
    pub sxx: [T; 64],
    pub szz: [T; 64],
    pub sxz: [T; 64],
    pub szx: [T; 64],
    pub snn: [T; 64],
    pub px: [T; 64],
    pub pz: [T; 64],
}

/// Integrals with complex stretch factors `stretch(x, z) = (s_x, s_z)` (3×3 Gauss).
pub fn integrals(x: &[[f64; 2]; 8], stretch: impl Fn([f64; 2]) -> (C64, C64)) -> Integrals<C64> {
    let z = C64::new(0.0, 0.0);
    let mut s = Integrals {
        sxx: [z; 64],
        szz: [z; 64],
        sxz: [z; 64],
        szx: [z; 64],
        snn: [z; 64],
        px: [z; 64],
        pz: [z; 64],
    };
    for &(xi, wx) in &GAUSS3 {
        for &(eta, wz) in &GAUSS3 {
            let sh = q8_at(x, xi, eta);
            let w = wx * wz * sh.det;
            let (sx, sz) = stretch(sh.x);
            let (wxx, wzz, w1, wnn, wpx, wpz) =
                (sz / sx * w, sx / sz * w, C64::new(w, 0.0), sx * sz * w, sz * w, sx * w);
            for a in 0..8 {
                let (na, ga) = (sh.n[a], sh.grad[a]);
                for b in 0..8 {
                    let (nb, gb) = (sh.n[b], sh.grad[b]);
                    let i = 8 * a + b;
                    s.sxx[i] += wxx * (ga[0] * gb[0]);
                    s.szz[i] += wzz * (ga[1] * gb[1]);
                    s.sxz[i] += w1 * (ga[0] * gb[1]);
                    s.szx[i] += w1 * (ga[1] * gb[0]);
                    s.snn[i] += wnn * (na * nb);
                    s.px[i] += wpx * (na * gb[0]);
                    s.pz[i] += wpz * (na * gb[1]);
                }
            }
        }
    }
    s
}

/// Unstretched (real) integrals.
pub fn integrals_real(x: &[[f64; 2]; 8]) -> Integrals<f64> {
    let one = C64::new(1.0, 0.0);
    let c = integrals(x, |_| (one, one));
    let re = |v: &[C64; 64]| v.map(|z| z.re);
    Integrals {
        sxx: re(&c.sxx),
        szz: re(&c.szz),
        sxz: re(&c.sxz),
        szx: re(&c.szx),
        snn: re(&c.snn),
        px: re(&c.px),
        pz: re(&c.pz),
    }
}

/// Coefficients of one element's dynamic stiffness: Z_e = fk·(K0 + ik K1 + k² K2)(λ, μ) + fm·M(ρ)
/// with complex λ, μ (hysteretic factor included), fk = 1 + iωβ and fm = iωα − ω² (Rayleigh;
/// fk = 1, fm = −ω² otherwise).
#[derive(Debug, Clone, Copy)]
pub struct Coefficients {
    pub lambda: C64,
    pub mu: C64,
    pub rho: f64,
    pub k_y: f64,
    pub fk: C64,
    pub fm: C64,
}

/// The 24×24 element dynamic stiffness, row-major, DOF 3a + c (c = x, y, z).
pub fn element_z<T: Copy + Into<C64>>(s: &Integrals<T>, c: &Coefficients, out: &mut [C64; 576]) {
    let (l, m) = (c.lambda, c.mu);
    let l2m = l + 2.0 * m;
    let ik = C64::new(0.0, c.k_y);
    let k2 = c.k_y * c.k_y;
    for a in 0..8 {
        for b in 0..8 {
            let i = 8 * a + b;
            let t = 8 * b + a;
            let (sxx, szz, sxz, szx, snn): (C64, C64, C64, C64, C64) = (
                s.sxx[i].into(),
                s.szz[i].into(),
                s.sxz[i].into(),
                s.szx[i].into(),
                s.snn[i].into(),
            );
            let (pxab, pzab, pxba, pzba): (C64, C64, C64, C64) =
                (s.px[i].into(), s.pz[i].into(), s.px[t].into(), s.pz[t].into());
            // K0
            let k0xx = l2m * sxx + m * szz;
            let k0zz = l2m * szz + m * sxx;
            let k0xz = l * sxz + m * szx;
            let k0zx = l * szx + m * sxz;
            let k0yy = m * (sxx + szz);
            // K1 (antisymmetric)
            let k1xy = m * pxab - l * pxba;
            let k1zy = m * pzab - l * pzba;
            let k1yx = l * pxab - m * pxba;
            let k1yz = l * pzab - m * pzba;
            // K2 and M
            let k2xx = m * snn;
            let k2yy = l2m * snn;
            let mm = snn * c.rho;
            let fk = c.fk;
            let r0 = 3 * a * 24 + 3 * b;
            out[r0] = fk * (k0xx + k2 * k2xx) + c.fm * mm;
            out[r0 + 1] = fk * ik * k1xy;
            out[r0 + 2] = fk * k0xz;
            out[r0 + 24] = fk * ik * k1yx;
            out[r0 + 25] = fk * (k0yy + k2 * k2yy) + c.fm * mm;
            out[r0 + 26] = fk * ik * k1yz;
            out[r0 + 48] = fk * k0zx;
            out[r0 + 49] = fk * ik * k1zy;
            out[r0 + 50] = fk * (k0zz + k2 * k2xx) + c.fm * mm;
        }
    }
}
