//! Welch power spectral density on `realfft` (reference §2.2).
//!
//! Owns the FFT plan, the window and all scratch buffers of one window length, so that analysing
//! a segment allocates nothing. Scaling is the one-sided PSD
//! G\[k\] = 2|X\[k\]|²/(fs·S2) in (m/s²)²/Hz with X\[k\] = Σ x\[n\]·w\[n\]·e^(−j2πkn/N), DC and Nyquist
//! not doubled, averaged over segments (Welch; Hann with 50 % overlap by default, the customary
//! choice). Σ_k G\[k\]·Δf is then the mean square of the windowed signal divided by mean(w²)
//! (Parseval). This file does not aggregate bins into bands ([`super::bandmap`] does) and never
//! converts to dB (that happens only after averaging, in the callers).
//!
//! **Precision.** The FFT runs in f32 (the input is f32 m/s² anyway): its relative rounding error
//! (~1e-7 per bin, i.e. ~−140 dB) is far below any band level of interest. Windowed sums and the
//! PSD accumulator are f64. The segment mean is removed by default ([`Detrend::Mean`]) so that a
//! gravity offset on the z axis (9.81 m/s²) does not leak through the Hann side lobes into the
//! lowest bins or cost f32 dynamic range.
//!
//! **Short records.** A record shorter than the window is an error
//! ([`DspError::WindowLongerThanRecord`]) naming both lengths: zero-padding would silently
//! change the scaling and the resolution, so the caller ([`super::analyze`]) chooses a shorter
//! window explicitly instead.

use super::window::{HannForm, Window};
use super::{check_finite, check_fs, DspError};
use num_complex::Complex;
use realfft::RealToComplex;
use std::sync::Arc;

/// What is removed from each segment before windowing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Detrend {
    /// Nothing (the exact Parseval form of reference §2.2).
    None,
    /// The segment mean (default: keeps a DC/gravity offset out of bins 1–2).
    #[default]
    Mean,
}

/// Options of a [`WelchAnalyzer`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WelchOptions {
    /// Fractional overlap of consecutive segments in [0, 1); 0.5 is the customary Hann choice
    /// (it makes the sum of shifted Hann windows flat, so every sample is weighted equally).
    pub overlap: f64,
    pub window: HannForm,
    pub detrend: Detrend,
}

impl Default for WelchOptions {
    fn default() -> Self {
        WelchOptions { overlap: 0.5, window: HannForm::Periodic, detrend: Detrend::Mean }
    }
}

/// An averaged one-sided PSD.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Sample rate, Hz.
    pub fs: f64,
    /// Window (FFT) length, samples.
    pub nfft: usize,
    /// G\[k\], (m/s²)²/Hz, k = 0…nfft/2 at f_k = k·fs/nfft.
    pub g: Vec<f64>,
    /// Number of segments averaged.
    pub segments: usize,
}

impl Psd {
    /// Bin spacing Δf = fs/nfft, Hz.
    pub fn df(&self) -> f64 {
        self.fs / self.nfft as f64
    }
    /// Centre frequency of bin k, Hz.
    pub fn freq(&self, k: usize) -> f64 {
        k as f64 * self.df()
    }
    /// Σ G\[k\]·Δf, (m/s²)².
    pub fn total_mean_square(&self) -> f64 {
        self.g.iter().sum::<f64>() * self.df()
    }
}

/// Welch PSD analyser for one window length; reuse it across records.
pub struct WelchAnalyzer {
    fs: f64,
    nfft: usize,
    hop: usize,
    detrend: Detrend,
    fft: Arc<dyn RealToComplex<f32>>,
    window: Vec<f32>,
    s2: f64,
    input: Vec<f32>,
    output: Vec<Complex<f32>>,
    scratch: Vec<Complex<f32>>,
    /// Σ over segments of |X\[k\]|².
    acc: Vec<f64>,
    segments: usize,
}

impl std::fmt::Debug for WelchAnalyzer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WelchAnalyzer")
            .field("fs", &self.fs)
            .field("nfft", &self.nfft)
            .field("hop", &self.hop)
            .field("segments", &self.segments)
            .finish()
    }
}

impl WelchAnalyzer {
    /// Analyser for windows of `nfft` samples (even, ≥ 2) at `fs` Hz with the default options.
    pub fn new(fs: f64, nfft: usize) -> Result<WelchAnalyzer, DspError> {
        Self::with_options(fs, nfft, WelchOptions::default())
    }

