//! The Hann window and its scaling constants (reference §2.1).
//!
//! Owns window coefficients and the sums S1 = Σw, S2 = Σw² that every spectral scaling in
//! [`super::spectrum`] uses. The default is the **periodic** ("DFT-even") Hann,
//! w\[n\] = 0.5 − 0.5·cos(2πn/N), n = 0…N−1, whose constants are exact for every N: coherent gain
//! S1/N = 0.5, S2/N = 0.375, ENBW = N·S2/S1² = 1.5 bins. The reference paper's Eq. 19 is the
//! **symmetric** form 0.5 − 0.5·cos(2πn/(N−1)) (as `numpy.hanning`); at N = 1024 its ENBW is
//! 1.501466 bins, a 0.004 dB difference, so it is offered as [`HannForm::Symmetric`] but not used
//! by default. This file does not apply the window; the analysers do.

/// Coherent gain S1/N of the periodic Hann window (amplitude correction 2.0, +6.02 dB).
pub const HANN_COHERENT_GAIN: f64 = 0.5;
/// S2/N of the periodic Hann window (energy correction √(8/3), +4.26 dB).
pub const HANN_S2_OVER_N: f64 = 0.375;
/// Equivalent noise bandwidth of the periodic Hann window, bins (+1.76 dB).
pub const HANN_ENBW_BINS: f64 = 1.5;

/// Which Hann formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HannForm {
    /// w\[n\] = 0.5 − 0.5·cos(2πn/N): DFT-even, exact constants; metrovib's default.
    #[default]
    Periodic,
    /// w\[n\] = 0.5 − 0.5·cos(2πn/(N−1)): the reference paper's Eq. 19 (`numpy.hanning`).
    Symmetric,
}

/// A Hann window of fixed length with its sums.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    coeffs: Vec<f64>,
    /// S1 = Σ w\[n\].
    pub s1: f64,
    /// S2 = Σ w\[n\]².
    pub s2: f64,
    pub form: HannForm,
}

impl Window {
    /// A Hann window of `len` samples. `len` must be ≥ 2.
    pub fn hann(len: usize, form: HannForm) -> Result<Window, super::DspError> {
        if len < 2 {
            return Err(super::DspError::BadWindowLength { len });
        }
        let denom = match form {
            HannForm::Periodic => len as f64,
            HannForm::Symmetric => (len - 1) as f64,
        };
        let coeffs: Vec<f64> = (0..len)
            .map(|n| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * n as f64 / denom).cos())
            .collect();
        let s1 = coeffs.iter().sum();
        let s2 = coeffs.iter().map(|w| w * w).sum();
        Ok(Window { coeffs, s1, s2, form })
    }
    /// The coefficients.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }
    /// The coefficients as f32 (for the f32 FFT hot path).
    pub fn coeffs_f32(&self) -> Vec<f32> {
        self.coeffs.iter().map(|&w| w as f32).collect()
    }
    pub fn len(&self) -> usize {
        self.coeffs.len()
    }
    pub fn is_empty(&self) -> bool {
        self.coeffs.is_empty()
    }
    /// Coherent gain S1/N (0.5 for the periodic Hann).
    pub fn coherent_gain(&self) -> f64 {
        self.s1 / self.len() as f64
    }
    /// S2/N, the mean square of the window (0.375 for the periodic Hann).
    pub fn mean_square(&self) -> f64 {
        self.s2 / self.len() as f64
    }
    /// Equivalent noise bandwidth N·S2/S1², bins (1.5 for the periodic Hann).
    pub fn enbw_bins(&self) -> f64 {
        self.len() as f64 * self.s2 / (self.s1 * self.s1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn periodic_hann_constants_are_exact() {
        for n in [8usize, 1000, 1024, 8192] {
            let w = Window::hann(n, HannForm::Periodic).unwrap();
            assert!((w.coherent_gain() - HANN_COHERENT_GAIN).abs() < 1e-12, "n={n}");
            assert!((w.mean_square() - HANN_S2_OVER_N).abs() < 1e-12, "n={n}");
            assert!((w.enbw_bins() - HANN_ENBW_BINS).abs() < 1e-12, "n={n}");
            assert_eq!(w.coeffs()[0], 0.0);
            assert!((w.coeffs()[n / 2] - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn symmetric_hann_matches_reference_numbers() {
        // reference §2.1: at N = 1024, coherent gain 0.499512 and ENBW 1.501466
        let w = Window::hann(1024, HannForm::Symmetric).unwrap();
        assert!((w.coherent_gain() - 0.499512).abs() < 1e-6, "{}", w.coherent_gain());
        assert!((w.enbw_bins() - 1.501466).abs() < 1e-6, "{}", w.enbw_bins());
        assert_eq!(w.coeffs()[1023], 0.0);
    }

    #[test]
    fn too_short_is_an_error() {
        assert_eq!(
            Window::hann(1, HannForm::Periodic),
            Err(crate::dsp::DspError::BadWindowLength { len: 1 })
        );
    }
}
