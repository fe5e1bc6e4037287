//! The ambient background of a simulated recording: stationary Gaussian noise whose spectrum
//! follows a documented 1/3-octave target shape (urban ground background) plus a white sensor
//! noise floor, continuous over any length and reproducible from a seed.
//!
//! **Target shape** (band level in dB re 1 µm/s² per 1/3-octave band, vertical and lateral
//! alike, at the default `level_10hz_db` = 42 dB; a different level shifts the whole curve):
//!
//! | f, Hz | 0.25 | 0.5 | 1 | 2 | 4 | 8 | 16 | 31.5 | 63 | 100 | 200 | 400 |
//! |---|---|---|---|---|---|---|---|---|---|---|---|---|
//! | dB | 40 | 52 | 52 | 48 | 44 | 42 | 42 | 44 | 44 | 42 | 38 | 32 |
//!
//! i.e. 42–52 dB over 1–100 Hz (within the usual 40–55 dB of urban sites), rising towards low
//! frequency (microseisms, distant traffic), a broad road-traffic hump at 30–60 Hz, falling above
//! 100 Hz, and below 0.5 Hz the sensor's high-pass (Lance AS0130: 0.5–1000 Hz). Levels between
//! anchors are linear in lg f; beyond the last anchors the end slopes continue. The one-sided
//! PSD is G(f) = 10^(L(f)/10)·(1 µm/s²)² / B(f), B(f) = f·(10^0.05 − 10^−0.05) the 1/3-octave
//! bandwidth at f, so the band integral of G reproduces L where L is smooth.
//! **Sensor floor**: white, `sensor_noise_m_s2_rt_hz` = 5 µm/s²/√Hz (≈ 0.5 µg/√Hz, a
//! seismic-grade piezoelectric accelerometer): 27.6 dB in the 100 Hz band.
//!
//! **Synthesis**: segments of S samples (2^16 at 1024 Hz, 64 s), each an independent periodic
//! Gaussian realisation (random complex Gaussian Fourier coefficients with variance G(f_k)Δf),
//! overlapped by S/2 with the window sin(π(j + ½)/S): at every sample the two squared windows
//! sum to 1, so the variance and the spectrum are stationary (the window smears the spectrum by
//! ~2/S·fs = 0.03 Hz, far below the 0.23 Hz width of the 1 Hz band). Segment k of stream
//! (receiver, axis) uses its own ChaCha8 stream, so the noise does not depend on the length
//! generated. Independent between receivers and axes (real background is partly coherent at
//! low frequency; not modelled).

use super::rng::{self, TAG_AMBIENT};
use super::{invalid, SimError};
use crate::model::C64;
use realfft::{ComplexToReal, RealFftPlanner};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::f64::consts::PI;
use std::sync::Arc;

/// The anchors of the default shape: (f Hz, band level dB re 1 µm/s²) at level_10hz_db = 42.
pub const SHAPE_ANCHORS: [(f64, f64); 12] = [
    (0.25, 40.0),
    (0.5, 52.0),
    (1.0, 52.0),
    (2.0, 48.0),
    (4.0, 44.0),
    (8.0, 42.0),
    (16.0, 42.0),
    (31.5, 44.0),
    (63.0, 44.0),
    (100.0, 42.0),
    (200.0, 38.0),
    (400.0, 32.0),
];
/// The shape's level at 10 Hz, dB.
pub const SHAPE_LEVEL_10HZ_DB: f64 = 42.0;
/// 1/3-octave bandwidth factor: B(f) = f·(10^0.05 − 10^−0.05).
pub const THIRD_OCTAVE_WIDTH: f64 = 0.231_619_794_9;

/// What the ambient looks like.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AmbientSpec {
    /// Band level of the background at 10 Hz, dB re 1 µm/s² (shifts the whole shape).
    pub level_10hz_db: f64,
    /// White sensor noise density, m/s²/√Hz (0 for none).
    pub sensor_noise_m_s2_rt_hz: f64,
}

impl Default for AmbientSpec {
    fn default() -> Self {
        AmbientSpec { level_10hz_db: SHAPE_LEVEL_10HZ_DB, sensor_noise_m_s2_rt_hz: 5e-6 }
    }
}

impl AmbientSpec {
    pub fn check(&self) -> Result<(), SimError> {
        if !self.level_10hz_db.is_finite() || self.level_10hz_db > 120.0 {
            return Err(invalid(
                "--ambient-db",
                format!("{} must be finite and ≤ 120 dB", self.level_10hz_db),
            ));
        }
        if !(self.sensor_noise_m_s2_rt_hz.is_finite() && self.sensor_noise_m_s2_rt_hz >= 0.0) {
            return Err(invalid("--sensor-noise", "must be ≥ 0"));
        }
        Ok(())
    }

