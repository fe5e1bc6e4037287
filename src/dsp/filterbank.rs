//! Time-domain 1/3-octave filter bank: decimated Butterworth band-passes in SOS form
//! (reference §1.3, §1.4, §2.3 option 3, §8 "PyOctaveBand" lessons).
//!
//! Owns the analytic filter design and the band-level measurement through it:
//!
//! * **Design.** Butterworth analog low-pass prototype of order N (poles
//!   p_k = e^(jπ(2k+N−1)/(2N))), LP→BP transform s → (s² + ω0²)/(s·B) with the band edges
//!   pre-warped (ω = 2·fs·tan(πf/fs)) so that the digital −3 dB points sit exactly at f1, f2, then
//!   the bilinear transform. Each complex BP pole pair becomes one second-order section with
//!   numerator 1 − z⁻² (one zero at DC, one at Nyquist); each section is normalised to unit gain
//!   at the exact f_m. State is f64 (direct form II transposed). The default prototype order is 3
//!   (`butter(3)`, a 6th-order band-pass), the lowest that meets the IEC 61260-1:2014 class 1
//!   mask; order 2 fails it by about 10 dB (tested).
//! * **Decimation.** A band is filtered at the lowest rate fs/2^m that is still at least
//!   [`FilterBankConfig::oversample`] (20) times its upper edge f2. This keeps the bilinear
//!   warping and the coefficient sensitivity small at low f_m (a 1 Hz band at 1024 Hz would
//!   need poles within 1e-3 of z = 1). The rate is halved octave by octave; each halving applies
//!   the same digital anti-alias low-pass (Butterworth, order [`FilterBankConfig::aa_order`] = 12,
//!   cut-off 0.18·R at input rate R, i.e. 0.72 of the new Nyquist), then keeps every second
//!   sample. With the 20× margin the band sits below 0.14 of the cut-off (droop < 1e-9 dB) while
//!   its first image at R/2 − f_m is attenuated by > 100 dB.
//! * **Transient.** The start-up transient is discarded, never averaged (PyOctaveBand reads
//!   −16 dB at 1 Hz on a 5 s record because it does). The discard length is measured from the
//!   design: the time after which the band filter's impulse response has less than
//!   [`FilterBankConfig::tail_energy`] (1e-3, i.e. a white-noise bias below 0.005 dB) of its
//!   energy left, plus the same for every anti-alias stage. A band is `resolved` only if at least
//!   [`FilterBankConfig::min_periods`] (10) periods of f_m remain after the discard (a tone's
//!   mean square then ripples by < 1 %). For a 6th-order band-pass the discard is ≈ 9.5/f_m s,
//!   so the 1 Hz band needs ≈ 20 s of record.
//!
//! Causal filtering (not zero-phase): the noise bandwidth of butter(3) is +0.20 dB above the ideal
//! band (reference §1.4), which [`FilterBank::enbw_hz`] reports exactly. This file does not
//! decide which bands use the bank; [`super::analyze`] does.

use super::{check_finite, check_fs, Band, DspError};
use num_complex::Complex64;
use std::f64::consts::PI;

/// One biquad: y = b0·x + b1·x₋₁ + b2·x₋₂ − a1·y₋₁ − a2·y₋₂ (a0 = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sos {
    pub b: [f64; 3],
    pub a: [f64; 2],
}

impl Sos {
    /// H(e^(j2πf/fs)).
    pub fn response(&self, f: f64, fs: f64) -> Complex64 {
        let z1 = Complex64::from_polar(1.0, -2.0 * PI * f / fs);
        let z2 = z1 * z1;
        (self.b[0] + self.b[1] * z1 + self.b[2] * z2) / (1.0 + self.a[0] * z1 + self.a[1] * z2)
    }
}

/// Response of a cascade at `f` Hz, rate `fs`.
pub fn cascade_response(sos: &[Sos], f: f64, fs: f64) -> Complex64 {
    sos.iter().fold(Complex64::new(1.0, 0.0), |h, s| h * s.response(f, fs))
}

