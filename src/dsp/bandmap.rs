//! Precomputed bin→band weights for one (fs, nfft, band list) (reference §2.2–2.3).
//!
//! Owns the aggregation of a one-sided PSD into 1/3-octave band mean squares. The weights are
//! computed **once per window length** and reused for every segment or record. Edge bins are
//! weighted **fractionally**: bin k stands for the interval [f_k − Δf/2, f_k + Δf/2] and its weight
//! in band [f1, f2] is the fraction of that interval inside the band. The band mean square is
//! a² = Σ_k w_bk·G\[k\]·Δf. Contiguous bands share their edges, so their weights sum to 1 for
//! every bin they cover: band energy is conserved (tested by proptest).
//!
//! Fractional weighting removes the bin-quantisation jumps of a brick-wall sum
//! (f1 < f_k ≤ f2, reference §1.3), but it cannot create resolution: a band is only
//! [`resolved`](BandMap::resolved) when **f2 − f1 ≥ 4·Δf**, i.e. it holds at least 4 bins, the
//! width of the Hann main lobe (±2 bins), so that a tone anywhere near f_m keeps its main lobe
//! inside the band. At fs = 1024 Hz and 8 s windows (Δf = 0.125 Hz) that is n ≥ 4 (2.5 Hz).
//!
//! **Velocity.** Each bin is divided by (2πf_k)² before the band sum, which is exact for any
//! spectrum shape, unlike a_band/(2πf_m). DC (k = 0) is excluded; any other bin below the band
//! has zero weight, so near-DC drift never enters (the cut-off is f1 − Δf/2 of each band).
//!
//! **The +1.76 dB pitfall.** Summing squares of the *amplitude*-scaled spectrum (2|X|/S1) over a
//! band over-reads broadband or leaked power by the Hann ENBW, 10·lg 1.5 = +1.76 dB. The PSD here
//! is energy-scaled (÷S2), which is right for band sums; amplitude scaling is only for reading a
//! tone's peak (tested below).

use super::{Band, DspError};

/// Fractional bin weights for a list of bands at one (fs, nfft).
#[derive(Debug, Clone, PartialEq)]
pub struct BandMap {
    bands: Vec<Band>,
    fs: f64,
    nfft: usize,
    /// Per band: first bin and the range into `weights`/`vel_weights`.
    spans: Vec<(usize, usize, usize)>,
    /// w_bk·Δf, flattened.
    weights: Vec<f64>,
    /// w_bk·Δf/(2πf_k)², flattened (0 at DC).
    vel_weights: Vec<f64>,
    resolved: Vec<bool>,
}

/// Minimum number of bins (bandwidth/Δf) for a band to count as resolved: the Hann main lobe.
pub const MIN_BINS_RESOLVED: f64 = 4.0;

/// Fraction of [lo, hi] (length `df`) inside [f1, f2].
fn overlap_fraction(lo: f64, hi: f64, f1: f64, f2: f64, df: f64) -> f64 {
    ((hi.min(f2) - lo.max(f1)) / df).max(0.0)
}

impl BandMap {
    /// Weights for `bands` at sample rate `fs` (Hz) and FFT length `nfft`. Every band's upper
    /// edge must lie at or below the Nyquist frequency.
    pub fn new(fs: f64, nfft: usize, bands: &[Band]) -> Result<BandMap, DspError> {
        super::check_fs(fs)?;
        if nfft < 2 || nfft % 2 != 0 {
            return Err(DspError::BadWindowLength { len: nfft });
        }
        let nyquist = fs / 2.0;
        let df = fs / nfft as f64;
        let n_bins = nfft / 2 + 1;
        let mut spans = Vec::with_capacity(bands.len());
        let mut weights = Vec::new();
        let mut vel_weights = Vec::new();
        let mut resolved = Vec::with_capacity(bands.len());
        for b in bands {
            if b.upper_hz > nyquist {
                return Err(DspError::BandAboveNyquist { n: b.n, f2: b.upper_hz, nyquist });
            }
            // bins whose interval [f_k ± Δf/2] can touch [f1, f2]
            let k_lo = ((b.lower_hz / df - 0.5).floor().max(0.0)) as usize;
            let k_hi = (((b.upper_hz / df + 0.5).ceil()) as usize).min(n_bins - 1);
            let start = weights.len();
            for k in k_lo..=k_hi {
                let fk = k as f64 * df;
                let w = overlap_fraction(fk - 0.5 * df, fk + 0.5 * df, b.lower_hz, b.upper_hz, df);
                weights.push(w * df);
                let omega = 2.0 * std::f64::consts::PI * fk;
                vel_weights.push(if k == 0 { 0.0 } else { w * df / (omega * omega) });
            }
            spans.push((k_lo, start, weights.len()));
            resolved.push(b.width_hz() >= MIN_BINS_RESOLVED * df);
        }
        Ok(BandMap { bands: bands.to_vec(), fs, nfft, spans, weights, vel_weights, resolved })
    }