    /// The background's target band level at frequency f (excluding the sensor floor), dB re
    /// 1 µm/s² per 1/3-octave band.
    pub fn shape_db(&self, f_hz: f64) -> f64 {
        let a = &SHAPE_ANCHORS;
        let lf = f_hz.max(1e-6).log10();
        let seg = |i: usize| {
            let (f0, l0) = a[i];
            let (f1, l1) = a[i + 1];
            l0 + (l1 - l0) * (lf - f0.log10()) / (f1.log10() - f0.log10())
        };
        let i = a.iter().rposition(|&(f, _)| f <= f_hz).unwrap_or(0).min(a.len() - 2);
        seg(i) + self.level_10hz_db - SHAPE_LEVEL_10HZ_DB
    }

    /// One-sided PSD of the ambient (background + sensor floor), (m/s²)²/Hz.
    pub fn psd(&self, f_hz: f64) -> f64 {
        if f_hz <= 0.0 {
            return 0.0;
        }
        let bg = 10f64.powf(self.shape_db(f_hz) / 10.0) * 1e-12 / (THIRD_OCTAVE_WIDTH * f_hz);
        bg + self.sensor_noise_m_s2_rt_hz.powi(2)
    }

    /// Expected mean square in [f_lo, f_hi] (trapezoid in lg f, 200 steps), (m/s²)².
    pub fn band_mean_square(&self, f_lo: f64, f_hi: f64) -> f64 {
        let n = 200;
        let (a, b) = (f_lo.ln(), f_hi.ln());
        let h = (b - a) / n as f64;
        (0..=n)
            .map(|i| {
                let f = (a + i as f64 * h).exp();
                let w = if i == 0 || i == n { 0.5 } else { 1.0 };
                w * self.psd(f) * f
            })
            .sum::<f64>()
            * h
    }
}

/// Continuous ambient noise for one (receiver, axis) stream; see the file documentation.
pub struct AmbientStream {
    seed: u64,
    stream_id: u64,
    seg_len: usize,
    /// √(G(f_k)Δf) per bin k = 0..=S/2 (bins 0 and S/2 are 0).
    amp: Arc<Vec<f64>>,
    window: Arc<Vec<f64>>,
    fft: Arc<dyn ComplexToReal<f64>>,
    /// Next sample index to produce.
    pos: u64,
    /// Windowed segments, by index (segment k starts at sample (k − 1)·S/2).
    segs: VecDeque<(u64, Vec<f64>)>,
}

/// Segment length for a rate: the power of two nearest 64 s (at least 256 samples).
pub fn segment_len(fs_hz: f64) -> usize {
    let target = (64.0 * fs_hz).max(256.0);
    let p = target.log2().round() as u32;
    1usize << p.min(24)
}

/// Shared per-rate tables, so that many streams cost one PSD table and one FFT plan.
#[derive(Clone)]
pub struct AmbientTables {
    seg_len: usize,
    amp: Arc<Vec<f64>>,
    window: Arc<Vec<f64>>,
    fft: Arc<dyn ComplexToReal<f64>>,
}

impl AmbientTables {
    pub fn new(spec: &AmbientSpec, fs_hz: f64) -> Result<AmbientTables, SimError> {
        spec.check()?;
        if !(fs_hz.is_finite() && fs_hz > 0.0) {
            return Err(invalid("sample rate", format!("{fs_hz} Hz must be positive")));
        }
        let s = segment_len(fs_hz);
        let df = fs_hz / s as f64;
        let amp: Vec<f64> = (0..=s / 2)
            .map(|k| if k == 0 || k == s / 2 { 0.0 } else { (spec.psd(k as f64 * df) * df).sqrt() })
            .collect();
        let window: Vec<f64> = (0..s).map(|j| (PI * (j as f64 + 0.5) / s as f64).sin()).collect();
        let fft = RealFftPlanner::<f64>::new().plan_fft_inverse(s);
        Ok(AmbientTables { seg_len: s, amp: Arc::new(amp), window: Arc::new(window), fft })
    }

    /// A stream; `stream_id` distinguishes receivers and axes.
    pub fn stream(&self, seed: u64, stream_id: u64) -> AmbientStream {
        AmbientStream {
            seed,
            stream_id,
            seg_len: self.seg_len,
            amp: self.amp.clone(),
            window: self.window.clone(),
            fft: self.fft.clone(),
            pos: 0,
            segs: VecDeque::new(),
        }
    }
}