/// Filters `x` in place through a cascade from rest (direct form II transposed, f64).
pub fn sosfilt_in_place(sos: &[Sos], x: &mut [f64]) {
    for s in sos {
        let (mut z1, mut z2) = (0.0f64, 0.0f64);
        let [b0, b1, b2] = s.b;
        let [a1, a2] = s.a;
        for v in x.iter_mut() {
            let xin = *v;
            let y = b0 * xin + z1;
            z1 = b1 * xin - a1 * y + z2;
            z2 = b2 * xin - a2 * y;
            *v = y;
        }
    }
}

/// Butterworth prototype poles (left half plane, unit cut-off).
fn prototype_poles(order: usize) -> Vec<Complex64> {
    (1..=order)
        .map(|k| Complex64::from_polar(1.0, PI * (2 * k + order - 1) as f64 / (2 * order) as f64))
        .collect()
}

fn bilinear(s: Complex64, fs: f64) -> Complex64 {
    (2.0 * fs + s) / (2.0 * fs - s)
}

fn prewarp(f: f64, fs: f64) -> f64 {
    2.0 * fs * (PI * f / fs).tan()
}

/// Digital Butterworth band-pass of prototype order `order` (band-pass order 2·order) with
/// −3 dB edges at `f1`, `f2` Hz at rate `fs`, unit gain at √(f1·f2). `order` sections.
pub fn butter_bandpass(order: usize, f1: f64, f2: f64, fs: f64) -> Result<Vec<Sos>, DspError> {
    check_fs(fs)?;
    if order == 0 || !(0.0 < f1 && f1 < f2 && f2 < fs / 2.0) {
        return Err(DspError::BadFilterDesign {
            what: format!("band-pass order {order}, edges {f1}–{f2} Hz at fs {fs} Hz"),
        });
    }
    let (w1, w2) = (prewarp(f1, fs), prewarp(f2, fs));
    let (w0sq, bw) = (w1 * w2, w2 - w1);
    let fm = (f1 * f2).sqrt();
    let mut sos = Vec::with_capacity(order);
    for p in prototype_poles(order) {
        let a = p * bw / 2.0;
        let d = (a * a - w0sq).sqrt();
        for s in [a + d, a - d] {
            let z = bilinear(s, fs);
            // conjugate pairs: keep the upper-half-plane member; real poles (wide bands) are
            // not supported by this pairing and rejected below
            if z.im > 1e-12 {
                let mut sec = Sos { b: [1.0, 0.0, -1.0], a: [-2.0 * z.re, z.norm_sqr()] };
                let g = sec.response(fm, fs).norm();
                sec.b = [1.0 / g, 0.0, -1.0 / g];
                sos.push(sec);
            }
        }
    }
    if sos.len() != order {
        return Err(DspError::BadFilterDesign {
            what: format!("band {f1}–{f2} Hz too wide for pole pairing ({} sections)", sos.len()),
        });
    }
    Ok(sos)
}

/// Digital Butterworth low-pass of even order `order`, −3 dB at `fc` Hz, unit DC gain.
pub fn butter_lowpass(order: usize, fc: f64, fs: f64) -> Result<Vec<Sos>, DspError> {
    check_fs(fs)?;
    if order == 0 || order % 2 != 0 || !(0.0 < fc && fc < fs / 2.0) {
        return Err(DspError::BadFilterDesign {
            what: format!("low-pass order {order} (must be even), cut-off {fc} Hz at fs {fs} Hz"),
        });
    }
    let wc = prewarp(fc, fs);
    let sos = prototype_poles(order)
        .into_iter()
        .filter(|p| p.im > 0.0)
        .map(|p| {
            let z = bilinear(p * wc, fs);
            let a = [-2.0 * z.re, z.norm_sqr()];
            let g = (1.0 + a[0] + a[1]) / 4.0;
            Sos { b: [g, 2.0 * g, g], a }
        })
        .collect();
    Ok(sos)
}

