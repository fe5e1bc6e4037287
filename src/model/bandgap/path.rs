//! Wavevectors and band gaps: the Γ–X–M–Γ path of the square lattice's irreducible Brillouin
//! zone (Γ–M–K–Γ for the triangular lattice), a coarse scan of the whole irreducible triangle (to catch extrema off the path), and
//! the extraction of gaps from band extrema over all sampled k.

use super::cell::Lattice;
use std::f64::consts::PI;

/// One sampled wavevector.
#[derive(Debug, Clone, PartialEq)]
pub struct KPoint {
    /// k = (k_x, k_y), rad/m.
    pub k: [f64; 2],
    /// Distance along the path from Γ, rad/m (NaN for scan points off the path).
    pub path_s: f64,
    /// `Γ`, `X` or `M` at the symmetry points.
    pub label: Option<&'static str>,
}

/// About `n` points along Γ–X–M–Γ (at least one per segment plus the three corners and the
/// closing Γ), spaced in proportion to segment length.
pub fn gamma_x_m_gamma(a: f64, n: usize) -> Vec<KPoint> {
    let p = PI / a;
    polyline(&[([0.0, 0.0], "Γ"), ([p, 0.0], "X"), ([p, p], "M"), ([0.0, 0.0], "Γ")], n)
}

/// The triangular lattice's path Γ–M–K–Γ (a₁ = (a, 0), a₂ = (a/2, a√3/2)): M = (π/a, π/(√3a))
/// at |M| = 2π/(√3a), K = (4π/(3a), 0).
pub fn gamma_m_k_gamma(a: f64, n: usize) -> Vec<KPoint> {
    let m = [PI / a, PI / (3f64.sqrt() * a)];
    let k = [4.0 * PI / (3.0 * a), 0.0];
    polyline(&[([0.0, 0.0], "Γ"), (m, "M"), (k, "K"), ([0.0, 0.0], "Γ")], n)
}

/// The path of `lattice`.
pub fn lattice_path(lattice: Lattice, a: f64, n: usize) -> Vec<KPoint> {
    match lattice {
        Lattice::Square => gamma_x_m_gamma(a, n),
        Lattice::Triangular => gamma_m_k_gamma(a, n),
    }
}

/// The interior scan of `lattice`'s irreducible zone.
pub fn lattice_scan(lattice: Lattice, a: f64, n: usize) -> Vec<KPoint> {
    match lattice {
        Lattice::Square => ibz_scan(a, n),
        Lattice::Triangular => {
            let m = [PI / a, PI / (3f64.sqrt() * a)];
            let k = [4.0 * PI / (3.0 * a), 0.0];
            triangle_scan([0.0, 0.0], m, k, n)
        }
    }
}

/// About `n` points along the closed polyline of labelled corners.
fn polyline(corners: &[([f64; 2], &'static str)], n: usize) -> Vec<KPoint> {
    let segs = corners.len() - 1;
    let len = |i: usize| {
        let (p, q) = (corners[i].0, corners[i + 1].0);
        ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2)).sqrt()
    };
    let total: f64 = (0..segs).map(len).sum();
    let n = n.max(segs + 1);
    let mut out = Vec::new();
    let mut s0 = 0.0;
    for seg in 0..segs {
        let (k0, k1) = (corners[seg].0, corners[seg + 1].0);
        let m = ((n - 1) as f64 * len(seg) / total).round().max(1.0) as usize;
        for i in 0..m {
            let t = i as f64 / m as f64;
            out.push(KPoint {
                k: [k0[0] + t * (k1[0] - k0[0]), k0[1] + t * (k1[1] - k0[1])],
                path_s: s0 + t * len(seg),
                label: (i == 0).then_some(corners[seg].1),
            });
        }
        s0 += len(seg);
    }
    let last = corners[segs];
    out.push(KPoint { k: last.0, path_s: s0, label: Some(last.1) });
    out
}

/// Interior points of the triangle (p0, p1, p2) on a barycentric grid of `n` intervals.
fn triangle_scan(p0: [f64; 2], p1: [f64; 2], p2: [f64; 2], n: usize) -> Vec<KPoint> {
    let mut out = Vec::new();
    for i in 1..n {
        for j in 1..n.saturating_sub(i) {
            let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
            let w = 1.0 - u - v;
            out.push(KPoint {
                k: [w * p0[0] + u * p1[0] + v * p2[0], w * p0[1] + u * p1[1] + v * p2[1]],
                path_s: f64::NAN,
                label: None,
            });
        }
    }
    out
}

/// A grid over the irreducible triangle 0 ≤ k_y ≤ k_x ≤ π/a with `n` intervals per side,
/// excluding points on the path's edges k_y = 0, k_x = π/a and k_x = k_y (those are sampled by
/// the path already).
pub fn ibz_scan(a: f64, n: usize) -> Vec<KPoint> {
    let p = PI / a;
    let mut out = Vec::new();
    for i in 1..n {
        for j in 1..i {
            out.push(KPoint {
                k: [p * i as f64 / n as f64, p * j as f64 / n as f64],
                path_s: f64::NAN,
                label: None,
            });
        }
    }
    out
}

/// A frequency interval [lower, upper], Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    pub lower_hz: f64,
    pub upper_hz: f64,
    /// The gap lies between band `below` and `below + 1` (0-based).
    pub below: usize,
}

impl Gap {
    pub fn width_hz(&self) -> f64 {
        self.upper_hz - self.lower_hz
    }
    /// Gap-to-mid-gap ratio.
    pub fn relative_width(&self) -> f64 {
        2.0 * self.width_hz() / (self.upper_hz + self.lower_hz)
    }
}

/// Gaps from per-k band frequencies (`bands[k][n]`, ascending in n). A gap opens between band
/// n and n + 1 where min_k f_{n+1} exceeds max_k f_n by more than `rel_tol` of the latter.
pub fn gaps(bands: &[Vec<f64>], rel_tol: f64) -> Vec<Gap> {
    let nb = bands.iter().map(Vec::len).min().unwrap_or(0);
    let mut out = Vec::new();
    for n in 0..nb.saturating_sub(1) {
        let top = bands.iter().map(|b| b[n]).fold(f64::NEG_INFINITY, f64::max);
        let bottom = bands.iter().map(|b| b[n + 1]).fold(f64::INFINITY, f64::min);
        if bottom > top * (1.0 + rel_tol) && bottom - top > 1e-9 {
            out.push(Gap { lower_hz: top, upper_hz: bottom, below: n });
        }
    }
    out
}

/// Intersection of two gap lists (a complete gap: no band of either family inside).
pub fn intersect(a: &[Gap], b: &[Gap]) -> Vec<Gap> {
    let mut out = Vec::new();
    for x in a {
        for y in b {
            let lo = x.lower_hz.max(y.lower_hz);
            let hi = x.upper_hz.min(y.upper_hz);
            if hi > lo {
                out.push(Gap { lower_hz: lo, upper_hz: hi, below: x.below });
            }
        }
    }
    out.sort_by(|p, q| p.lower_hz.total_cmp(&q.lower_hz));
    out
}
