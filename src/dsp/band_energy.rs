//! Exact band energy of a finite record: the mean square of `x` in each 1/3-octave band with
//! rectangular band edges, from one FFT of the whole record without a window (Parseval:
//! (1/N)·Σx² = Σ_k |X_k|²/N²; the one-sided band share is Σ_{f1 < f_k ≤ f2} 2|X_k|²/N²).
//!
//! This is the band definition of the model (`model::passage::band_levels_of`: the lines of a
//! periodic record inside the band edges), so a measured pass-by read this way compares with a
//! predicted one without a method bias. The alternatives measured on the bundled synthetic
//! recording read high against it: one Hann window over the event weights the middle of the
//! window by up to 1/⟨w²⟩ = 2.67 (≈ +1.1 dB on a centred pass-by), and the IEC filter bank's
//! skirts take in the neighbouring bands of a spectrum that rises with frequency (+0.08 to
//! +0.94 dB per band, +0.44 dB on average over 6.3–50 Hz at 36 m). Leakage of the rectangular
//! window comes only from the truncation at the record's ends, small when the record starts
//! and ends in the quiet pre- and post-roll of a pass-by. Pure; no IO.

use super::octave::Band;
use rustfft::{num_complex::Complex, FftPlanner};

/// One band of [`band_mean_squares`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandEnergy {
    pub band: Band,
    /// Mean square of the record in the band, (unit of x)².
    pub mean_square: f64,
    /// FFT bins inside the band (resolution: the bin spacing is fs/N).
    pub bins: usize,
}

/// The band mean squares of `x` (sampled at `fs_hz`) for `bands`; bands above Nyquist get
/// 0 bins. The record's mean is removed first (a DC offset would leak into the lowest bands).
pub fn band_mean_squares(x: &[f32], fs_hz: f64, bands: &[Band]) -> Vec<BandEnergy> {
    let n = x.len();
    if n < 2 || fs_hz.is_nan() || fs_hz <= 0.0 {
        return bands.iter().map(|&band| BandEnergy { band, mean_square: 0.0, bins: 0 }).collect();
    }
    let mean = x.iter().map(|v| f64::from(*v)).sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> =
        x.iter().map(|v| Complex::new(f64::from(*v) - mean, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(n).process(&mut buf);
    let df = fs_hz / n as f64;
    let nn = (n as f64) * (n as f64);
    bands
        .iter()
        .map(|&band| {
            // bins k with lower < k·df ≤ upper, 1 ≤ k ≤ n/2
            let k_lo = ((band.lower_hz / df).floor() as usize + 1).max(1);
            let k_hi = ((band.upper_hz / df).floor() as usize).min(n / 2);
            let mut ms = 0.0;
            let mut bins = 0;
            for (k, c) in buf.iter().enumerate().take(k_hi + 1).skip(k_lo) {
                // the Nyquist bin of an even record has no mirror
                let w = if 2 * k == n { 1.0 } else { 2.0 };
                ms += w * c.norm_sqr() / nn;
                bins += 1;
            }
            BandEnergy { band, mean_square: ms, bins }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsp::octave::bands;

    #[test]
    fn tones_land_in_their_bands_with_their_mean_square() {
        let fs = 1024.0;
        let n = 16384;
        // amplitudes 1 at 8 Hz and 0.1 at 31 Hz (exact bins: df = 1/16 Hz), plus a DC offset
        let x: Vec<f32> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                (3.0 + (std::f64::consts::TAU * 8.0 * t).sin()
                    + 0.1 * (std::f64::consts::TAU * 31.0 * t).cos()) as f32
            })
            .collect();
        let b = bands(8, 17);
        let e = band_mean_squares(&x, fs, &b);
        for be in &e {
            let want = if be.band.nominal_hz == 8.0 {
                0.5
            } else if be.band.nominal_hz == 31.5 {
                0.005
            } else {
                0.0
            };
            assert!((be.mean_square - want).abs() < 1e-6, "{:?}: {}", be.band, be.mean_square);
            assert!(be.bins > 0);
        }
        // Parseval over all bands together equals the AC mean square
        let all = band_mean_squares(&x, fs, &bands(-30, 27));
        let total: f64 = all.iter().map(|b| b.mean_square).sum();
        assert!((total - 0.505).abs() < 1e-6, "{total}");
    }

    #[test]
    fn short_or_empty_records_give_zero_bins() {
        let b = bands(8, 9);
        assert!(band_mean_squares(&[], 1024.0, &b).iter().all(|e| e.bins == 0));
        let e = band_mean_squares(&[1.0; 64], 1024.0, &bands(30, 30));
        assert_eq!(e[0].bins, 0, "1 kHz is above the 512 Hz Nyquist: {e:?}");
    }
}