/// Samples until an impulse response has less than `tail` of its energy left.
///
/// The response is computed in chunks until one chunk carries less than [`SETTLE_NEGLIGIBLE`] of
/// the energy so far (the response of a stable IIR decays exponentially, so what follows is
/// smaller still), at most `max_len` samples: the truncated tail shifts the total by less than
/// 1e-9 relative, far below `tail`. Computing all `max_len` samples (400 periods of f_m) made
/// every bank design cost milliseconds.
fn settle_samples(sos: &[Sos], tail: f64, max_len: usize) -> usize {
    const CHUNK: usize = 256;
    let mut h: Vec<f64> = Vec::with_capacity(max_len.min(4 * CHUNK));
    let mut state = vec![(0.0f64, 0.0f64); sos.len()];
    let mut total = 0.0;
    while h.len() < max_len {
        let start = h.len();
        let end = (start + CHUNK).min(max_len);
        for n in start..end {
            let mut v = if n == 0 { 1.0 } else { 0.0 };
            for (s, z) in sos.iter().zip(state.iter_mut()) {
                let y = s.b[0] * v + z.0;
                z.0 = s.b[1] * v - s.a[0] * y + z.1;
                z.1 = s.b[2] * v - s.a[1] * y;
                v = y;
            }
            h.push(v);
        }
        let chunk: f64 = h[start..].iter().map(|v| v * v).sum();
        total += chunk;
        if start > 0 && chunk <= SETTLE_NEGLIGIBLE * total {
            break;
        }
    }
    let mut remaining = total;
    for (n, v) in h.iter().enumerate() {
        if remaining <= tail * total {
            return n;
        }
        remaining -= v * v;
    }
    h.len()
}

/// Relative energy of a 256-sample chunk below which the rest of an impulse response is
/// ignored by [`settle_samples`].
const SETTLE_NEGLIGIBLE: f64 = 1e-12;

/// Design parameters of the bank; the defaults are explained in the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilterBankConfig {
    /// Butterworth prototype order (band-pass order is twice this). Default 3.
    pub order: usize,
    /// Anti-alias low-pass order (even). Default 12.
    pub aa_order: usize,
    /// Minimum ratio of processing rate to band upper edge. Default 20.
    pub oversample: f64,
    /// Impulse-response energy fraction left when the transient counts as over. Default 1e-3.
    pub tail_energy: f64,
    /// Periods of f_m that must remain after the discard for `resolved`. Default 10.
    pub min_periods: f64,
}

impl Default for FilterBankConfig {
    fn default() -> Self {
        FilterBankConfig {
            order: 3,
            aa_order: 12,
            oversample: 20.0,
            tail_energy: 1e-3,
            min_periods: 10.0,
        }
    }
}

/// Anti-alias cut-off as a fraction of the stage input rate.
pub const AA_CUTOFF_RATIO: f64 = 0.18;

/// Band mean squares measured through the bank.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterBankOutput {
    /// Mean square per band after the discarded transient, (m/s²)².
    pub mean_square: Vec<f64>,
    /// Enough record after the transient (see module docs).
    pub resolved: Vec<bool>,
}

/// A designed filter bank for one sample rate and band list.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterBank {
    fs: f64,
    bands: Vec<Band>,
    cfg: FilterBankConfig,
    /// The anti-alias stage (same digital design at every rate).
    aa: Vec<Sos>,
    /// Per band: decimation level m (rate fs/2^m).
    level: Vec<u32>,
    /// Per band: the band-pass sections at its rate.
    bp: Vec<Vec<Sos>>,
    /// Per band: samples discarded at its rate.
    discard: Vec<usize>,
}

impl FilterBank {
    /// Designs the bank for `bands` at `fs` Hz.
    pub fn new(fs: f64, bands: &[Band], cfg: FilterBankConfig) -> Result<FilterBank, DspError> {
        check_fs(fs)?;
        let aa = butter_lowpass(cfg.aa_order, AA_CUTOFF_RATIO, 1.0)?;
        // anti-alias settle time at unit rate, in samples (rate-independent design)
        let aa_settle = settle_samples(&aa, cfg.tail_energy, 4096);
        let (mut level, mut bp, mut discard) = (Vec::new(), Vec::new(), Vec::new());
        for b in bands {
            if b.upper_hz >= fs / 2.0 {
                return Err(DspError::BandAboveNyquist {
                    n: b.n,
                    f2: b.upper_hz,
                    nyquist: fs / 2.0,
                });
            }
            let mut m = 0u32;
            while fs / f64::from(1u32 << (m + 1)) >= cfg.oversample * b.upper_hz && m < 24 {
                m += 1;
            }
            let rate = fs / f64::from(1u32 << m);
            let sos = butter_bandpass(cfg.order, b.lower_hz, b.upper_hz, rate)?;
            let max_len = ((400.0 / b.center_hz) * rate).ceil() as usize + 64;
            let own = settle_samples(&sos, cfg.tail_energy, max_len);
            // each AA stage i runs at fs/2^i: its settle time in band-rate samples
            let aa_total: f64 = (0..m).map(|i| aa_settle as f64 / f64::from(1u32 << (m - i))).sum();
            discard.push(own + aa_total.ceil() as usize);
            level.push(m);
            bp.push(sos);
        }
        Ok(FilterBank { fs, bands: bands.to_vec(), cfg, aa, level, bp, discard })
    }

