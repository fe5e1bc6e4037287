//! Running RMS detectors and the per-passage maxima built on them (reference §5.5, §5.6, §6).
//!
//! Owns:
//! * the **exponential** detector y\[n\] = a·y[n−1] + (1 − a)·x²\[n\] with the exact coefficient
//!   a = e^(−1/(fs·τ)) (the naive 1/(fs·τ) is 0.05 % off at 1024 Hz), τ = 1 s "slow" (GB 10071,
//!   ISO 2631-1 MTVV) or 0.125 s "fast" (DIN 4150-2 / 45672-2). It starts from a caller-given
//!   mean square: after 2τ from rest it is still 14 % (e^−2) short, so **prime it** with the
//!   background mean square;
//! * the **linear** running RMS over τ-long blocks with a hop (1 s / 0.25 s, Chinese practice);
//! * **MTVV** (maximum of the slow running RMS of the weighted signal) and **VDV**
//!   (fourth-power dose (∫a_w⁴ dt)^¼, m/s^1.75);
//! * **VLz,max** (1 s segments → 1/3-octave bands by FFT → VLz weighting over 1–80 Hz → energy
//!   sum; max over segments) and **JGJ/T 170 VLmax** (1 s window, 0.25 s hop, per-band maximum
//!   over the passage 4–200 Hz, JGJ weights, max over bands).
//!
//! Note that 1 s FFT windows resolve 1/3-octave bands only from about 20 Hz up (reference §2.3);
//! VLz,max and VLmax follow the standards' practice regardless, and the fractional edge weighting
//! of [`super::bandmap`] conserves band energy, so the energy-summed VLz is unaffected by how
//! the low-band energy is split between neighbouring bands of similar weight. Weighting the
//! signal itself lives in [`super::weighting`].

use super::bandmap::BandMap;
use super::octave::bands;
use super::spectrum::WelchAnalyzer;
use super::weighting::Weighting;
use super::{check_finite, check_fs, check_positive, Band, DspError};
use crate::units::{Decibel, LevelRef};

/// τ = 1 s, "slow": GB 10071-88 and ISO 2631-1 MTVV.
pub const TAU_SLOW_S: f64 = 1.0;
/// τ = 0.125 s, "fast": DIN 4150-2 KB_F, DIN 45672-2.
pub const TAU_FAST_S: f64 = 0.125;

/// Exact exponential-averaging coefficient a = e^(−1/(fs·τ)).
pub fn exp_coefficient(fs: f64, tau_s: f64) -> f64 {
    (-1.0 / (fs * tau_s)).exp()
}

/// Exponential running mean-square detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExpRms {
    a: f64,
    ms: f64,
}

impl ExpRms {
    /// Detector at `fs` Hz with time constant `tau_s`, primed with `initial_ms` ((m/s²)²).
    pub fn new(fs: f64, tau_s: f64, initial_ms: f64) -> ExpRms {
        ExpRms { a: exp_coefficient(fs, tau_s), ms: initial_ms }
    }
    /// Feeds one sample; returns the running mean square.
    pub fn push(&mut self, x: f64) -> f64 {
        self.ms = self.a * self.ms + (1.0 - self.a) * x * x;
        self.ms
    }
    pub fn mean_square(&self) -> f64 {
        self.ms
    }
    pub fn rms(&self) -> f64 {
        self.ms.sqrt()
    }
}

/// Errors on the first non-finite sample of an f64 signal (a weighted record).
fn check_finite_f64(x: &[f64]) -> Result<(), DspError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(DspError::NonFinite { index }),
        None => Ok(()),
    }
}

/// Running mean square of `x` through an [`ExpRms`], one output per sample.
pub fn exp_running_ms(
    x: &[f64],
    fs: f64,
    tau_s: f64,
    initial_ms: f64,
) -> Result<Vec<f64>, DspError> {
    check_fs(fs)?;
    check_positive("tau_s", tau_s)?;
    check_finite_f64(x)?;
    let mut d = ExpRms::new(fs, tau_s, initial_ms);
    Ok(x.iter().map(|&v| d.push(v)).collect())
}

