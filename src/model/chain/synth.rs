//! k_y → Δy synthesis: the 3D point-load transfer
//! H(x_r, Δy; x_p, ω) = (1/2π)∫ G(x_r; x_p, k_y, ω)·e^{−ik_yΔy} dk_y from samples of G at
//! k_y ∈ [0, k_max] (the ground model's transform convention).
//!
//! G is interpolated piecewise-linearly between the (non-uniform) samples and the integral of
//! each segment against e^{−ik_yΔy} is evaluated exactly (a Filon rule: accurate for any Δy,
//! however many oscillations per segment), after a cosine taper over the top
//! `taper_fraction` of [0, k_max] that brings G smoothly to 0 at k_max (no Gibbs ringing from
//! the truncation; the taper never starts where the response is still above 10 % of its peak, see
//! [`taper_start`]). With I(Y) = ∫_0^{k_max} g(k)e^{−ikY}dk:
//! * even components (G_zz, G_xz for a vertical load): H = (I(Δy) + I(−Δy))/2π,
//! * odd components (G_yz): H = (I(Δy) − I(−Δy))/2π.
//!
//! I is linear in the samples, I(Y) = Σ_j c_j(Y)·g_j, so [`weights`] computes the c_j once per
//! (grid, Δy) and every series (load, receiver, component) reuses them.

use crate::model::C64;
use std::f64::consts::PI;

/// φ1(u) = ∫_0^1 (1−σ)e^{uσ}dσ, φ2(u) = ∫_0^1 σe^{uσ}dσ (series for small |u|).
fn phi(u: C64) -> (C64, C64) {
    if u.norm() < 1e-2 {
        let u2 = u * u;
        let u3 = u2 * u;
        (0.5 + u / 6.0 + u2 / 24.0 + u3 / 120.0, 0.5 + u / 3.0 + u2 / 8.0 + u3 / 30.0)
    } else {
        let e = u.exp();
        let u2 = u * u;
        ((e - 1.0 - u) / u2, (e * (u - 1.0) + 1.0) / u2)
    }
}

/// The cosine taper: 1 below k0, ½(1 + cos) down to 0 at k_max.
pub fn taper(k: f64, k0: f64, k_max: f64) -> f64 {
    if k <= k0 || k0 >= k_max {
        1.0
    } else if k >= k_max {
        0.0
    } else {
        0.5 * (1.0 + (PI * (k - k0) / (k_max - k0)).cos())
    }
}

/// Where the taper starts: the larger of (1 − fraction)·k_max and `k_knee`, the last sample
/// where the response is still ≥ 10 % of its peak ([`taper_knee`]). Measured on the full-space
/// case (`tests/it/model_chain.rs`): a taper over the top 20 % of [0, k_max] that reaches into the
/// branch-point peak near ω/c_s raises the synthesis error from 1.7 % to 6 %; tapering only
/// the decayed tail keeps the ringing of the truncation away without that loss.
pub fn taper_start(k_max: f64, fraction: f64, k_knee: f64) -> f64 {
    ((1.0 - fraction) * k_max).max(k_knee)
}

/// The largest k_y whose Σ|G|² over the series (components x and z of the sample-major
/// values `g`, `n_series` per sample) is ≥ 1 % of its maximum (amplitude ≥ 10 %).
pub fn taper_knee(ks: &[f64], g: &[[C64; 3]], n_series: usize) -> f64 {
    let e: Vec<f64> = (0..ks.len())
        .map(|j| {
            g[j * n_series..(j + 1) * n_series]
                .iter()
                .map(|v| v[0].norm_sqr() + v[2].norm_sqr())
                .sum()
        })
        .collect();
    let peak = e.iter().fold(0.0f64, |m, v| m.max(*v));
    ks.iter().zip(&e).filter(|(_, v)| **v >= 0.01 * peak).map(|(k, _)| *k).fold(0.0, f64::max)
}

/// Weights c_j(Y) of I(Y) = ∫_0^{k_last} g(k)e^{−ikY}dk for the piecewise-linear interpolant of
/// samples at `ks` (sorted), **including** the taper factor of each sample (from `k0` to
/// `k_max`) and the 1/2π; with `odd`, the weights of (I(Y) − I(−Y))/2π, otherwise of
/// (I(Y) + I(−Y))/2π.
pub fn weights(ks: &[f64], k0: f64, k_max: f64, y: f64, odd: bool) -> Vec<C64> {
    let mut c = vec![C64::new(0.0, 0.0); ks.len()];
    let sign = if odd { -1.0 } else { 1.0 };
    for (yy, s) in [(y, 1.0), (-y, sign)] {
        let t = C64::new(0.0, -yy);
        for j in 0..ks.len().saturating_sub(1) {
            let (a, b) = (ks[j], ks[j + 1]);
            let h = b - a;
            let (p1, p2) = phi(t * h);
            let e = (t * a).exp() * h * s;
            c[j] += e * p1;
            c[j + 1] += e * p2;
        }
    }
    for (cj, k) in c.iter_mut().zip(ks) {
        *cj *= taper(*k, k0, k_max) / (2.0 * PI);
    }
    c
}

/// H(Δy) of one series from its samples g_j (even or odd in k_y).
pub fn synthesize(ks: &[f64], g: &[C64], k0: f64, k_max: f64, y: f64, odd: bool) -> C64 {
    weights(ks, k0, k_max, y, odd).iter().zip(g).map(|(c, g)| c * g).sum()
}