    pub fn bands(&self) -> &[Band] {
        &self.bands
    }
    /// Processing rate of band `b`, Hz.
    pub fn band_rate(&self, b: usize) -> f64 {
        self.fs / f64::from(1u32 << self.level[b])
    }
    /// The band-pass sections of band `b` (at [`band_rate`](Self::band_rate)).
    pub fn band_sos(&self, b: usize) -> &[Sos] {
        &self.bp[b]
    }
    /// Decimation level m of band `b` (it runs at fs/2^m).
    pub fn level(&self, b: usize) -> u32 {
        self.level[b]
    }
    /// Discarded start-up samples of band `b`, at its rate.
    pub fn discard_samples(&self, b: usize) -> usize {
        self.discard[b]
    }
    /// The anti-alias sections applied before every halving of the rate (unit-rate design).
    pub fn aa_sos(&self) -> &[Sos] {
        &self.aa
    }
    /// The design parameters.
    pub fn config(&self) -> &FilterBankConfig {
        &self.cfg
    }
    /// Input rate, Hz.
    pub fn fs(&self) -> f64 {
        self.fs
    }
    /// Discarded start-up time of band `b`, s.
    pub fn discard_s(&self, b: usize) -> f64 {
        self.discard[b] as f64 / self.band_rate(b)
    }
    /// Shortest record (s) for which band `b` is resolved.
    pub fn min_record_s(&self, b: usize) -> f64 {
        self.discard_s(b) + self.cfg.min_periods / self.bands[b].center_hz
    }

    /// Response of the whole chain of band `b` (anti-alias stages, decimation, band-pass) to a
    /// tone at `f` Hz of the input rate: Π_i H_aa(f at fs/2^i) · H_bp(f at fs/2^m).
    pub fn chain_response(&self, b: usize, f: f64) -> Complex64 {
        let m = self.level[b];
        let mut h = Complex64::new(1.0, 0.0);
        for i in 0..m {
            h *= cascade_response(&self.aa, f / (self.fs / f64::from(1u32 << i)), 1.0);
        }
        h * cascade_response(&self.bp[b], f, self.band_rate(b))
    }

    /// Noise bandwidth of band `b`, Hz: ∫₀^{fs/2} |H_chain(f)|² df / |H_chain(f_m)|² (trapezoid
    /// on a log-spaced grid fine enough for 1e-4 relative accuracy).
    pub fn enbw_hz(&self, b: usize) -> f64 {
        let fm = self.bands[b].center_hz;
        let h0 = self.chain_response(b, fm).norm_sqr();
        let (lo, hi) = (fm * 1e-3, self.fs / 2.0);
        let n = 200_000;
        let r = (hi / lo).ln() / n as f64;
        let mut sum = 0.0;
        let mut prev = (lo, self.chain_response(b, lo).norm_sqr());
        for i in 1..=n {
            let f = lo * (r * i as f64).exp();
            let v = self.chain_response(b, f).norm_sqr();
            sum += 0.5 * (v + prev.1) * (f - prev.0);
            prev = (f, v);
        }
        sum / h0
    }

