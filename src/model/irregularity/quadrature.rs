//! Quadrature of a spectrum over a wavenumber interval: ∫ S(Ω) dΩ in m², by 5-point
//! Gauss–Legendre on sub-intervals uniform in ln Ω (at most 0.02 in ln Ω wide), split at the
//! spectrum's discontinuities so that band-constant spectra integrate exactly.

use super::spectrum::Spectrum;

/// 5-point Gauss–Legendre nodes on [−1, 1].
const GL_X: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683,
    0.0,
    0.538_469_310_105_683,
    0.906_179_845_938_664,
];
/// 5-point Gauss–Legendre weights.
const GL_W: [f64; 5] = [
    0.236_926_885_056_189,
    0.478_628_670_499_366,
    0.568_888_888_888_889,
    0.478_628_670_499_366,
    0.236_926_885_056_189,
];

/// Widest sub-interval in ln Ω.
const MAX_LOG_STEP: f64 = 0.02;

/// ∫_{lo}^{hi} S(Ω) dΩ in m² for 0 < lo < hi (rad/m); 0 for an empty or invalid interval.
pub fn integrate(spectrum: &dyn Spectrum, omega_lo_rad_m: f64, omega_hi_rad_m: f64) -> f64 {
    let (s_lo, s_hi) = spectrum.support_rad_m();
    let lo = omega_lo_rad_m.max(s_lo);
    let hi = omega_hi_rad_m.min(s_hi);
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return 0.0;
    }
    let mut cuts: Vec<f64> =
        spectrum.breakpoints_rad_m().into_iter().filter(|&b| b > lo && b < hi).collect();
    cuts.push(lo);
    cuts.push(hi);
    cuts.sort_by(f64::total_cmp);
    cuts.dedup();
    cuts.windows(2).map(|w| integrate_smooth(spectrum, w[0], w[1])).sum()
}

/// Gauss–Legendre in u = ln Ω (dΩ = Ω du) on a piece where S is smooth.
fn integrate_smooth(spectrum: &dyn Spectrum, lo: f64, hi: f64) -> f64 {
    let (u0, u1) = (lo.ln(), hi.ln());
    let n = ((u1 - u0) / MAX_LOG_STEP).ceil().max(1.0) as usize;
    let h = (u1 - u0) / n as f64;
    let mut sum = 0.0;
    for i in 0..n {
        let mid = u0 + (i as f64 + 0.5) * h;
        for (x, w) in GL_X.iter().zip(GL_W.iter()) {
            let omega = (mid + 0.5 * h * x).exp();
            sum += w * spectrum.psd(omega) * omega;
        }
    }
    sum * 0.5 * h
}