    /// Analyser with explicit options.
    pub fn with_options(
        fs: f64,
        nfft: usize,
        opts: WelchOptions,
    ) -> Result<WelchAnalyzer, DspError> {
        check_fs(fs)?;
        if nfft < 2 || nfft % 2 != 0 {
            return Err(DspError::BadWindowLength { len: nfft });
        }
        if !(0.0..1.0).contains(&opts.overlap) {
            return Err(DspError::BadOverlap { overlap: opts.overlap });
        }
        let hop = ((nfft as f64 * (1.0 - opts.overlap)).round() as usize).clamp(1, nfft);
        let w = Window::hann(nfft, opts.window)?;
        let fft = super::plans::forward_f32(nfft);
        let input = fft.make_input_vec();
        let output = fft.make_output_vec();
        let scratch = fft.make_scratch_vec();
        Ok(WelchAnalyzer {
            fs,
            nfft,
            hop,
            detrend: opts.detrend,
            window: w.coeffs_f32(),
            s2: w.s2,
            acc: vec![0.0; output.len()],
            fft,
            input,
            output,
            scratch,
            segments: 0,
        })
    }

    pub fn fs(&self) -> f64 {
        self.fs
    }
    pub fn nfft(&self) -> usize {
        self.nfft
    }
    /// Segment hop, samples.
    pub fn hop(&self) -> usize {
        self.hop
    }
    /// Number of one-sided bins, nfft/2 + 1.
    pub fn n_bins(&self) -> usize {
        self.acc.len()
    }
    /// Δf = fs/nfft, Hz.
    pub fn df(&self) -> f64 {
        self.fs / self.nfft as f64
    }
    /// Segments averaged since the last [`reset`](Self::reset).
    pub fn segments(&self) -> usize {
        self.segments
    }
    /// Number of whole segments in a record of `len` samples (0 if shorter than the window).
    pub fn segment_count(&self, len: usize) -> usize {
        if len < self.nfft {
            0
        } else {
            1 + (len - self.nfft) / self.hop
        }
    }
    /// Forgets the accumulated segments.
    pub fn reset(&mut self) {
        self.acc.iter_mut().for_each(|a| *a = 0.0);
        self.segments = 0;
    }

    /// Adds one segment of exactly `nfft` samples (m/s²) to the average.
    pub fn add_segment(&mut self, seg: &[f32]) -> Result<(), DspError> {
        if seg.len() != self.nfft {
            return Err(DspError::WindowLongerThanRecord { window: self.nfft, record: seg.len() });
        }
        check_finite(seg)?;
        self.add_segment_unchecked(seg)
    }

    /// The hot path: finiteness was checked by the caller (a wrong length is still an error).
    pub(crate) fn add_segment_unchecked(&mut self, seg: &[f32]) -> Result<(), DspError> {
        if seg.len() != self.nfft {
            return Err(DspError::WindowLongerThanRecord { window: self.nfft, record: seg.len() });
        }
        let mean = match self.detrend {
            Detrend::None => 0.0f32,
            Detrend::Mean => {
                (seg.iter().map(|&v| f64::from(v)).sum::<f64>() / self.nfft as f64) as f32
            }
        };
        for ((i, &s), &w) in self.input.iter_mut().zip(seg).zip(&self.window) {
            *i = (s - mean) * w;
        }
        self.fft
            .process_with_scratch(&mut self.input, &mut self.output, &mut self.scratch)
            .map_err(|e| DspError::Fft(e.to_string()))?;
        for (a, x) in self.acc.iter_mut().zip(&self.output) {
            *a += f64::from(x.re * x.re + x.im * x.im);
        }
        self.segments += 1;
        Ok(())
    }

    /// Adds every whole segment of `x` (hop = nfft·(1 − overlap)); returns the number added.
    /// Trailing samples that do not fill a segment are ignored.
    pub fn add_record(&mut self, x: &[f32]) -> Result<usize, DspError> {
        if x.len() < self.nfft {
            return Err(DspError::WindowLongerThanRecord { window: self.nfft, record: x.len() });
        }
        check_finite(x)?;
        let count = self.segment_count(x.len());
        for s in 0..count {
            let start = s * self.hop;
            self.add_segment_unchecked(&x[start..start + self.nfft])?;
        }
        Ok(count)
    }

    /// Writes the averaged PSD G\[k\], (m/s²)²/Hz, into `out` (length [`n_bins`](Self::n_bins)).
    /// With no segments the output is all zeros.
    pub fn psd_into(&self, out: &mut [f64]) {
        let segs = self.segments.max(1) as f64;
        let scale = 2.0 / (self.fs * self.s2 * segs);
        let last = self.acc.len() - 1;
        for (k, (o, &a)) in out.iter_mut().zip(&self.acc).enumerate() {
            // DC and Nyquist have no negative-frequency twin: not doubled.
            let s = if k == 0 || k == last { 0.5 * scale } else { scale };
            *o = a * s;
        }
    }