    /// Measures every band's mean square over `x` (m/s², rate fs). The record mean is removed
    /// first (see the comment inside).
    pub fn analyze(&self, x: &[f32]) -> Result<FilterBankOutput, DspError> {
        check_finite(x)?;
        if x.is_empty() {
            return Err(DspError::RecordTooShort { record: 0, needed: 1, what: "filter bank" });
        }
        let max_level = self.level.iter().copied().max().unwrap_or(0) as usize;
        // decimated copies of the signal: sig[m] at fs/2^m
        // Remove the record mean first: a DC offset (gravity, 9.81 m/s²) is a step at the record
        // start whose band-pass transient would outlast the discard when the vibration is
        // 60–80 dB below it.
        let mean = x.iter().map(|&v| f64::from(v)).sum::<f64>() / x.len() as f64;
        let mut sig: Vec<Vec<f64>> = Vec::with_capacity(max_level + 1);
        sig.push(x.iter().map(|&v| f64::from(v) - mean).collect());
        for m in 0..max_level {
            let mut y = sig[m].clone();
            sosfilt_in_place(&self.aa, &mut y);
            sig.push(y.into_iter().step_by(2).collect());
        }
        let mut mean_square = Vec::with_capacity(self.bands.len());
        let mut resolved = Vec::with_capacity(self.bands.len());
        let mut buf = Vec::new();
        for (b, band) in self.bands.iter().enumerate() {
            let s = &sig[self.level[b] as usize];
            buf.clear();
            buf.extend_from_slice(s);
            sosfilt_in_place(&self.bp[b], &mut buf);
            let need = (self.cfg.min_periods * self.band_rate(b) / band.center_hz).ceil() as usize;
            let d = self.discard[b];
            // if nothing survives the discard, report the last half (flagged unresolved)
            let tail = if buf.len() > d { &buf[d..] } else { &buf[buf.len() / 2..] };
            resolved.push(buf.len() >= d + need);
            let ms = if tail.is_empty() {
                0.0
            } else {
                tail.iter().map(|v| v * v).sum::<f64>() / tail.len() as f64
            };
            mean_square.push(ms);
        }
        Ok(FilterBankOutput { mean_square, resolved })
    }
}

