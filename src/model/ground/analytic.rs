//! Independent reference solutions for the validation tests (no FE code involved):
//!
//! * the 2.5D Green's function of a homogeneous damped full space (Tadeu & Kausel 2000): the
//!   y-transform of Stokes' solution, G_ij = (1/ρω²)[k_s²g_s δ_ij + ∂_i∂_j(g_s − g_p)] with
//!   g_α = −(i/4)·H0^(2)(κ_α r), κ_α = √(k_α² − k_y²) (Im κ ≤ 0), ∂_y → −ik_y, r the in-plane
//!   distance; complex k_α = ω/c_α* from the complex moduli μ(1+iη), λ(1+iη);
//! * the surface response of a homogeneous half-space to a surface point load, the 2.5D
//!   analogue of Lamb's problem: in the (k_x, k_y) domain one P and two S partial waves
//!   ∝ e^{−ik_x x − ik_y y − νz} (ν = √(k_h² − k²), Re ν > 0) are combined to meet the surface
//!   traction (a 3×3 complex solve per k_x), then û(x, k_y) = (1/2π)∫ũ(k_x)e^{−ik_x x}dk_x by
//!   the trapezoid rule on a fine grid (damping keeps the Rayleigh pole off the axis).

use super::bessel::hankel2_01;
use super::section::Medium;
use crate::model::C64;

fn complex_moduli(m: &Medium) -> (C64, C64) {
    let f = C64::new(1.0, m.loss_factor());
    (f * m.lambda_pa(), f * m.mu_pa())
}

/// √ with Im ≤ 0 (decaying e^{−iκr}); on the real axis the non-negative root.
fn sqrt_lower(z: C64) -> C64 {
    let s = z.sqrt();
    if s.im > 0.0 {
        -s
    } else {
        s
    }
}

/// Full-space 2.5D Green's tensor: û_i at in-plane offset (dx, dz) from a unit point load in
/// direction j (both x = 0, y = 1, z = 2), at ω (rad/s) and k_y (rad/m). m²/N as the FE
/// `Transfer`.
pub fn fullspace_green(m: &Medium, omega: f64, k_y: f64, dx: f64, dz: f64) -> [[C64; 3]; 3] {
    let (lam, mu) = complex_moduli(m);
    let rho = m.density_kg_m3;
    let w2 = rho * omega * omega;
    let ks2 = w2 / mu;
    let kp2 = w2 / (lam + 2.0 * mu);
    let r = (dx * dx + dz * dz).sqrt();
    let i = C64::new(0.0, 1.0);
    // g, g', g'' for each wave type.
    let radial = |k2: C64| {
        let kap = sqrt_lower(k2 - k_y * k_y);
        let (h0, h1) = hankel2_01(kap * r);
        let g = -i / 4.0 * h0;
        let g1 = i / 4.0 * kap * h1;
        let g2 = i / 4.0 * kap * kap * (h0 - h1 / (kap * r));
        (g, g1, g2)
    };
    let (gs, gs1, gs2) = radial(ks2);
    let (gp, gp1, gp2) = radial(kp2);
    let (d, d1, d2) = (gs - gp, gs1 - gp1, gs2 - gp2);
    let x = [dx, dz];
    // In-plane second derivatives of d: ∂a∂b d = d'' x_a x_b/r² + d'(δ_ab/r − x_a x_b/r³).
    let dd = |a: usize, b: usize| {
        let del = if a == b { 1.0 } else { 0.0 };
        d2 * (x[a] * x[b] / (r * r)) + d1 * (del / r - x[a] * x[b] / (r * r * r))
    };
    let dfirst = |a: usize| d1 * (x[a] / r);
    let iky = C64::new(0.0, -k_y); // ∂_y
    let mut g = [[C64::new(0.0, 0.0); 3]; 3];
    // map 3D index → in-plane index (x → 0, z → 1); y handled by −ik_y.
    let inplane = |c: usize| {
        if c == 0 {
            Some(0)
        } else if c == 2 {
            Some(1)
        } else {
            None
        }
    };
    for (a, row) in g.iter_mut().enumerate() {
        for (b, v) in row.iter_mut().enumerate() {
            let second = match (inplane(a), inplane(b)) {
                (Some(p), Some(q)) => dd(p, q),
                (Some(p), None) | (None, Some(p)) => iky * dfirst(p),
                (None, None) => iky * iky * d,
            };
            let diag = if a == b { ks2 * gs } else { C64::new(0.0, 0.0) };
            *v = (diag + second) / w2;
        }
    }
    g
}