impl AmbientStream {
    fn segment(&self, k: u64) -> Vec<f64> {
        let s = self.seg_len;
        let mut rng = rng::stream(self.seed, TAG_AMBIENT ^ self.stream_id.rotate_left(32), k);
        let mut spec: Vec<C64> = self
            .amp
            .iter()
            .map(|&a| {
                let (x, y) = rng::normal_pair(&mut rng);
                C64::new(0.5 * a * x, -0.5 * a * y)
            })
            .collect();
        spec[0] = C64::new(0.0, 0.0);
        spec[s / 2] = C64::new(0.0, 0.0);
        let mut out = vec![0.0; s];
        // Lengths match the plan by construction (S/2 + 1 bins, S samples), so this cannot fail.
        if self.fft.process(&mut spec, &mut out).is_err() {
            return vec![0.0; s];
        }
        for (o, w) in out.iter_mut().zip(self.window.iter()) {
            *o *= w;
        }
        out
    }

    /// Fills `out` with the next `out.len()` samples, m/s².
    ///
    /// Segment k covers samples [(k − 1)·S/2, (k + 1)·S/2), so sample n is the second half of
    /// segment n/(S/2) plus the first half of segment n/(S/2) + 1.
    pub fn fill(&mut self, out: &mut [f64]) {
        let h = (self.seg_len / 2) as u64;
        for o in out.iter_mut() {
            let n = self.pos;
            let k1 = n / h;
            while self.segs.front().is_some_and(|(k, _)| *k < k1) {
                self.segs.pop_front();
            }
            while self.segs.len() < 2 {
                let next = self.segs.back().map_or(k1, |(k, _)| k + 1);
                let seg = self.segment(next);
                self.segs.push_back((next, seg));
            }
            let j = (n % h) as usize;
            *o = self.segs[0].1[j + h as usize] + self.segs[1].1[j];
            self.pos += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_hits_its_anchors_and_shifts() {
        let s = AmbientSpec::default();
        for (f, l) in SHAPE_ANCHORS {
            assert!((s.shape_db(f) - l).abs() < 1e-9, "{f}");
        }
        assert!((s.shape_db(10.0) - 42.0).abs() < 1e-9);
        let t = AmbientSpec { level_10hz_db: 50.0, ..s };
        assert!((t.shape_db(3.0) - s.shape_db(3.0) - 8.0).abs() < 1e-9);
        // The band integral of the PSD reproduces the band level where the shape is flat.
        let b = crate::dsp::octave::Band::new(11); // 12.5 Hz, between the 8 and 16 Hz anchors
        let bg = AmbientSpec { sensor_noise_m_s2_rt_hz: 0.0, ..s };
        let l = 10.0 * (bg.band_mean_square(b.lower_hz, b.upper_hz) / 1e-12).log10();
        assert!((l - 42.0).abs() < 0.05, "{l}");
    }

    #[test]
    fn variance_is_stationary_and_matches_the_psd() {
        let fs = 256.0;
        let spec = AmbientSpec::default();
        let tables = AmbientTables::new(&spec, fs).unwrap();
        let mut st = tables.stream(5, 0);
        let s = segment_len(fs);
        let mut x = vec![0.0; 4 * s];
        st.fill(&mut x);
        let expect = spec.band_mean_square(fs / s as f64, fs / 2.0 - fs / s as f64);
        let total = x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64;
        assert!((total / expect - 1.0).abs() < 0.2, "{total} vs {expect}");
        // Stationarity: near the segment joins (window of one segment ≈ 0) the variance equals
        // the variance mid-way (both windows at √½), over 24 streams.
        let h = s / 2;
        let (mut at_join, mut mid) = (0.0, 0.0);
        for id in 0..24 {
            let mut y = vec![0.0; 4 * s];
            tables.stream(9, id).fill(&mut y);
            for (n, v) in y.iter().enumerate() {
                let r = n % h;
                if r < h / 8 || r >= h - h / 8 {
                    at_join += v * v;
                } else if (3 * h / 8..5 * h / 8).contains(&r) {
                    mid += v * v;
                }
            }
        }
        assert!((at_join / mid - 1.0).abs() < 0.1, "{at_join} vs {mid}");
        // streaming in pieces gives the same samples
        let mut st2 = tables.stream(5, 0);
        let mut y = vec![0.0; 4 * s];
        let (a, b) = y.split_at_mut(1000);
        st2.fill(a);
        st2.fill(b);
        assert_eq!(x, y);
        let mut other = tables.stream(5, 1);
        let mut z = vec![0.0; 100];
        other.fill(&mut z);
        assert_ne!(&x[..100], &z[..]);
    }
}