/// Linear running RMS: RMS of every `window_s` block starting at multiples of `hop_s`
/// (blocks wholly inside the record). Empty if the record is shorter than one block.
pub fn linear_running_rms(
    x: &[f64],
    fs: f64,
    window_s: f64,
    hop_s: f64,
) -> Result<Vec<f64>, DspError> {
    check_fs(fs)?;
    check_positive("window_s", window_s)?;
    check_positive("hop_s", hop_s)?;
    check_finite_f64(x)?;
    let w = ((window_s * fs).round() as usize).max(1);
    let h = ((hop_s * fs).round() as usize).max(1);
    if x.len() < w {
        return Ok(Vec::new());
    }
    Ok((0..=(x.len() - w) / h)
        .map(|i| {
            let seg = &x[i * h..i * h + w];
            (seg.iter().map(|v| v * v).sum::<f64>() / w as f64).sqrt()
        })
        .collect())
}

/// MTVV: maximum of the exponential running RMS (τ = `tau_s`, normally 1 s) of the weighted
/// signal, m/s², primed with `initial_ms`.
pub fn mtvv(weighted: &[f64], fs: f64, tau_s: f64, initial_ms: f64) -> Result<f64, DspError> {
    check_fs(fs)?;
    check_positive("tau_s", tau_s)?;
    check_finite_f64(weighted)?;
    let mut d = ExpRms::new(fs, tau_s, initial_ms);
    Ok(weighted.iter().fold(initial_ms, |m, &v| m.max(d.push(v))).sqrt())
}

/// Vibration dose value (∫ a_w⁴ dt)^¼ of the weighted signal, m/s^1.75.
pub fn vdv(weighted: &[f64], fs: f64) -> Result<f64, DspError> {
    check_fs(fs)?;
    check_finite_f64(weighted)?;
    Ok((weighted.iter().map(|v| v.powi(4)).sum::<f64>() / fs).powf(0.25))
}

/// Which weighting VLz uses: contested between standards (reference §3.4, §5.5), so it is a
/// configuration option and is recorded in every output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum VlzWeighting {
    /// ISO 2631-1:1985 z, GB table (GB 10071-88 as written). Default because GB 10071 is the
    /// standard that defines VLz.
    #[default]
    #[serde(rename = "iso2631_1985")]
    Iso2631_1985,
    /// ISO 2631-1:1997 Wk at band centres (HJ 453-2018, GB/T 13441.1-2007 practice).
    #[serde(rename = "wk_1997")]
    Wk1997,
}

impl VlzWeighting {
    /// The configuration/output name.
    pub const fn name(self) -> &'static str {
        match self {
            VlzWeighting::Iso2631_1985 => "iso2631_1985",
            VlzWeighting::Wk1997 => "wk_1997",
        }
    }
    /// Band gain, dB, for the VLz bands (1–80 Hz); `None` outside.
    pub fn band_gain_db(self, band: &Band) -> Option<f64> {
        if !(0..=19).contains(&band.n) {
            return None;
        }
        match self {
            VlzWeighting::Iso2631_1985 => Weighting::Z1985.band_gain_db(band),
            VlzWeighting::Wk1997 => Weighting::Wk.band_gain_db(band),
        }
    }
}

/// Bands n_lo..=n_hi whose upper edge is below Nyquist.
pub(crate) fn bands_below_nyquist(n_lo: i32, n_hi: i32, fs: f64) -> Result<Vec<Band>, DspError> {
    let b: Vec<Band> = bands(n_lo, n_hi).into_iter().filter(|b| b.upper_hz <= fs / 2.0).collect();
    if b.is_empty() {
        Err(DspError::EmptyBandRange { n_lo, n_hi })
    } else {
        Ok(b)
    }
}

/// An even FFT length for `secs` seconds at `fs`.
pub(crate) fn window_len(secs: f64, fs: f64) -> usize {
    let n = (secs * fs).round() as usize;
    (n + n % 2).max(2)
}

/// Which band quantity [`segment_band_ms`] returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum BandQuantity {
    Acceleration,
    Velocity,
}