    pub fn bands(&self) -> &[Band] {
        &self.bands
    }
    pub fn fs(&self) -> f64 {
        self.fs
    }
    pub fn nfft(&self) -> usize {
        self.nfft
    }
    /// Per band: at least [`MIN_BINS_RESOLVED`] bins wide.
    pub fn resolved(&self) -> &[bool] {
        &self.resolved
    }
    /// Fractional weight w_bk of bin `k` in band index `b` (0 outside its span).
    pub fn weight(&self, b: usize, k: usize) -> f64 {
        let (k0, s, e) = self.spans[b];
        if k < k0 || k - k0 >= e - s {
            0.0
        } else {
            self.weights[s + k - k0] * self.nfft as f64 / self.fs
        }
    }

    fn sum_into(&self, w: &[f64], g: &[f64], out: &mut [f64]) {
        for (o, &(k0, s, e)) in out.iter_mut().zip(&self.spans) {
            *o = w[s..e].iter().zip(&g[k0..k0 + (e - s)]).map(|(a, b)| a * b).sum();
        }
    }

    /// Band mean squares of acceleration a² = Σ w_bk·G\[k\]·Δf, (m/s²)², from a one-sided PSD `g`
    /// of this map's nfft. `out` has one entry per band.
    ///
    /// # Panics
    /// If `g` is shorter than nfft/2 + 1 or `out` shorter than the band list.
    pub fn accel_mean_square_into(&self, g: &[f64], out: &mut [f64]) {
        self.sum_into(&self.weights, g, out);
    }
    /// Band mean squares of velocity, (m/s)², bin-wise ÷(2πf_k)², DC excluded.
    ///
    /// # Panics
    /// As [`accel_mean_square_into`](Self::accel_mean_square_into).
    pub fn velocity_mean_square_into(&self, g: &[f64], out: &mut [f64]) {
        self.sum_into(&self.vel_weights, g, out);
    }
    /// Allocating form of [`accel_mean_square_into`](Self::accel_mean_square_into).
    pub fn accel_mean_square(&self, g: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.bands.len()];
        self.accel_mean_square_into(g, &mut out);
        out
    }
    /// Allocating form of [`velocity_mean_square_into`](Self::velocity_mean_square_into).
    pub fn velocity_mean_square(&self, g: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.bands.len()];
        self.velocity_mean_square_into(g, &mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsp::octave::bands;
    use crate::dsp::spectrum::welch_psd;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    fn sine(f: f64, fs: f64, n: usize) -> Vec<f32> {
        (0..n).map(|i| (2.0 * PI * f * i as f64 / fs).sin() as f32).collect()
    }
    fn db(ms: f64) -> f64 {
        10.0 * (ms / 1e-12).log10()
    }

    /// reference §9.4: unit sine at f_m, N = 8192, fs = 1024 → 116.990 dB for n ≥ 5.
    #[test]
    fn unit_sine_band_level() {
        let (fs, nfft) = (1024.0, 8192);
        let bl = bands(0, 26);
        let map = BandMap::new(fs, nfft, &bl).unwrap();
        let mut worst: f64 = 0.0;
        for (i, b) in bl.iter().enumerate() {
            let p = welch_psd(&sine(b.center_hz, fs, nfft), fs, nfft, 0.5).unwrap();
            let ms = map.accel_mean_square(&p.g);
            let err = db(ms[i]) - 116.990;
            if b.n >= 5 {
                assert!(err.abs() < 0.01, "n={} {:.4} dB", b.n, db(ms[i]));
                assert!(map.resolved()[i], "n={}", b.n);
                worst = worst.max(err.abs());
            }
            if b.n == 0 {
                // a single-bin band: not resolved, and it reads low (fractional: −0.92 dB)
                assert!(!map.resolved()[i]);
                eprintln!("unit sine at 1 Hz (unresolved single-bin band): {err:+.3} dB");
                assert!(err < -0.5 && err > -1.8, "1 Hz band reads {err} dB");
            }
        }
        eprintln!("unit sine, n = 5..=26: worst band-level error {worst:.5} dB");
        assert!(worst < 0.01, "{worst}");
    }

    /// The +1.76 dB pitfall: squares of amplitude-scaled bins over-read by 10·lg(ENBW).
    #[test]
    fn amplitude_scaled_squares_over_read() {
        let (fs, nfft) = (1024.0, 8192);
        let b = crate::dsp::Band::new(15);
        let x = sine(b.center_hz, fs, nfft);
        let w = crate::dsp::Window::hann(nfft, crate::dsp::HannForm::Periodic).unwrap();
        let mut buf: Vec<f64> = x.iter().zip(w.coeffs()).map(|(&v, &c)| f64::from(v) * c).collect();
        let fft = realfft::RealFftPlanner::<f64>::new().plan_fft_forward(nfft);
        let mut spec = fft.make_output_vec();
        fft.process(&mut buf, &mut spec).unwrap();
        let df = fs / nfft as f64;
        let (mut amp, mut energy) = (0.0, 0.0);
        for (k, x) in spec.iter().enumerate() {
            let f = k as f64 * df;
            if f > b.lower_hz && f <= b.upper_hz {
                amp += (2.0 * x.norm() / w.s1).powi(2) / 2.0;
                energy += 2.0 * x.norm_sqr() / (nfft as f64 * w.s2);
            }
        }
        assert!((db(energy) - 116.990).abs() < 0.01, "{}", db(energy));
        eprintln!("amplitude-scaled squares over-read by {:+.4} dB", db(amp) - db(energy));
        assert!((db(amp) - db(energy) - 1.7609).abs() < 0.001, "{}", db(amp) - db(energy));
    }

    #[test]
    fn velocity_of_a_tone() {
        let (fs, nfft) = (1024.0, 8192);
        let bl = bands(10, 20);
        let map = BandMap::new(fs, nfft, &bl).unwrap();
        let p = welch_psd(&sine(10.0, fs, nfft), fs, nfft, 0.5).unwrap();
        let v = map.velocity_mean_square(&p.g)[0].sqrt();
        let want = std::f64::consts::FRAC_1_SQRT_2 / (2.0 * PI * 10.0);
        assert!((20.0 * (v / want).log10()).abs() < 0.01, "{v} vs {want}");
    }

    #[test]
    fn band_above_nyquist_is_an_error() {
        let e = BandMap::new(512.0, 1024, &bands(20, 24)).unwrap_err();
        assert!(matches!(e, DspError::BandAboveNyquist { n: 24, .. }), "{e:?}");
    }

    proptest! {
        /// reference §9.5: contiguous bands conserve energy of the covered bins.
        #[test]
        fn contiguous_bands_conserve_energy(
            seed in 0u64..1000, n_lo in -3i32..15, count in 1i32..10, log2n in 8u32..14,
        ) {
            use rand::{Rng, SeedableRng};
            let fs = 1024.0;
            let nfft = 1usize << log2n;
            let df = fs / nfft as f64;
            let bl = bands(n_lo, n_lo + count);
            let map = BandMap::new(fs, nfft, &bl).unwrap();
            let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let g: Vec<f64> = (0..=nfft / 2).map(|_| r.gen_range(0.0..1.0)).collect();
            let total: f64 = map.accel_mean_square(&g).iter().sum();
            let (f1, f2) = (bl[0].lower_hz, bl[bl.len() - 1].upper_hz);
            // independent: whole bins inside [f1, f2] plus the two partial edge bins
            let mut want = 0.0;
            for (k, gk) in g.iter().enumerate() {
                let (lo, hi) = ((k as f64 - 0.5) * df, (k as f64 + 0.5) * df);
                let frac = if lo >= f1 && hi <= f2 {
                    1.0
                } else if hi <= f1 || lo >= f2 {
                    0.0
                } else {
                    (hi.min(f2) - lo.max(f1)) / df
                };
                want += frac * gk * df;
            }
            prop_assert!(((total - want) / want).abs() < 1e-12, "{} vs {}", total, want);
        }
    }
}
