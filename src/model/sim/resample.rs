//! From the model's record to the sensor's samples.
//!
//! The model's time histories are one period (T = 1/Δf, 32 s by default) of a band-limited
//! Fourier series (the inverse FFT of the record's spectrum), so the exact resampling to any
//! rate is spectral zero-padding: the same Fourier coefficients evaluated on the sensor's grid
//! (bins above the sensor's Nyquist, if any, dropped; the source's Nyquist bin, which has no
//! unique phase, dropped). A sub-sample time shift is the phase factor e^{+iωτ} on the same
//! coefficients, so passages are placed at their exact timetable times, not rounded to a
//! sample. The record's ends are then tapered (raised cosine), because a periodic record wraps
//! its ring-down around; the train itself is in the middle of the record.

use super::{invalid, SimError};
use crate::model::C64;
use realfft::RealFftPlanner;
use std::f64::consts::PI;

/// `x` (samples at `dt_s`, one period) evaluated at t = m/fs + `advance_s`, m = 0..T·fs.
/// T·fs must be an integer (to 1e-6 of a sample).
pub fn resample_periodic(
    x: &[f64],
    dt_s: f64,
    fs_hz: f64,
    advance_s: f64,
) -> Result<Vec<f64>, SimError> {
    let n = x.len();
    if n < 2 || !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(invalid("model record", format!("{n} samples at dt {dt_s} s")));
    }
    let t = n as f64 * dt_s;
    let m_f = t * fs_hz;
    let m = m_f.round() as usize;
    if m < 2 || (m_f - m as f64).abs() > 1e-6 {
        return Err(invalid(
            "sample rate",
            format!(
                "{fs_hz} Hz does not divide the model record ({t} s) into whole samples \
                 ({m_f} samples); choose a rate with rate × record an integer"
            ),
        ));
    }
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(m);
    let mut input = x.to_vec();
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut input, &mut spec)
        .map_err(|e| invalid("model record", format!("forward FFT: {e}")))?;
    let mut out_spec = inv.make_input_vec();
    // Highest bin kept: strictly below both Nyquists (their phase is not unique).
    let k_max = (n.div_ceil(2)).min(m.div_ceil(2));
    let scale = 1.0 / n as f64;
    for k in 0..k_max {
        let phase = 2.0 * PI * k as f64 * advance_s / t;
        out_spec[k] = spec[k] * C64::from_polar(scale, phase);
    }
    out_spec[0].im = 0.0;
    let mut out = inv.make_output_vec();
    inv.process(&mut out_spec, &mut out)
        .map_err(|e| invalid("model record", format!("inverse FFT: {e}")))?;
    Ok(out)
}

/// Raised-cosine taper over `taper_s` at both ends of `y` (sampled at `fs_hz`).
pub fn taper_ends(y: &mut [f64], fs_hz: f64, taper_s: f64) {
    let nt = ((taper_s * fs_hz).round() as usize).min(y.len() / 2);
    for i in 0..nt {
        let w = 0.5 * (1.0 - (PI * (i as f64 + 0.5) / nt as f64).cos());
        y[i] *= w;
        let j = y.len() - 1 - i;
        y[j] *= w;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(t: f64, tau: f64) -> f64 {
        // a band-limited periodic signal with period 4 s
        let w = 2.0 * PI / 4.0;
        (3.0 * w * (t + tau)).sin() + 0.5 * (17.0 * w * (t + tau) + 0.3).cos()
    }

    #[test]
    fn zero_padding_is_exact_for_band_limited_records() {
        let dt = 4.0 / 64.0; // 16 Hz, Nyquist 8 Hz, highest line 4.25 Hz
        let x: Vec<f64> = (0..64).map(|i| series(i as f64 * dt, 0.0)).collect();
        for tau in [0.0, 0.3e-3, 0.77] {
            let y = resample_periodic(&x, dt, 100.0, tau).unwrap();
            assert_eq!(y.len(), 400);
            for (m, v) in y.iter().enumerate() {
                let e = series(m as f64 / 100.0, tau);
                assert!((v - e).abs() < 1e-9, "tau {tau} m {m}: {v} vs {e}");
            }
        }
        let e = resample_periodic(&x, dt, 100.3, 0.0).unwrap_err().to_string();
        assert!(e.contains("whole samples"), "{e}");
    }

    #[test]
    fn taper_is_symmetric_and_spares_the_middle() {
        let mut y = vec![1.0; 100];
        taper_ends(&mut y, 10.0, 1.0);
        assert!(y[0] < 0.05 && (y[0] - y[99]).abs() < 1e-15);
        assert!((y[50] - 1.0).abs() < 1e-15 && (y[10] - 1.0).abs() < 1e-15);
    }
}