/// Half-space surface displacement ũ(k_x, k_y) at z = 0 for a unit surface point load in
/// direction `dir` (0 = x, 1 = y, 2 = z, z downward into the ground), m³/N.
pub fn halfspace_surface_kxky(m: &Medium, omega: f64, kx: f64, ky: f64, dir: usize) -> [C64; 3] {
    let (lam, mu) = complex_moduli(m);
    let w2 = m.density_kg_m3 * omega * omega;
    let (ks2, kp2) = (w2 / mu, w2 / (lam + 2.0 * mu));
    let kh2 = kx * kx + ky * ky;
    let nu = |k2: C64| {
        let s = (C64::new(kh2, 0.0) - k2).sqrt();
        if s.re < 0.0 {
            -s
        } else {
            s
        }
    };
    let (np, ns) = (nu(kp2), nu(ks2));
    let i = C64::new(0.0, 1.0);
    let mi = -i;
    let qp = [mi * kx, mi * ky, -np];
    let qs = [mi * kx, mi * ky, -ns];
    let modes: [([C64; 3], [C64; 3]); 3] = [
        (qp, qp),
        (qs, [C64::new(ky, 0.0), C64::new(-kx, 0.0), C64::new(0.0, 0.0)]),
        (qs, [i * kx * ns, i * ky * ns, C64::new(kh2, 0.0)]),
    ];
    // Traction on the surface (outward normal −z): t_i = −σ_iz.
    let mut a = [[C64::new(0.0, 0.0); 3]; 3];
    for (mi_, (q, amp)) in modes.iter().enumerate() {
        let div = q[0] * amp[0] + q[1] * amp[1] + q[2] * amp[2];
        for (r, row) in a.iter_mut().enumerate() {
            let del = if r == 2 { lam * div } else { C64::new(0.0, 0.0) };
            let s_iz = del + mu * (q[r] * amp[2] + q[2] * amp[r]);
            row[mi_] = -s_iz;
        }
    }
    let mut rhs = [C64::new(0.0, 0.0); 3];
    rhs[dir] = C64::new(1.0, 0.0);
    let c = solve3(a, rhs);
    let mut u = [C64::new(0.0, 0.0); 3];
    for (mi_, (_, amp)) in modes.iter().enumerate() {
        for d in 0..3 {
            u[d] += c[mi_] * amp[d];
        }
    }
    u
}

/// Half-space 2.5D surface response û(x, k_y) at lateral offset x from a unit surface point
/// load: (1/2π)∫ũ(k_x)e^{−ik_x x}dk_x over |k_x| ≤ `kx_max` (rad/m) with `n` midpoint-rule
/// intervals (the midpoint avoids k_h = 0 when k_y = 0).
pub fn halfspace_surface_25d(
    m: &Medium,
    omega: f64,
    ky: f64,
    x: f64,
    dir: usize,
    kx_max: f64,
    n: usize,
) -> [C64; 3] {
    let dk = 2.0 * kx_max / n as f64;
    let mut u = [C64::new(0.0, 0.0); 3];
    for k in 0..n {
        let kx = -kx_max + (k as f64 + 0.5) * dk;
        let v = halfspace_surface_kxky(m, omega, kx, ky, dir);
        let ph = C64::new(0.0, -kx * x).exp() * (dk / (2.0 * std::f64::consts::PI));
        for d in 0..3 {
            u[d] += v[d] * ph;
        }
    }
    u
}

/// Gaussian elimination with partial pivoting for a 3×3 complex system.
fn solve3(mut a: [[C64; 3]; 3], mut b: [C64; 3]) -> [C64; 3] {
    for col in 0..3 {
        let p =
            (col..3).max_by(|&i, &j| a[i][col].norm().total_cmp(&a[j][col].norm())).unwrap_or(col);
        a.swap(col, p);
        b.swap(col, p);
        let pivot = a[col];
        for r in col + 1..3 {
            let f = a[r][col] / pivot[col];
            for (v, &p) in a[r].iter_mut().zip(&pivot).skip(col) {
                *v -= f * p;
            }
            let v = b[col];
            b[r] -= f * v;
        }
    }
    let mut x = [C64::new(0.0, 0.0); 3];
    for r in (0..3).rev() {
        let mut s = b[r];
        for c in r + 1..3 {
            s -= a[r][c] * x[c];
        }
        x[r] = s / a[r][r];
    }
    x
}
