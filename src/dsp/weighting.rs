//! Human-response frequency weightings (reference §3).
//!
//! Owns the weighting definitions and their application to a signal:
//!
//! * **Wk, Wd, Wm** as the exact complex transfer functions of ISO 2631-1:1997 / ISO 8041-1
//!   (H = Hh·Hl·Ht·Hs, parameters of reference §3.1). They are generated from the formula, never
//!   from transcribed tables (public tables carry typos, §3.1); Hs includes the (ω5/ω6)² factor,
//!   so Wk → 0.5005·(…) at low frequency. Checked against ISO 8041-1 Annex B within 0.01 dB.
//! * **ISO 2631-1:1985 z** as used by GB 10071-88 for VLz: per band the GB table (the asymptote
//!   rounded to whole dB, the default), or the asymptote 0.5·√f (1–4 Hz), 1 (4–8 Hz), 8/f
//!   (8–80 Hz) per frequency ([`Z1985Form`]). Defined for 1–80 Hz only.
//! * **JGJ/T 170-2009** band weights, 4–200 Hz (reference §3.3), per band only.
//!
//! Time-domain application ([`apply_weighting`]) multiplies the FFT of the **zero-padded whole
//! record** by the exact H(f) and transforms back. Why not an IIR via the bilinear transform:
//! the frequency-domain product is exact at every frequency (no warping near the 100 Hz
//! low-pass at fs = 256–1024 Hz) and costs one FFT pair per record. Circular convolution is made
//! linear by zero padding of [`WEIGHTING_PAD_S`] = 8 s: the slowest pole is the 0.4 Hz
//! Butterworth high-pass (decay rate ω1/√2 = 1.78 s⁻¹), whose impulse response has fallen to
//! e^(−14) ≈ 1e-6 after 8 s, so the wrapped-around tail is below −120 dB. The result equals
//! causal filtering from rest (including the start-up transient, which the running-RMS callers
//! must respect), not zero-phase filtering: H keeps its phase.

use super::{check_finite, check_fs, Band, DspError};
use num_complex::Complex64;
use std::f64::consts::{PI, SQRT_2};

/// Zero padding appended before the frequency-domain weighting, s (see the module docs).
pub const WEIGHTING_PAD_S: f64 = 8.0;

/// A frequency weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// ISO 2631-1:1997 Wk, vertical (z) whole-body.
    Wk,
    /// ISO 2631-1:1997 Wd, horizontal (x, y) whole-body.
    Wd,
    /// ISO 2631-2:2003 Wm, vibration in buildings, any direction.
    Wm,
    /// ISO 2631-1:1985 z weighting (GB 10071-88 VLz), 1–80 Hz.
    Z1985,
    /// JGJ/T 170-2009 §5.1.3 band weights, 4–200 Hz.
    Jgj170,
}

/// Which form of the ISO 2631-1:1985 z weighting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Z1985Form {
    /// The GB 10071 table: the asymptote at each band rounded to whole dB (default, as GB
    /// instruments and tools report it).
    #[default]
    GbTable,
    /// The asymptote 0.5·√f, 1, 8/f evaluated at the exact frequency.
    Asymptote,
}

/// Parameters of an ISO 2631-1 / ISO 8041-1 weighting (frequencies in Hz).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsoParams {
    pub f1: f64,
    pub f2: f64,
    pub f3: f64,
    pub f4: f64,
    pub q4: f64,
    /// Upward step (f5, Q5, f6, Q6), Wk only.
    pub step: Option<(f64, f64, f64, f64)>,
}

/// Wk, reference §3.1 (Annex B to 0.003 dB). f6 = 3.35 and Q5 = Q6 = 0.91 exactly: the
/// circulating 3.3 / 0.94 variants are off by 0.27 / 0.28 dB (§8).
pub const WK: IsoParams = IsoParams {
    f1: 0.4,
    f2: 100.0,
    f3: 12.5,
    f4: 12.5,
    q4: 0.63,
    step: Some((2.37, 0.91, 3.35, 0.91)),
};
/// Wd, reference §3.1.
pub const WD: IsoParams = IsoParams { f1: 0.4, f2: 100.0, f3: 2.0, f4: 2.0, q4: 0.63, step: None };
/// Wm, reference §3.1: f1 = 0.7943 Hz (not 5/2π = 0.7958, which costs 0.023 dB).
pub const WM: IsoParams =
    IsoParams { f1: 0.7943, f2: 100.0, f3: 5.684, f4: 5.684, q4: 0.5, step: None };