/// IEC 61260-1:2014 class 1 limits on the relative attenuation ΔA (dB, positive = more
/// attenuation) of a 1/3-octave filter at normalised frequency Ω = f/f_m (reference §1.3):
/// returns (minimum, maximum). Linear in lg Ω between the breakpoints; the low side mirrors
/// through 1/Ω. The maximum is +∞ outside the pass band.
pub fn iec61260_class1_limits(omega: f64) -> (f64, f64) {
    let g: f64 = 10f64.powf(0.3);
    let om = if omega < 1.0 { 1.0 / omega } else { omega };
    let bp = |x: f64| 1.0 + (g.powf(1.0 / 6.0) - 1.0) / (g.sqrt() - 1.0) * (g.powf(x) - 1.0);
    let interp = |pts: &[(f64, f64)]| -> f64 {
        let l = om.log10();
        for w in pts.windows(2) {
            let (x0, y0) = (bp(w[0].0).log10(), w[0].1);
            let (x1, y1) = (bp(w[1].0).log10(), w[1].1);
            if l <= x1 {
                return y0 + (y1 - y0) * (l - x0) / (x1 - x0);
            }
        }
        pts[pts.len() - 1].1
    };
    let edge = bp(0.5);
    if om <= edge {
        let max = interp(&[(0.0, 0.4), (0.125, 0.5), (0.25, 0.7), (0.375, 1.4), (0.5, 5.3)]);
        (-0.4, max)
    } else {
        let min = interp(&[(0.5, 1.2), (1.0, 16.6), (2.0, 40.5), (3.0, 60.0), (4.0, 70.0)]);
        (min.min(70.0), f64::INFINITY)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsp::octave::bands;

    #[test]
    fn early_stopping_settle_equals_the_full_impulse_response() {
        let full = |sos: &[Sos], tail: f64, max_len: usize| {
            let mut h = vec![0.0; max_len];
            h[0] = 1.0;
            sosfilt_in_place(sos, &mut h);
            let total: f64 = h.iter().map(|v| v * v).sum();
            let mut remaining = total;
            for (n, v) in h.iter().enumerate() {
                if remaining <= tail * total {
                    return n;
                }
                remaining -= v * v;
            }
            max_len
        };
        let aa = butter_lowpass(12, AA_CUTOFF_RATIO, 1.0).unwrap();
        assert_eq!(settle_samples(&aa, 1e-3, 4096), full(&aa, 1e-3, 4096));
        for b in bands(0, 23) {
            let rate = if b.upper_hz * 20.0 < 256.0 { 256.0 } else { 1024.0 };
            let sos = butter_bandpass(3, b.lower_hz, b.upper_hz, rate).unwrap();
            let max_len = ((400.0 / b.center_hz) * rate).ceil() as usize + 64;
            assert_eq!(settle_samples(&sos, 1e-3, max_len), full(&sos, 1e-3, max_len), "n={}", b.n);
        }
    }

    /// Minimum margin (dB) of band `b`'s chain against the class 1 mask, over a dense grid from
    /// f_m/1000 to Nyquist plus points on both sides of every breakpoint.
    /// Returns (overall margin, stop-band-only margin).
    fn mask_margin(bank: &FilterBank, b: usize) -> (f64, f64) {
        let fm = bank.bands()[b].center_hz;
        let h0 = bank.chain_response(b, fm).norm();
        let g: f64 = 10f64.powf(0.3);
        let bpf = |x: f64| 1.0 + (g.powf(1.0 / 6.0) - 1.0) / (g.sqrt() - 1.0) * (g.powf(x) - 1.0);
        let mut omegas: Vec<f64> = (0..20_000)
            .map(|i| 1e-3 * (bank.fs / 2.0 / fm / 1e-3).powf(i as f64 / 19_999.0))
            .collect();
        for x in [0.0, 0.125, 0.25, 0.375, 0.5, 1.0, 2.0, 3.0, 4.0] {
            for eps in [-1e-9, 1e-9] {
                let o = bpf(x) * (1.0 + eps);
                omegas.push(o);
                omegas.push(1.0 / o);
            }
        }
        let (mut margin, mut stop) = (f64::INFINITY, f64::INFINITY);
        for o in omegas {
            if o * fm >= bank.fs / 2.0 {
                continue;
            }
            let da = -20.0 * (bank.chain_response(b, o * fm).norm() / h0).log10();
            let (lo, hi) = iec61260_class1_limits(o);
            margin = margin.min(da - lo).min(hi - da);
            if hi.is_infinite() {
                stop = stop.min(da - lo);
            }
        }
        (margin, stop)
    }

    #[test]
    fn mask_limits_at_breakpoints() {
        assert_eq!(iec61260_class1_limits(1.0), (-0.4, 0.4));
        let (lo, _) = iec61260_class1_limits(1.29437);
        assert!((lo - 16.6).abs() < 0.01, "{lo}");
        let (lo, _) = iec61260_class1_limits(1.0 / 3.05365);
        assert!((lo - 60.0).abs() < 0.01, "{lo}");
        assert_eq!(iec61260_class1_limits(100.0).0, 70.0);
        let (_, hi) = iec61260_class1_limits(1.08746);
        assert!((hi - 1.4).abs() < 0.01, "{hi}");
    }

    /// reference §1.3/§9.2: butter(3) meets class 1 at 1, 10, 100 Hz (fs = 1024 Hz) through the
    /// real decimated chain; butter(2) fails.
    #[test]
    fn class1_mask_met_by_order_3_and_failed_by_order_2() {
        let fs = 1024.0;
        let bl = [Band::new(0), Band::new(10), Band::new(20)];
        let bank = FilterBank::new(fs, &bl, FilterBankConfig::default()).unwrap();
        let margins: Vec<(f64, f64)> = (0..3).map(|b| mask_margin(&bank, b)).collect();
        eprintln!("class 1 margins order 3 (1, 10, 100 Hz) (all, stop band): {margins:?}");
        assert_eq!(
            [bank.band_rate(0), bank.band_rate(1), bank.band_rate(2)],
            [32.0, 256.0, 1024.0]
        );
        for m in &margins {
            assert!(m.0 > 0.0 && m.1 > 0.0, "{margins:?}");
        }
        let cfg2 = FilterBankConfig { order: 2, ..Default::default() };
        let bank2 = FilterBank::new(fs, &bl, cfg2).unwrap();
        let margins2: Vec<(f64, f64)> = (0..3).map(|b| mask_margin(&bank2, b)).collect();
        eprintln!("class 1 margins order 2: {margins2:?}");
        for m in &margins2 {
            assert!(m.0 < -5.0, "{margins2:?}");
        }
    }

    fn tone(f: f64, fs: f64, secs: f64) -> Vec<f32> {
        (0..(secs * fs) as usize).map(|i| (2.0 * PI * f * i as f64 / fs).sin() as f32).collect()
    }

    #[test]
    fn tone_at_centre_reads_its_rms() {
        let fs = 1024.0;
        let bl = bands(0, 24);
        let bank = FilterBank::new(fs, &bl, FilterBankConfig::default()).unwrap();
        for b in [0usize, 5, 10, 15, 20, 24] {
            let out = bank.analyze(&tone(bl[b].center_hz, fs, 40.0)).unwrap();
            let err = 10.0 * (out.mean_square[b] / 0.5).log10();
            eprintln!("filter bank tone n={}: {err:+.4} dB", bl[b].n);
            assert!(err.abs() < 0.2, "n={} {err:+.3} dB", bl[b].n);
            assert!(out.resolved[b]);
            // the neighbours see the adjacent-band rejection (≈ 18 dB for butter(3))
            if b + 1 < bl.len() {
                let adj = 10.0 * (out.mean_square[b + 1] / 0.5).log10();
                assert!(adj < -15.0, "n={} leaks {adj} dB into n+1", bl[b].n);
            }
        }
        // 1 Hz band: the discard is ≈ 9.5 s, so an 8 s record is not resolved
        assert!(bank.discard_s(0) > 7.0 && bank.discard_s(0) < 14.0, "{}", bank.discard_s(0));
        let short = bank.analyze(&tone(1.0, fs, 8.0)).unwrap();
        assert!(!short.resolved[0]);
        assert!(short.resolved[20]);
    }

    /// reference §1.4: causal butter(3) noise bandwidth is +0.20 dB above the ideal band, and a
    /// white-noise realisation reads that through the bank.
    #[test]
    fn white_noise_band_level() {
        use rand::{Rng, SeedableRng};
        let fs = 1024.0;
        let bl = [Band::new(10), Band::new(20)];
        let bank = FilterBank::new(fs, &bl, FilterBankConfig::default()).unwrap();
        let excess = 10.0 * (bank.enbw_hz(0) / bl[0].width_hz()).log10();
        eprintln!("10 Hz band ENBW excess over ideal: {excess:+.4} dB");
        assert!((excess - 0.20).abs() < 0.03, "ENBW excess {excess}");
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let x: Vec<f32> = (0..200 * 1024).map(|_| r.gen_range(-1.0f32..1.0)).collect();
        let out = bank.analyze(&x).unwrap();
        // U(−1,1): variance 1/3 spread over fs/2
        let density = (1.0 / 3.0) / (fs / 2.0);
        let ideal = density * bl[1].width_hz();
        let predicted = density * bank.enbw_hz(1);
        let got = 10.0 * (out.mean_square[1] / ideal).log10();
        let want = 10.0 * (predicted / ideal).log10();
        eprintln!("100 Hz white noise: {got:+.3} dB vs ideal, predicted {want:+.3}");
        assert!((got - want).abs() < 0.25, "{got} vs {want}");
        assert!(want > 0.0 && want < 0.5);
    }

    /// A small tone riding on gravity: the offset must not leave a transient behind.
    #[test]
    fn small_tone_on_gravity_offset() {
        let fs = 1024.0;
        let bl = [Band::new(3), Band::new(10)];
        let bank = FilterBank::new(fs, &bl, FilterBankConfig::default()).unwrap();
        for (b, band) in bl.iter().enumerate() {
            let x: Vec<f32> = (0..40 * 1024)
                .map(|i| (9.81 + 1e-4 * (2.0 * PI * band.center_hz * i as f64 / fs).sin()) as f32)
                .collect();
            let out = bank.analyze(&x).unwrap();
            let err = 10.0 * (out.mean_square[b] / 0.5e-8).log10();
            // f32 quantisation of 9.81 (ulp 1e-6) adds a noise floor far below 1e-4
            assert!(err.abs() < 0.2, "n={}: {err:+.3} dB", band.n);
        }
    }

    #[test]
    fn design_errors() {
        assert!(butter_bandpass(0, 1.0, 2.0, 100.0).is_err());
        assert!(butter_bandpass(3, 1.0, 60.0, 100.0).is_err());
        assert!(butter_lowpass(3, 10.0, 100.0).is_err());
        let e = FilterBank::new(400.0, &[Band::new(23)], FilterBankConfig::default()).unwrap_err();
        assert!(matches!(e, DspError::BandAboveNyquist { n: 23, .. }));
    }
}
