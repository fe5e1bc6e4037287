//! Rail kernels (track-model §3): the Euler–Bernoulli rail with hysteretic EI* = EI(1 + iη·sgn ω),
//! its free Green's function, the closed-form quasi-periodic lattice sum G_β (§3.3) and its
//! n ≠ 0 part G'_β = G_β − H(β)e^{−iβx}/L, the Poisson form (tests only), and the continuous
//! Kelvin-foundation receptance (§3.1).
//!
//! Kernels are written for the normalised operator ξ⁴ − λ with λ = mω²/EI* (unit m⁻⁴); the
//! physical kernels are the normalised ones divided by EI* (m/N). Convention: e^{+iωt}; the
//! spatial transform is ∫ · e^{+iξx} dx so that g(x) = (1/2π)∫ H(ξ)e^{−iξx} dξ.
//! For |λ|^{1/4}·L < [`SMALL_LAMBDA_KL`] the closed form cancels catastrophically (its amplitudes
//! grow like λ^{−3/4}); there G'_β is evaluated from the same closed form on a circle
//! |λ| = (1.2/L)⁴ by Cauchy's integral formula (G'_β is analytic in λ for |λ| < (π/L)⁴ after
//! reducing β into the first Brillouin zone), which keeps ω → 0 and the moving static load exact.

use super::error::TrackError;
use crate::model::C64;
use std::f64::consts::PI;

/// Below this |λ|^{1/4}·L the lattice sums are evaluated by the Cauchy-circle formula.
pub const SMALL_LAMBDA_KL: f64 = 0.5;
const CAUCHY_POINTS: usize = 32;
const CAUCHY_RADIUS_KL: f64 = 1.2;