impl IsoParams {
    /// H(j2πf), dimensionless.
    pub fn response(&self, f: f64) -> Complex64 {
        let p = Complex64::new(0.0, 2.0 * PI * f);
        let w = |fx: f64| 2.0 * PI * fx;
        let one = Complex64::new(1.0, 0.0);
        let (w1, w2, w3, w4) = (w(self.f1), w(self.f2), w(self.f3), w(self.f4));
        if f == 0.0 {
            return Complex64::new(0.0, 0.0);
        }
        let hh = one / (one + SQRT_2 * w1 / p + (w1 / p) * (w1 / p));
        let hl = one / (one + SQRT_2 * p / w2 + (p / w2) * (p / w2));
        let ht = (one + p / w3) / (one + p / (self.q4 * w4) + (p / w4) * (p / w4));
        let hs = match self.step {
            Some((f5, q5, f6, q6)) => {
                let (w5, w6) = (w(f5), w(f6));
                (p * p + p * w5 / q5 + w5 * w5) / (p * p + p * w6 / q6 + w6 * w6)
            }
            None => one,
        };
        hh * hl * ht * hs
    }
}

/// GB 10071 table of the 1985 z weighting, dB, bands n = 0…19 (1–80 Hz), reference §3.4.
const Z1985_GB_DB: [f64; 20] = [
    -6.0, -5.0, -4.0, -3.0, -2.0, -1.0, 0.0, 0.0, 0.0, 0.0, -2.0, -4.0, -6.0, -8.0, -10.0, -12.0,
    -14.0, -16.0, -18.0, -20.0,
];
/// JGJ/T 170-2009 §5.1.3 weights, dB, bands n = 6…23 (4–200 Hz), reference §3.4.
const JGJ170_DB: [f64; 18] = [
    0.0, 0.0, 0.0, 0.0, 0.0, -1.0, -2.0, -4.0, -6.0, -8.0, -10.0, -12.0, -14.0, -17.0, -21.0,
    -25.0, -30.0, -36.0,
];

/// The ISO 2631-1:1985 z asymptote (linear factor) at `f` Hz; `None` outside 1–80 Hz.
/// Band edges of the definition are taken at the exact band limits of 1 and 80 Hz nominal.
pub fn z1985_asymptote(f: f64) -> Option<f64> {
    let (lo, hi) = (Band::new(0).lower_hz, Band::new(19).upper_hz);
    if !(lo..=hi).contains(&f) {
        None
    } else if f < 4.0 {
        Some(0.5 * f.sqrt())
    } else if f <= 8.0 {
        Some(1.0)
    } else {
        Some(8.0 / f)
    }
}

impl Weighting {
    /// The ISO parameters, for the transfer-function weightings.
    pub fn iso_params(self) -> Option<IsoParams> {
        match self {
            Weighting::Wk => Some(WK),
            Weighting::Wd => Some(WD),
            Weighting::Wm => Some(WM),
            Weighting::Z1985 | Weighting::Jgj170 => None,
        }
    }

    /// Complex response at `f` Hz where a per-frequency definition exists: the exact H for
    /// Wk/Wd/Wm; the (real, zero-phase) asymptote for Z1985 inside 1–80 Hz, 0 outside; `None`
    /// for JGJ/T 170, which is defined per band only.
    pub fn response(self, f: f64) -> Option<Complex64> {
        match self {
            Weighting::Z1985 => Some(Complex64::new(z1985_asymptote(f).unwrap_or(0.0), 0.0)),
            Weighting::Jgj170 => None,
            w => w.iso_params().map(|p| p.response(f)),
        }
    }

    /// Gain at `f` Hz, dB, where defined per frequency.
    pub fn gain_db(self, f: f64) -> Option<f64> {
        self.response(f).map(|h| 20.0 * h.norm().log10())
    }

    /// Gain for a whole band, dB: |H(f_m)| at the exact centre for Wk/Wd/Wm, the GB table for
    /// Z1985 (see [`band_gain_db_z1985`](Self::band_gain_db_z1985) for the asymptote), the
    /// JGJ table for Jgj170. `None` where the weighting is not defined for the band.
    pub fn band_gain_db(self, band: &Band) -> Option<f64> {
        match self {
            Weighting::Z1985 => Self::band_gain_db_z1985(band, Z1985Form::GbTable),
            Weighting::Jgj170 => {
                usize::try_from(band.n - 6).ok().and_then(|i| JGJ170_DB.get(i)).copied()
            }
            w => w.gain_db(band.center_hz),
        }
    }