/// Band mean squares of successive `window_s` Hann segments with hop `hop_s` (no averaging
/// across segments): one Vec per segment, of acceleration ((m/s²)²) or velocity ((m/s)²).
fn segment_band_ms(
    x: &[f32],
    fs: f64,
    window_s: f64,
    hop_s: f64,
    band_list: &[Band],
    quantity: BandQuantity,
) -> Result<Vec<Vec<f64>>, DspError> {
    check_fs(fs)?;
    check_positive("window_s", window_s)?;
    check_positive("hop_s", hop_s)?;
    check_finite(x)?;
    let nfft = window_len(window_s, fs);
    if x.len() < nfft {
        return Err(DspError::WindowLongerThanRecord { window: nfft, record: x.len() });
    }
    let hop = ((hop_s * fs).round() as usize).max(1);
    let mut wa = WelchAnalyzer::new(fs, nfft)?;
    let map = BandMap::new(fs, nfft, band_list)?;
    let mut g = vec![0.0; wa.n_bins()];
    let mut out = Vec::with_capacity((x.len() - nfft) / hop + 1);
    let mut start = 0;
    while start + nfft <= x.len() {
        wa.reset();
        wa.add_segment(&x[start..start + nfft])?;
        wa.psd_into(&mut g);
        out.push(match quantity {
            BandQuantity::Acceleration => map.accel_mean_square(&g),
            BandQuantity::Velocity => map.velocity_mean_square(&g),
        });
        start += hop;
    }
    Ok(out)
}

/// VLz,max over a record.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct VlzMax {
    /// max over segments, dB re 1e-6 m/s².
    pub level: Decibel,
    /// The weighting used (recorded in outputs).
    pub weighting: VlzWeighting,
    /// Start of the loudest segment, s from the record start.
    pub at_s: f64,
    /// VLz of every segment, dB re 1e-6 m/s².
    pub per_segment_db: Vec<f64>,
}

/// VLz,max: 1 s segments every `hop_s` (1 s default practice), 1/3-octave bands by Hann FFT,
/// weighted by `weighting` over 1–80 Hz (bands above Nyquist dropped), energy-summed; the
/// maximum over segments.
pub fn vlz_max(
    x: &[f32],
    fs: f64,
    weighting: VlzWeighting,
    hop_s: f64,
) -> Result<VlzMax, DspError> {
    let bl = bands_below_nyquist(0, 19, fs)?;
    let gains: Vec<f64> = bl
        .iter()
        .map(|b| 10f64.powf(weighting.band_gain_db(b).unwrap_or(f64::NEG_INFINITY) / 10.0))
        .collect();
    let segs = segment_band_ms(x, fs, 1.0, hop_s, &bl, BandQuantity::Acceleration)?;
    let per_segment_db: Vec<f64> = segs
        .iter()
        .map(|ms| {
            let s: f64 = ms.iter().zip(&gains).map(|(m, g)| m * g).sum();
            Decibel::from_rms(s.sqrt(), LevelRef::Accel1um).value
        })
        .collect();
    let (i, best) = per_segment_db
        .iter()
        .copied()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |acc, (i, v)| if v > acc.1 { (i, v) } else { acc });
    let hop = ((hop_s * fs).round() as usize).max(1);
    Ok(VlzMax {
        level: Decibel { value: best, reference: LevelRef::Accel1um },
        weighting,
        at_s: (i * hop) as f64 / fs,
        per_segment_db,
    })
}

/// JGJ/T 170-2009 VLmax of a passage.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct JgjVlmax {
    /// max over bands of (per-band max + JGJ weight), dB re 1e-6 m/s².
    pub level: Decibel,
    /// The band that sets it.
    pub band: Band,
    /// Per band 4–200 Hz (below Nyquist): (band, unweighted max dB, weighted max dB).
    pub per_band: Vec<(Band, f64, f64)>,
}

/// JGJ/T 170 VLmax: `window_s` (1 s) Hann windows every `hop_s` (0.25 s), band levels
/// 4–200 Hz, per-band maximum over the record, JGJ weights, maximum over bands.
pub fn jgj_vlmax(x: &[f32], fs: f64, window_s: f64, hop_s: f64) -> Result<JgjVlmax, DspError> {
    let bl = bands_below_nyquist(6, 23, fs)?;
    let segs = segment_band_ms(x, fs, window_s, hop_s, &bl, BandQuantity::Acceleration)?;
    let mut per_band = Vec::with_capacity(bl.len());
    let mut best = (f64::NEG_INFINITY, bl[0]);
    for (j, b) in bl.iter().enumerate() {
        let max_ms = segs.iter().map(|s| s[j]).fold(0.0, f64::max);
        let db = Decibel::from_rms(max_ms.sqrt(), LevelRef::Accel1um).value;
        let w = db + Weighting::Jgj170.band_gain_db(b).unwrap_or(f64::NEG_INFINITY);
        if w > best.0 {
            best = (w, *b);
        }
        per_band.push((*b, db, w));
    }
    Ok(JgjVlmax {
        level: Decibel { value: best.0, reference: LevelRef::Accel1um },
        band: best.1,
        per_band,
    })
}