    /// The averaged PSD.
    pub fn psd(&self) -> Psd {
        let mut g = vec![0.0; self.n_bins()];
        self.psd_into(&mut g);
        Psd { fs: self.fs, nfft: self.nfft, g, segments: self.segments }
    }
}

/// Averaged PSD of a whole record for a window of `nfft` samples (default options, overlap
/// `overlap`). Errors if the record is shorter than the window or holds a non-finite sample.
pub fn welch_psd(x: &[f32], fs: f64, nfft: usize, overlap: f64) -> Result<Psd, DspError> {
    let mut w =
        WelchAnalyzer::with_options(fs, nfft, WelchOptions { overlap, ..Default::default() })?;
    w.add_record(x)?;
    Ok(w.psd())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn noise(n: usize, seed: u64) -> Vec<f32> {
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| r.gen_range(-1.0f32..1.0)).collect()
    }

    /// Parseval, reference §2.2: Σ G·Δf = mean((x·w)²)/mean(w²), per segment and averaged.
    #[test]
    fn parseval_on_white_noise() {
        let fs = 1024.0;
        let nfft = 4096;
        let x = noise(3 * nfft, 7);
        let opts = WelchOptions { detrend: Detrend::None, ..Default::default() };
        let mut wa = WelchAnalyzer::with_options(fs, nfft, opts).unwrap();
        let segs = wa.add_record(&x).unwrap();
        assert_eq!(segs, 5);
        let w = Window::hann(nfft, HannForm::Periodic).unwrap();
        let mut want = 0.0;
        for s in 0..segs {
            let seg = &x[s * 2048..s * 2048 + nfft];
            let ms: f64 =
                seg.iter().zip(w.coeffs()).map(|(&v, &c)| (f64::from(v) * c).powi(2)).sum::<f64>()
                    / nfft as f64;
            want += ms / w.mean_square();
        }
        want /= segs as f64;
        let got = wa.psd().total_mean_square();
        assert!(((got - want) / want).abs() < 1e-5, "{got} vs {want}");
        // and it is close to the variance of U(−1,1) = 1/3 (statistical, loose)
        assert!((got - 1.0 / 3.0).abs() < 0.02, "{got}");
    }

    #[test]
    fn tone_amplitude_on_a_bin() {
        // unit sine on bin 100: PSD peak·Δf·ENBW... the band of ±2 bins holds A²/2
        let (fs, nfft) = (1024.0, 1024);
        let x: Vec<f32> = (0..nfft)
            .map(|n| (2.0 * std::f64::consts::PI * 100.0 * n as f64 / fs).sin() as f32)
            .collect();
        let p = welch_psd(&x, fs, nfft, 0.5).unwrap();
        let ms: f64 = p.g[98..=102].iter().sum::<f64>() * p.df();
        assert!((ms - 0.5).abs() < 1e-5, "{ms}");
        // the centre bin alone holds ms/ENBW·(1 − …): Hann bin 100 holds 2/3 of the energy
        assert!((p.g[100] * p.df() - 0.5 / 1.5).abs() < 1e-5, "{}", p.g[100]);
    }

    #[test]
    fn errors_name_the_problem() {
        let x = vec![0.0f32; 100];
        assert_eq!(
            welch_psd(&x, 1024.0, 128, 0.5),
            Err(DspError::WindowLongerThanRecord { window: 128, record: 100 })
        );
        assert_eq!(welch_psd(&x, 0.0, 64, 0.5), Err(DspError::BadSampleRate { fs: 0.0 }));
        assert_eq!(welch_psd(&x, 1024.0, 64, 1.0), Err(DspError::BadOverlap { overlap: 1.0 }));
        let mut y = x.clone();
        y[42] = f32::NAN;
        assert_eq!(welch_psd(&y, 1024.0, 64, 0.5), Err(DspError::NonFinite { index: 42 }));
    }

    #[test]
    fn mean_removal_keeps_gravity_out() {
        let (fs, nfft) = (1024.0, 1024);
        let x: Vec<f32> = noise(nfft, 3).iter().map(|v| v * 1e-3 + 9.81).collect();
        let p = welch_psd(&x, fs, nfft, 0.5).unwrap();
        // bin 0–1 would hold ~96 (m/s²)² without detrending
        assert!(p.g[0] * p.df() < 1e-6 && p.g[1] * p.df() < 1e-6, "{} {}", p.g[0], p.g[1]);
    }
}