    /// The 1985 z band gain in the chosen form, dB; `None` outside 1–80 Hz.
    pub fn band_gain_db_z1985(band: &Band, form: Z1985Form) -> Option<f64> {
        match form {
            Z1985Form::GbTable => {
                usize::try_from(band.n).ok().and_then(|i| Z1985_GB_DB.get(i)).copied()
            }
            Z1985Form::Asymptote => z1985_asymptote(band.center_hz).map(|g| 20.0 * g.log10()),
        }
    }
}

/// Smallest length ≥ `n` of the form 2^a·3^b·5^c (fast for rustfft).
pub fn next_fast_len(n: usize) -> usize {
    let mut best = usize::MAX;
    let mut p5 = 1usize;
    while p5 < 2 * n.max(1) {
        let mut p35 = p5;
        while p35 < 2 * n.max(1) {
            let mut m = p35;
            while m < n {
                m *= 2;
            }
            best = best.min(m);
            p35 *= 3;
        }
        p5 *= 5;
    }
    best
}

/// Applies `weighting` to a whole record `x` (m/s²) sampled at `fs` Hz: exact H(f) on the FFT
/// of the record zero-padded by [`WEIGHTING_PAD_S`], as causal filtering from rest. Returns the
/// weighted signal (m/s², f64, same length). The record mean is removed first. JGJ/T 170 has
/// no per-frequency form and is an error; Z1985 uses the asymptote with zero phase.
pub fn apply_weighting(x: &[f32], fs: f64, weighting: Weighting) -> Result<Vec<f64>, DspError> {
    check_fs(fs)?;
    check_finite(x)?;
    if weighting == Weighting::Jgj170 {
        return Err(DspError::BadFilterDesign {
            what: "jgj170 weights are defined per band only, not per frequency".into(),
        });
    }
    if x.is_empty() {
        return Ok(Vec::new());
    }
    let pad = (WEIGHTING_PAD_S * fs).ceil() as usize;
    // A power of two: records of similar length share the transform length, so the cached plan
    // and weighting table are reused (more padding than the minimum changes nothing but speed).
    let m = (x.len() + pad).next_power_of_two();
    let (fwd, inv) = super::plans::pair_f64(m);
    let table = super::plans::weighting_table(weighting, m, fs);
    // The record mean is removed first: every weighting here has H(0) = 0 anyway, and a DC
    // offset would otherwise enter as a step at the record start (and end) whose high-pass
    // transient dominates running RMS and MTVV.
    let mean = x.iter().map(|&v| f64::from(v)).sum::<f64>() / x.len() as f64;
    let mut buf = fwd.make_input_vec();
    for (b, &v) in buf.iter_mut().zip(x) {
        *b = f64::from(v) - mean;
    }
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut buf, &mut spec).map_err(|e| DspError::Fft(e.to_string()))?;
    let last = spec.len() - 1;
    for (k, (s, h)) in spec.iter_mut().zip(table.iter()).enumerate() {
        *s *= h / m as f64;
        if k == 0 || (k == last && m % 2 == 0) {
            // DC and (even m) Nyquist must be real for a real inverse transform
            s.im = 0.0;
        }
    }
    inv.process(&mut spec, &mut buf).map_err(|e| DspError::Fft(e.to_string()))?;
    buf.truncate(x.len());
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn db(x: f64) -> f64 {
        20.0 * x.log10()
    }

    /// ISO 8041-1:2017 Annex B at exact centres 10^(n/10), within 0.01 dB.
    #[test]
    fn annex_b_factors() {
        let cases: &[(Weighting, i32, f64)] = &[
            (Weighting::Wk, 0, 0.4825),
            (Weighting::Wk, 6, 0.9648),
            (Weighting::Wk, 8, 1.054),
            (Weighting::Wk, 10, 0.9884),
            (Weighting::Wk, 20, 0.08873),
            (Weighting::Wk, 23, 0.01528),
            (Weighting::Wm, 0, 0.8329),
            (Weighting::Wm, 2, 0.9342),
        ];
        let mut worst: f64 = 0.0;
        for &(w, n, want) in cases {
            let f = 10f64.powf(n as f64 / 10.0);
            let got = w.response(f).unwrap().norm();
            let err = db(got / want);
            assert!(err.abs() < 0.01, "{w:?} n={n}: {got} vs {want} ({err:+.4} dB)");
            worst = worst.max(err.abs());
        }
        eprintln!("worst Annex B error {worst:.5} dB");
        assert!(worst < 0.005, "worst Annex B error {worst:.4} dB");
    }

    /// reference §3.4 columns for Wk, Wd, Wm, the 1985 z forms and JGJ, ±0.01 dB.
    #[test]
    fn table_3_4_columns() {
        // (n, z1985 table, z1985 asymptote, Wk, Wd, Wm, JGJ)
        type Row = (i32, Option<f64>, Option<f64>, f64, f64, f64, Option<f64>);
        let rows: &[Row] = &[
            (0, Some(-6.0), Some(-6.02), -6.33, 0.10, -1.59, None),
            (3, Some(-3.0), Some(-3.02), -5.50, -1.00, -0.61, None),
            (6, Some(0.0), Some(-0.02), -0.31, -5.78, -1.74, Some(0.0)),
            (8, Some(0.0), Some(0.0), 0.46, -9.83, -3.49, Some(0.0)),
            (10, Some(-2.0), Some(-1.94), -0.10, -13.91, -6.12, Some(0.0)),
            (12, Some(-6.0), Some(-5.94), -2.22, -17.95, -9.44, Some(-2.0)),
            (18, Some(-18.0), Some(-17.94), -14.62, -30.62, -21.58, Some(-14.0)),
            (19, Some(-20.0), Some(-19.94), -17.47, -33.43, -24.38, Some(-17.0)),
            (22, None, None, -30.69, -46.62, -37.55, Some(-30.0)),
            (23, None, None, -36.32, -52.24, -43.18, Some(-36.0)),
        ];
        let close = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => (a - b).abs() < 0.01,
            (None, None) => true,
            _ => false,
        };
        for &(n, zt, za, wk, wd, wm, jgj) in rows {
            let b = Band::new(n);
            assert!(close(Weighting::Z1985.band_gain_db(&b), zt), "z table n={n}");
            let a = Weighting::band_gain_db_z1985(&b, Z1985Form::Asymptote);
            assert!(close(a, za), "z asymptote n={n}: {a:?}");
            for (w, want) in [(Weighting::Wk, wk), (Weighting::Wd, wd), (Weighting::Wm, wm)] {
                let got = w.band_gain_db(&b).unwrap();
                assert!((got - want).abs() < 0.01, "{w:?} n={n}: {got:.3} vs {want}");
            }
            assert!(close(Weighting::Jgj170.band_gain_db(&b), jgj), "jgj n={n}");
        }
        assert_eq!(Weighting::Jgj170.band_gain_db(&Band::new(5)), None);
        assert_eq!(Weighting::Jgj170.band_gain_db(&Band::new(24)), None);
    }

    #[test]
    fn serde_names() {
        assert_eq!(serde_json::to_string(&Weighting::Jgj170).unwrap(), "\"jgj170\"");
        assert_eq!(serde_json::to_string(&Z1985Form::GbTable).unwrap(), "\"gb_table\"");
    }

    /// The frequency-domain application equals |H|·sin(ωt + arg H) after the transient.
    #[test]
    fn time_domain_weighting_of_a_tone() {
        let fs = 1024.0;
        for (w, f) in [(Weighting::Wk, 10.0), (Weighting::Wk, 1.0), (Weighting::Wd, 2.0)] {
            let x: Vec<f32> =
                (0..20 * 1024).map(|i| (2.0 * PI * f * i as f64 / fs).sin() as f32).collect();
            let y = apply_weighting(&x, fs, w).unwrap();
            let h = w.response(f).unwrap();
            let mut max_err: f64 = 0.0;
            for (i, &v) in y.iter().enumerate().skip(10 * 1024) {
                let want = h.norm() * (2.0 * PI * f * i as f64 / fs + h.arg()).sin();
                max_err = max_err.max((v - want).abs());
            }
            assert!(max_err < 1e-3 * h.norm(), "{w:?} {f} Hz: {max_err}");
        }
        assert!(apply_weighting(&[0.0; 8], fs, Weighting::Jgj170).is_err());
    }

    #[test]
    fn fast_len() {
        assert_eq!(next_fast_len(1000), 1000);
        assert_eq!(next_fast_len(1001), 1024);
        assert_eq!(next_fast_len(7), 8);
        assert_eq!(next_fast_len(17), 18);
    }
}