/// The FTA event metric: the maximum over `window_s` (1 s) Hann windows every `hop_s` of the RMS
/// velocity summed over the 1–80 Hz bands (bands above Nyquist dropped), in VdB re 1 µin/s.
/// Velocity comes bin-wise from acceleration, ÷(2πf)², as everywhere in this module.
pub fn vdb_max(x: &[f32], fs: f64, window_s: f64, hop_s: f64) -> Result<Decibel, DspError> {
    let bl = bands_below_nyquist(0, 19, fs)?;
    let segs = segment_band_ms(x, fs, window_s, hop_s, &bl, BandQuantity::Velocity)?;
    let max_ms = segs.iter().map(|s| s.iter().sum::<f64>()).fold(0.0, f64::max);
    Ok(Decibel::from_rms(max_ms.sqrt(), LevelRef::VelocityMicroInch))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn coefficient_is_exact() {
        let a = exp_coefficient(1024.0, 1.0);
        assert!(((1.0 - a) - 9.7609e-4).abs() < 5e-9, "{}", 1.0 - a);
        assert!((1.0 / 1024.0 - (1.0 - a)) > 4e-7); // the naive 1/(fs·τ) differs
    }

    #[test]
    fn start_up_fractions() {
        let fs = 1024.0;
        let ms = exp_running_ms(&vec![1.0; 4 * 1024], fs, 1.0, 0.0).unwrap();
        assert!(((1.0 - ms[2 * 1024 - 1]) - (-2f64).exp()).abs() < 1e-9, "{}", ms[2047]);
        assert!(((1.0 - ms[4 * 1024 - 1]) - (-4f64).exp()).abs() < 1e-9);
        // primed: no start-up deficit
        let primed = exp_running_ms(&vec![1.0; 100], fs, 1.0, 1.0).unwrap();
        assert!(primed.iter().all(|v| (v - 1.0).abs() < 1e-12));
    }

    fn burst(fs: f64, f: f64, t_burst: f64, total: f64) -> Vec<f64> {
        (0..(total * fs) as usize)
            .map(|i| {
                let t = i as f64 / fs;
                if (1.0..1.0 + t_burst).contains(&t) {
                    (2.0 * PI * f * t).sin()
                } else {
                    0.0
                }
            })
            .collect()
    }

    /// reference §6: exponential max/RMS = √(1 − e^(−T/τ)), linear √(min(T,τ)/τ), ± ripple.
    #[test]
    fn burst_maxima() {
        let fs = 1024.0;
        for t_burst in [0.5, 3.0] {
            let x = burst(fs, 20.0, t_burst, 6.0);
            let ratio = mtvv(&x, fs, 1.0, 0.0).unwrap() / std::f64::consts::FRAC_1_SQRT_2;
            let want = (1.0 - (-t_burst).exp()).sqrt();
            // ripple in ms: 1/√(1+(4πfτ)²) = 0.4 % at 20 Hz → ±0.2 % in RMS
            assert!((ratio / want - 1.0).abs() < 0.004, "T={t_burst}: {ratio} vs {want}");
            let lin = linear_running_rms(&x, fs, 1.0, 0.25).unwrap();
            let lmax = lin.iter().copied().fold(0.0, f64::max) / std::f64::consts::FRAC_1_SQRT_2;
            let lwant = t_burst.min(1.0).sqrt();
            assert!((lmax / lwant - 1.0).abs() < 0.002, "T={t_burst}: {lmax} vs {lwant}");
        }
        assert_eq!(linear_running_rms(&[1.0; 10], 1024.0, 1.0, 0.25), Ok(Vec::new()));
        let mut y = burst(fs, 20.0, 1.0, 3.0);
        y[5] = f64::NAN;
        assert_eq!(mtvv(&y, fs, 1.0, 0.0), Err(DspError::NonFinite { index: 5 }));
        assert_eq!(vdv(&y, fs), Err(DspError::NonFinite { index: 5 }));
        assert_eq!(
            mtvv(&[0.0], fs, 0.0, 0.0),
            Err(DspError::BadParameter { name: "tau_s", value: 0.0 })
        );
    }

    #[test]
    fn vdv_of_a_sine() {
        let fs = 1024.0;
        let x: Vec<f64> =
            (0..10 * 1024).map(|i| 2.0 * (2.0 * PI * 8.0 * i as f64 / fs).sin()).collect();
        // ∫ (A sin)^4 dt = A^4·3/8·T
        let want = (16.0 * 3.0 / 8.0 * 10.0f64).powf(0.25);
        assert!((vdv(&x, fs).unwrap() / want - 1.0).abs() < 1e-6, "{want}");
    }

    fn tone(f: f64, fs: f64, secs: f64, amp: f64) -> Vec<f32> {
        (0..(secs * fs) as usize)
            .map(|i| (amp * (2.0 * PI * f * i as f64 / fs).sin()) as f32)
            .collect()
    }

    #[test]
    fn vlz_max_of_a_tone() {
        let fs = 1024.0;
        // 6 Hz sits on a 1 s bin; its main lobe (5–7 Hz) lies in bands weighted 0 dB (1985)
        let x = tone(6.0, fs, 10.0, 1.0);
        let v = vlz_max(&x, fs, VlzWeighting::Iso2631_1985, 1.0).unwrap();
        assert!((v.level.value - 116.990).abs() < 0.01, "{}", v.level.value);
        assert_eq!(v.per_segment_db.len(), 10);
        let wk = vlz_max(&x, fs, VlzWeighting::Wk1997, 1.0).unwrap();
        assert!(
            wk.level.value > 116.99 + 0.30 && wk.level.value < 116.99 + 0.47,
            "{}",
            wk.level.value
        );
        // the loudest segment is found: a 2 s burst at 6–8 s, +10 dB
        let mut y = x.clone();
        for s in &mut y[6 * 1024..8 * 1024] {
            *s *= 10f32.powf(0.5);
        }
        let v = vlz_max(&y, fs, VlzWeighting::Iso2631_1985, 1.0).unwrap();
        assert!((v.level.value - 126.990).abs() < 0.01 && (v.at_s - 6.0).abs() < 1e-9, "{v:?}");
        assert_eq!(serde_json::to_string(&VlzWeighting::Wk1997).unwrap(), "\"wk_1997\"");
        assert_eq!(serde_json::to_string(&VlzWeighting::Iso2631_1985).unwrap(), "\"iso2631_1985\"");
        assert_eq!(VlzWeighting::Wk1997.name(), "wk_1997");
    }

    #[test]
    fn jgj_vlmax_of_a_tone() {
        let fs = 1024.0;
        let x = tone(50.0, fs, 5.0, 1.0);
        let j = jgj_vlmax(&x, fs, 1.0, 0.25).unwrap();
        assert_eq!(j.band.n, 17);
        assert!((j.level.value - (116.990 - 12.0)).abs() < 0.02, "{}", j.level.value);
        assert_eq!(j.per_band.len(), 18);
        assert!(matches!(
            jgj_vlmax(&x[..100], fs, 1.0, 0.25),
            Err(DspError::WindowLongerThanRecord { .. })
        ));
    }

    #[test]
    fn vdb_max_of_a_tone_burst() {
        // 2 s of a 10 Hz tone of velocity amplitude 100 µm/s inside 6 s of silence: the 1 s
        // window fully inside the burst reads v_rms = 70.7 µm/s → 20·lg(70.7e-6/2.54e-8) = 68.9 VdB.
        let fs = 1024.0;
        let v0 = 100e-6;
        let w = 2.0 * PI * 10.0;
        let x: Vec<f32> = (0..(6.0 * fs) as usize)
            .map(|i| {
                let t = i as f64 / fs;
                if (2.0..4.0).contains(&t) {
                    (v0 * w * (w * t).cos()) as f32
                } else {
                    0.0
                }
            })
            .collect();
        let d = vdb_max(&x, fs, 1.0, 0.25).unwrap();
        let want = 20.0 * ((v0 / 2f64.sqrt()) / 2.54e-8).log10();
        assert!((d.value - want).abs() < 0.1, "{} vs {want}", d.value);
        assert_eq!(d.reference, LevelRef::VelocityMicroInch);
    }
}