/// sgn(ω) with sgn(0) = 0.
pub fn sgn(omega: f64) -> f64 {
    if omega > 0.0 {
        1.0
    } else if omega < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Euler–Bernoulli rail: bending stiffness EI (N·m²), mass per metre m (kg/m), loss factor η.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rail {
    /// EI, N·m².
    pub ei: f64,
    /// m, kg/m.
    pub mass: f64,
    /// Hysteretic loss factor η.
    pub eta: f64,
}

impl Rail {
    /// EI* = EI(1 + iη·sgn ω), N·m².
    pub fn ei_star(&self, omega: f64) -> C64 {
        C64::new(self.ei, self.ei * self.eta * sgn(omega))
    }
    /// λ = mω²/EI*, m⁻⁴.
    pub fn lambda(&self, omega: f64) -> C64 {
        C64::new(self.mass * omega * omega, 0.0) / self.ei_star(omega)
    }
    /// Free-rail wavenumber-domain receptance H(ξ, ω) = 1/(EI*ξ⁴ − mω²), m/N per unit length.
    pub fn h(&self, xi: f64, omega: f64) -> C64 {
        (self.ei_star(omega) * xi.powi(4) - self.mass * omega * omega).inv()
    }
    /// Free-rail Green's function g(x) (m/N); ω ≠ 0.
    pub fn free_green(&self, x: f64, omega: f64) -> Result<C64, TrackError> {
        let lam = self.lambda(omega);
        if lam.norm() == 0.0 {
            return Err(TrackError::NonFinite {
                context: "free rail Green's function",
                omega,
                beta: 0.0,
            });
        }
        let q = lower_roots(lam);
        let mut g = C64::new(0.0, 0.0);
        for qr in q {
            g += amp(qr) * (C64::new(0.0, -1.0) * qr * x.abs()).exp();
        }
        Ok(g / self.ei_star(omega))
    }
}

/// The two roots of ξ⁴ = λ in the closed lower half-plane (Im < 0; on the real axis the one with
/// Re > 0 for the outgoing wave).
pub fn lower_roots(lam: C64) -> [C64; 2] {
    let r = C64::from_polar(lam.norm().powf(0.25), lam.arg() / 4.0);
    let cands = [r, r * C64::i(), -r, -r * C64::i()];
    let mut out = [C64::new(0.0, 0.0); 2];
    // sort by imaginary part: the two most negative (ties broken towards Re > 0)
    let mut idx = [0usize, 1, 2, 3];
    idx.sort_by(|&a, &b| {
        let (za, zb) = (cands[a], cands[b]);
        let ka = za.im - 1e-300 * za.re.signum();
        let kb = zb.im - 1e-300 * zb.re.signum();
        ka.partial_cmp(&kb).unwrap_or(std::cmp::Ordering::Equal)
    });
    for (k, &i) in idx.iter().take(2).enumerate() {
        out[k] = cands[i];
    }
    out
}

/// Residue amplitude −i/(4q³) of a lower root q (normalised kernel).
fn amp(q: C64) -> C64 {
    C64::new(0.0, -1.0) / (q * q * q * 4.0)
}

/// Closed-form lattice sum of the normalised kernel: Ĝ_β(x) = Σ_j e^{−iβjL} ĝ(x − jL).
fn lattice_closed(x: f64, beta: f64, lam: C64, period: f64) -> C64 {
    let l = period;
    let n = (x / l).floor();
    let d = x - n * l;
    let i = C64::i();
    let mut s = C64::new(0.0, 0.0);
    for q in lower_roots(lam) {
        let a = amp(q);
        let em = (-i * (q - beta) * l).exp();
        let ep = (-i * (q + beta) * l).exp();
        s += a * ((-i * q * d).exp() / (1.0 - em) + (i * q * d).exp() * ep / (1.0 - ep));
    }
    s * (-i * beta * n * l).exp()
}

/// n = 0 Poisson term Ĥ(β)e^{−iβx}/L of the normalised kernel.
fn zeroth(x: f64, beta: f64, lam: C64, period: f64) -> C64 {
    (C64::new(0.0, -beta * x)).exp() / ((C64::new(beta.powi(4), 0.0) - lam) * period)
}

/// Normalised lattice sums (Ĝ_β(x), Ĝ'_β(x)) for period L; divide by EI* for m/N.
pub fn lattice(x: f64, beta: f64, lam: C64, period: f64) -> (C64, C64) {
    let kl = lam.norm().powf(0.25) * period;
    if kl >= SMALL_LAMBDA_KL {
        let g = lattice_closed(x, beta, lam, period);
        return (g, g - zeroth(x, beta, lam, period));
    }
    // Cauchy-circle evaluation of Ĝ'_{β_r}, β_r in the first Brillouin zone.
    let kz = 2.0 * PI / period;
    let shift = (beta / kz).round();
    let br = beta - shift * kz;
    let rho = (CAUCHY_RADIUS_KL / period).powi(4);
    let mut acc = C64::new(0.0, 0.0);
    for j in 0..CAUCHY_POINTS {
        let th = 2.0 * PI * (j as f64 + 0.5) / CAUCHY_POINTS as f64;
        let lj = C64::from_polar(rho, th);
        let f = lattice_closed(x, br, lj, period) - zeroth(x, br, lj, period);
        acc += f * lj / (lj - lam);
    }
    let gp_r = acc / CAUCHY_POINTS as f64;
    if shift == 0.0 {
        let z = zeroth(x, beta, lam, period);
        (gp_r + z, gp_r)
    } else {
        let g = gp_r + zeroth(x, br, lam, period);
        (g, g - zeroth(x, beta, lam, period))
    }
}

/// Poisson form Ĝ_β(x) = (1/L)Σ_{|n|≤N} Ĥ(β + 2πn/L)e^{−i(β+2πn/L)x} (tests only; converges
/// like N⁻³ for the truncated sum).
/// `include_zero = false` gives the Poisson form of Ĝ'_β.
pub fn lattice_poisson(
    x: f64,
    beta: f64,
    lam: C64,
    period: f64,
    nterms: i64,
    include_zero: bool,
) -> C64 {
    let mut s = C64::new(0.0, 0.0);
    for n in -nterms..=nterms {
        if n == 0 && !include_zero {
            continue;
        }
        let xi = beta + 2.0 * PI * n as f64 / period;
        s += (C64::new(0.0, -xi * x)).exp() / (C64::new(xi.powi(4), 0.0) - lam);
    }
    s / period
}

/// Continuous Kelvin foundation (§3.1): point receptance α(x) of EI*w'''' + (k + iωc − mω²)w = δ,
/// with k (N/m²), c (N·s/m²). Closed form e^{−β|x|}(cos β|x| + sin β|x|)/(8EI*β³).
pub fn kelvin_receptance(rail: &Rail, k: f64, c: f64, omega: f64, x: f64) -> C64 {
    let ei = rail.ei_star(omega);
    let b4 = (C64::new(k - rail.mass * omega * omega, omega * c)) / (ei * 4.0);
    let mut b = C64::from_polar(b4.norm().powf(0.25), b4.arg() / 4.0);
    if b.re < 0.0 {
        b = -b;
    }
    let ax = x.abs();
    (-b * ax).exp() * ((b * ax).cos() + (b * ax).sin()) / (ei * b * b * b * 8.0)
}

/// Critical speed of a beam on a continuous elastic foundation, (4kEI/m²)^{1/4}, m/s.
pub fn critical_speed(ei: f64, mass: f64, k: f64) -> f64 {
    (4.0 * k * ei / (mass * mass)).powf(0.25)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rail() -> Rail {
        Rail { ei: 6.625e6, mass: 60.64, eta: 0.01 }
    }

    #[test]
    fn closed_form_matches_poisson_and_periodicity() {
        let r = rail();
        for &(omega, beta, x) in &[
            (2.0 * PI * 50.0, 1.3, 0.17),
            (-2.0 * PI * 80.0, -4.0, 0.41),
            (2.0 * PI * 3.0, 0.02, 0.0),
            (2.0 * PI * 300.0, 7.9, -0.95),
        ] {
            let lam = r.lambda(omega);
            let (g, gp) = lattice(x, beta, lam, 0.6);
            let p = lattice_poisson(x, beta, lam, 0.6, 20000, true);
            assert!((g - p).norm() < 1e-8 * g.norm(), "ω={omega}: {g} vs {p}");
            let pp = lattice_poisson(x, beta, lam, 0.6, 20000, false);
            assert!((gp - pp).norm() < 1e-6 * pp.norm(), "{gp} vs {pp}");
            let (g1, _) = lattice(x + 0.6, beta, lam, 0.6);
            let ph = C64::new(0.0, -beta * 0.6).exp();
            assert!((g1 - ph * g).norm() < 1e-11 * g.norm());
        }
    }

    #[test]
    fn small_lambda_branch_is_continuous() {
        // straddle the switch |λ|^{1/4}L = 0.5 and compare to the Poisson sum
        let r = rail();
        for kl in [0.49, 0.51, 0.05, 1e-4] {
            let lam_abs = (kl / 0.6f64).powi(4);
            let omega = (lam_abs * r.ei / r.mass).sqrt();
            let lam = r.lambda(omega);
            for &(beta, x) in &[(0.7, 0.2), (-3.0, 0.55), (11.0, 0.1)] {
                let (g, gp) = lattice(x, beta, lam, 0.6);
                let p = lattice_poisson(x, beta, lam, 0.6, 20000, true);
                assert!((g - p).norm() < 1e-8 * p.norm(), "kl={kl} β={beta}: {g} vs {p}");
                let pp = lattice_poisson(x, beta, lam, 0.6, 20000, false);
                assert!((gp - pp).norm() < 1e-7 * pp.norm(), "kl={kl} β={beta}: {gp} vs {pp}");
            }
        }
        // exactly ω = 0, β = 0: G' finite
        let (_, gp) = lattice(0.0, 0.0, C64::new(0.0, 0.0), 0.6);
        let want = 2.0 * (0.6f64 / (2.0 * PI)).powi(4) * 1.082_323_233_711_138 / 0.6; // 2ζ(4)(L/2π)⁴/L
        assert!((gp.re - want).abs() < 1e-10 * want && gp.im.abs() < 1e-12 * want, "{gp} {want}");
    }
}
