//! Wavevectors and band gaps: the Γ–X–M–Γ path of the square lattice's irreducible Brillouin
//! zone, a coarse scan of the whole irreducible triangle (to catch extrema off the path), and
//! the extraction of gaps from band extrema over all sampled k.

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
    let corners: [([f64; 2], &'static str); 4] =
        [([0.0, 0.0], "Γ"), ([p, 0.0], "X"), ([p, p], "M"), ([0.0, 0.0], "Γ")];
    let lens = [p, p, p * 2f64.sqrt()];
    let total: f64 = lens.iter().sum();
    let n = n.max(4);
    let mut out = Vec::new();
    let mut s0 = 0.0;
    for seg in 0..3 {
        let (k0, k1) = (corners[seg].0, corners[seg + 1].0);
        let m = ((n - 1) as f64 * lens[seg] / total).round().max(1.0) as usize;
        for i in 0..m {
            let t = i as f64 / m as f64;
            out.push(KPoint {
                k: [k0[0] + t * (k1[0] - k0[0]), k0[1] + t * (k1[1] - k0[1])],
                path_s: s0 + t * lens[seg],
                label: (i == 0).then_some(corners[seg].1),
            });
        }
        s0 += lens[seg];
    }
    out.push(KPoint { k: [0.0, 0.0], path_s: s0, label: Some("Γ") });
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
