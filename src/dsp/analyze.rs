//! The top-level analysis of one axis of a record, and the streaming Welch band analyser.
//!
//! Owns the composition of the pieces: which method measures which band (FFT, filter bank or the
//! hybrid of both, reference §2.3), the overall figures of a record (RMS, peak, crest factor,
//! VAL, VLz,max, Wk-weighted a_w, MTVV, VDV), and [`WelchBandAnalyzer`], the allocation-free hot
//! path (plan reused, bin→band weights computed once per window length) for long or streamed
//! records. It does not decide what a criterion does with the levels (`criteria/`), nor where
//! pass-bys begin and end (`detect/`).
//!
//! Decisions:
//! * **Window 8 s by default.** At fs = 1024 Hz that is Δf = 0.125 Hz, which resolves the FFT
//!   bands from 2.5 Hz (n ≥ 4, ≥ 4 bins; reference §2.3) and still fits two 50 %-overlapped
//!   segments into a 12 s metro pass-by. Bands below that are measured by the filter bank in the
//!   default [`MethodChoice::Hybrid`] mode.
//! * **Record shorter than the window.** The window shrinks to the record (even length); the
//!   `resolved` flags then say which bands this costs. (The lower-level [`super::spectrum`] API
//!   returns an error instead.)
//! * **Mean removal.** The record mean (gravity on z, sensor offset) is removed before the overall
//!   figures and before weighting; otherwise the abrupt record start is a step into the Wk
//!   0.4 Hz high-pass whose transient dominates MTVV.
//! * **MTVV priming.** The slow detector is primed with the mean square of the first τ = 1 s of
//!   the weighted record, a stand-in for the background level (reference §6), so the start-up
//!   deficit does not hide an early maximum and a zero start does not bias it.
//! * **Velocity of filter-bank bands** is a_band/(2πf_m), exact for a tone at f_m; FFT bands use
//!   the bin-wise ÷(2πf_k)² of [`super::bandmap`].

use super::bandmap::BandMap;
use super::filterbank::{FilterBank, FilterBankConfig};
use super::levels::{accel_level, stats};
use super::octave::bands;
use super::running::{mtvv, vdv, vlz_max, window_len, VlzWeighting, TAU_SLOW_S};
use super::spectrum::{WelchAnalyzer, WelchOptions};
use super::weighting::{apply_weighting, Weighting};
use super::{check_finite, check_fs, check_positive, Band, BandMethod, BandSpectrum, DspError};
use crate::units::Decibel;
use std::f64::consts::PI;

/// Which method measures the bands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodChoice {
    /// Welch FFT with fractional edge bins for every band.
    Fft,
    /// The time-domain filter bank for every band.
    FilterBank,
    /// Filter bank for bands with n ≤ `split_n`, FFT above; with `split_n = None` (default) the
    /// filter bank takes exactly the bands the FFT window does not resolve.
    Hybrid { split_n: Option<i32> },
}

impl Default for MethodChoice {
    fn default() -> Self {
        MethodChoice::Hybrid { split_n: None }
    }
}

/// Parameters of [`analyze_axis`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisConfig {
    /// FFT window, s. Default 8 s (see the module docs).
    pub window_s: f64,
    /// Welch overlap in [0, 1). Default 0.5 (Hann).
    pub overlap: f64,
    /// Lowest band number (f_m = 10^(n/10) Hz). Default 0 (1 Hz).
    pub n_lo: i32,
    /// Highest band number; bands above Nyquist are dropped. Default 24 (250 Hz).
    pub n_hi: i32,
    pub method: MethodChoice,
    /// The VLz weighting; recorded in [`Overall::vlz_weighting`].
    pub vlz_weighting: VlzWeighting,
    /// Hop of the 1 s VLz segments, s. Default 1 s (HJ 453 practice: consecutive 1 s segments).
    pub vlz_hop_s: f64,
    pub filter_bank: FilterBankConfig,
}

impl Default for AnalysisConfig {
    fn default() -> Self {
        AnalysisConfig {
            window_s: 8.0,
            overlap: 0.5,
            n_lo: 0,
            n_hi: 24,
            method: MethodChoice::default(),
            vlz_weighting: VlzWeighting::default(),
            vlz_hop_s: 1.0,
            filter_bank: FilterBankConfig::default(),
        }
    }
}

/// Whole-record figures of one axis.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Overall {
    /// Record mean that was removed (gravity, offset), m/s².
    pub mean: f64,
    /// RMS acceleration about the mean, unweighted, m/s².
    pub accel_rms: f64,
    /// max |a − mean|, m/s².
    pub peak: f64,
    /// peak/RMS.
    pub crest_factor: f64,
    /// VAL = 20·lg(accel_rms/1e-6 m/s²), unweighted.
    pub val_db: Decibel,
    /// Maximum 1 s VLz over the record; `None` if the record is shorter than 1 s.
    pub vlz_db: Option<Decibel>,
    /// The weighting VLz used.
    pub vlz_weighting: VlzWeighting,
    /// Wk-weighted whole-record RMS a_w, m/s².
    pub aw_wk: f64,
    /// Maximum slow (τ = 1 s) running RMS of the Wk-weighted signal, m/s².
    pub mtvv: f64,
    /// Vibration dose value of the Wk-weighted signal, m/s^1.75.
    pub vdv: f64,
}

/// The analysis of one axis.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct AxisAnalysis {
    pub spectrum: BandSpectrum,
    pub overall: Overall,
    /// FFT window actually used, samples (shrunk to the record if needed).
    pub nfft: usize,
    /// Welch segments averaged.
    pub segments: usize,
}

/// Bands n_lo..=n_hi capped below Nyquist.
pub(crate) fn capped_bands(n_lo: i32, n_hi: i32, fs: f64) -> Result<Vec<Band>, DspError> {
    let b: Vec<Band> = bands(n_lo, n_hi).into_iter().filter(|b| b.upper_hz < fs / 2.0).collect();
    if b.is_empty() {
        Err(DspError::EmptyBandRange { n_lo, n_hi })
    } else {
        Ok(b)
    }
}

/// Per band: whether `method` measures it with the filter bank, given which bands the FFT
/// window resolves.
pub(crate) fn bank_bands_mask(
    bands: &[Band],
    resolved: &[bool],
    method: MethodChoice,
) -> Vec<bool> {
    bands
        .iter()
        .zip(resolved)
        .map(|(b, &res)| match method {
            MethodChoice::Fft => false,
            MethodChoice::FilterBank => true,
            MethodChoice::Hybrid { split_n: Some(s) } => b.n <= s,
            MethodChoice::Hybrid { split_n: None } => !res,
        })
        .collect()
}

/// Analyses one axis `x` (m/s²) sampled at `fs` Hz: 1/3-octave band spectrum plus overall
/// figures. Errors on a non-finite sample ([`DspError::NonFinite`]), a bad rate, an empty band
/// range or a record of fewer than 2 samples.
pub fn analyze_axis(x: &[f32], fs: f64, cfg: &AnalysisConfig) -> Result<AxisAnalysis, DspError> {
    check_fs(fs)?;
    check_positive("window_s", cfg.window_s)?;
    check_positive("vlz_hop_s", cfg.vlz_hop_s)?;
    check_finite(x)?;
    if x.len() < 2 {
        return Err(DspError::RecordTooShort { record: x.len(), needed: 2, what: "analysis" });
    }
    let band_list = capped_bands(cfg.n_lo, cfg.n_hi, fs)?;
    let nb = band_list.len();
    let nfft = window_len(cfg.window_s, fs).min(x.len() - x.len() % 2);

    // FFT path for every band (cheap; also decides what the hybrid hands to the bank)
    let opts = WelchOptions { overlap: cfg.overlap, ..Default::default() };
    let mut welch = WelchAnalyzer::with_options(fs, nfft, opts)?;
    let segments = welch.add_record(x)?;
    let psd = welch.psd();
    let map = BandMap::new(fs, nfft, &band_list)?;
    let a_ms = map.accel_mean_square(&psd.g);
    let v_ms = map.velocity_mean_square(&psd.g);

    let use_bank = bank_bands_mask(&band_list, map.resolved(), cfg.method);
    let mut spectrum = BandSpectrum {
        bands: band_list.clone(),
        accel_rms: a_ms.iter().map(|m| m.sqrt()).collect(),
        velocity_rms: v_ms.iter().map(|m| m.sqrt()).collect(),
        resolved: map.resolved().to_vec(),
        method: vec![BandMethod::Fft; nb],
    };
    let bank_bands: Vec<Band> =
        band_list.iter().zip(&use_bank).filter(|(_, &u)| u).map(|(b, _)| *b).collect();
    if !bank_bands.is_empty() {
        let bank = FilterBank::new(fs, &bank_bands, cfg.filter_bank)?;
        let out = bank.analyze(x)?;
        let idx = (0..nb).filter(|&i| use_bank[i]);
        for (j, i) in idx.enumerate() {
            let a = out.mean_square[j].sqrt();
            spectrum.accel_rms[i] = a;
            spectrum.velocity_rms[i] = a / (2.0 * PI * band_list[i].center_hz);
            spectrum.resolved[i] = out.resolved[j];
            spectrum.method[i] = BandMethod::FilterBank;
        }
    }

    // overall figures
    let st = stats(x)?;
    let centred: Vec<f32> = x.iter().map(|&v| (f64::from(v) - st.mean) as f32).collect();
    let vlz_db = if x.len() as f64 >= fs {
        Some(vlz_max(&centred, fs, cfg.vlz_weighting, cfg.vlz_hop_s)?.level)
    } else {
        None
    };
    let aw = apply_weighting(&centred, fs, Weighting::Wk)?;
    let aw_wk = super::levels::rms(&aw);
    let prime_len = ((TAU_SLOW_S * fs) as usize).clamp(1, aw.len());
    let prime_ms = aw[..prime_len].iter().map(|v| v * v).sum::<f64>() / prime_len as f64;
    let overall = Overall {
        mean: st.mean,
        accel_rms: st.rms,
        peak: st.peak,
        crest_factor: st.crest_factor,
        val_db: accel_level(st.rms),
        vlz_db,
        vlz_weighting: cfg.vlz_weighting,
        aw_wk,
        mtvv: mtvv(&aw, fs, TAU_SLOW_S, prime_ms)?,
        vdv: vdv(&aw, fs)?,
    };
    Ok(AxisAnalysis { spectrum, overall, nfft, segments })
}

/// Welch band analyser for long or streamed records: one FFT plan, window and bin→band weight
/// table per window length, reused; no allocation per segment.
///
/// Two ways to feed it: [`record_mean_square_into`](Self::record_mean_square_into) for a whole
/// record, or [`push`](Self::push) for blocks of any size (it keeps the last window in a
/// buffer and analyses a segment every hop) followed by
/// [`take_mean_square_into`](Self::take_mean_square_into).
#[derive(Debug)]
pub struct WelchBandAnalyzer {
    welch: WelchAnalyzer,
    map: BandMap,
    g: Vec<f64>,
    /// The most recent samples, at most nfft of them (the overlap carried into the next segment).
    buf: Vec<f32>,
}

impl WelchBandAnalyzer {
    /// Analyser for windows of `window_s` seconds, `overlap` in [0, 1), and `bands` (below
    /// Nyquist) at `fs` Hz.
    pub fn new(
        fs: f64,
        window_s: f64,
        overlap: f64,
        bands: &[Band],
    ) -> Result<WelchBandAnalyzer, DspError> {
        check_positive("window_s", window_s)?;
        let nfft = window_len(window_s, fs);
        let welch =
            WelchAnalyzer::with_options(fs, nfft, WelchOptions { overlap, ..Default::default() })?;
        let map = BandMap::new(fs, nfft, bands)?;
        Ok(WelchBandAnalyzer {
            g: vec![0.0; welch.n_bins()],
            buf: Vec::with_capacity(nfft),
            welch,
            map,
        })
    }
    pub fn band_map(&self) -> &BandMap {
        &self.map
    }
    pub fn nfft(&self) -> usize {
        self.welch.nfft()
    }

    /// Averaged band mean squares of a whole record: acceleration ((m/s²)²) and velocity
    /// ((m/s)²) into the two slices (one entry per band). Returns the number of segments.
    pub fn record_mean_square_into(
        &mut self,
        x: &[f32],
        accel: &mut [f64],
        velocity: &mut [f64],
    ) -> Result<usize, DspError> {
        self.welch.reset();
        let n = self.welch.add_record(x)?;
        self.welch.psd_into(&mut self.g);
        self.map.accel_mean_square_into(&self.g, accel);
        self.map.velocity_mean_square_into(&self.g, velocity);
        self.welch.reset();
        Ok(n)
    }

    /// Acceleration band mean squares of three axes (an absent axis is empty and gives an
    /// empty vector).
    pub fn triaxial(&mut self, axes: [&[f32]; 3]) -> Result<[Vec<f64>; 3], DspError> {
        let nb = self.map.bands().len();
        let mut out: [Vec<f64>; 3] = Default::default();
        let mut vel = vec![0.0; nb];
        for (o, x) in out.iter_mut().zip(axes) {
            if !x.is_empty() {
                o.resize(nb, 0.0);
                self.record_mean_square_into(x, o, &mut vel)?;
            }
        }
        Ok(out)
    }

    /// Feeds a block of samples (m/s²); analyses every segment completed. Returns the number
    /// of segments analysed by this call.
    pub fn push(&mut self, block: &[f32]) -> Result<usize, DspError> {
        check_finite(block)?;
        let (nfft, hop) = (self.welch.nfft(), self.welch.hop());
        let mut done = 0;
        let mut rest = block;
        while !rest.is_empty() {
            let take = (nfft - self.buf.len()).min(rest.len());
            self.buf.extend_from_slice(&rest[..take]);
            rest = &rest[take..];
            if self.buf.len() == nfft {
                // the whole block was checked for finiteness above
                self.welch.add_segment_unchecked(&self.buf)?;
                done += 1;
                // keep the overlapping tail for the next segment
                // (hop ≤ nfft by construction of WelchAnalyzer)
                self.buf.copy_within(hop.., 0);
                self.buf.truncate(nfft - hop);
            }
        }
        Ok(done)
    }

    /// Band mean squares averaged over the segments pushed since the last take, then resets
    /// the average (the sample buffer is kept). Returns the number of segments averaged.
    pub fn take_mean_square_into(&mut self, accel: &mut [f64], velocity: &mut [f64]) -> usize {
        let n = self.welch.segments();
        self.welch.psd_into(&mut self.g);
        self.map.accel_mean_square_into(&self.g, accel);
        self.map.velocity_mean_square_into(&self.g, velocity);
        self.welch.reset();
        n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tones(fs: f64, secs: f64, freqs: &[f64], offset: f64) -> Vec<f32> {
        (0..(secs * fs) as usize)
            .map(|i| {
                let t = i as f64 / fs;
                (offset + freqs.iter().map(|f| (2.0 * PI * f * t).sin()).sum::<f64>()) as f32
            })
            .collect()
    }

    fn db(a: f64) -> f64 {
        20.0 * (a / 1e-6).log10()
    }

    #[test]
    fn hybrid_reads_tones_in_low_and_high_bands() {
        let fs = 1024.0;
        let freqs = [1.0, 1.9952623, 10.0, 100.0];
        let x = tones(fs, 60.0, &freqs, 9.81);
        let a = analyze_axis(&x, fs, &AnalysisConfig::default()).unwrap();
        let s = &a.spectrum;
        assert_eq!(s.bands.len(), 25);
        for (i, b) in s.bands.iter().enumerate() {
            if [0, 3, 10, 20].contains(&b.n) {
                let e = db(s.accel_rms[i]) - 116.990;
                assert!(e.abs() < 0.2, "n={} {e:+.3} dB via {:?}", b.n, s.method[i]);
                assert!(s.resolved[i], "n={}", b.n);
            }
        }
        // 8 s windows: n ≤ 3 go to the filter bank, n ≥ 4 stay FFT
        assert_eq!(s.method[3], BandMethod::FilterBank);
        assert_eq!(s.method[4], BandMethod::Fft);
        let v10 = s.velocity_rms[10];
        assert!((v10 / (std::f64::consts::FRAC_1_SQRT_2 / (20.0 * PI)) - 1.0).abs() < 0.01);
        assert!((a.overall.mean - 9.81).abs() < 2e-3, "{}", a.overall.mean);
        assert!((a.overall.accel_rms - 2.0f64.sqrt()).abs() < 1e-3, "{}", a.overall.accel_rms);
        assert_eq!(a.nfft, 8192);
        assert_eq!(a.segments, 14);
    }

    #[test]
    fn fft_only_flags_unresolved_low_bands() {
        let fs = 1024.0;
        let x = tones(fs, 20.0, &[10.0], 0.0);
        let cfg = AnalysisConfig { method: MethodChoice::Fft, ..Default::default() };
        let a = analyze_axis(&x, fs, &cfg).unwrap();
        assert!(!a.spectrum.resolved[0] && a.spectrum.resolved[10]);
        assert!(a.spectrum.method.iter().all(|m| *m == BandMethod::Fft));
        let cfg = AnalysisConfig { method: MethodChoice::Hybrid { split_n: Some(10) }, ..cfg };
        let a = analyze_axis(&x, fs, &cfg).unwrap();
        assert_eq!(a.spectrum.method[10], BandMethod::FilterBank);
        assert_eq!(a.spectrum.method[11], BandMethod::Fft);
        assert!((db(a.spectrum.accel_rms[10]) - 116.990).abs() < 0.2);
    }

    #[test]
    fn overall_figures_of_a_steady_tone() {
        let fs = 1024.0;
        let f = 10f64.powf(0.8); // 6.31 Hz, Wk 1.054 (Annex B)
        let x = tones(fs, 30.0, &[f], 9.81);
        let cfg = AnalysisConfig { vlz_weighting: VlzWeighting::Wk1997, ..Default::default() };
        let o = analyze_axis(&x, fs, &cfg).unwrap().overall;
        assert!((o.val_db.value - 116.990).abs() < 0.01, "{}", o.val_db.value);
        assert!((o.crest_factor - 2f64.sqrt()).abs() < 3e-3, "{}", o.crest_factor);
        let want_aw = std::f64::consts::FRAC_1_SQRT_2 * 1.054;
        assert!((o.aw_wk / want_aw - 1.0).abs() < 0.005, "{} vs {want_aw}", o.aw_wk);
        // steady tone, primed detector: MTVV ≈ a_w within the ripple (1/√(1+(4πf)²) ≈ 1.3 %)
        assert!(o.mtvv / o.aw_wk > 0.995 && o.mtvv / o.aw_wk < 1.01, "{} {}", o.mtvv, o.aw_wk);
        let want_vdv = (1.054f64.powi(4) * 3.0 / 8.0 * 30.0).powf(0.25);
        assert!((o.vdv / want_vdv - 1.0).abs() < 0.01, "{} vs {want_vdv}", o.vdv);
        assert_eq!(o.vlz_weighting, VlzWeighting::Wk1997);
        let vlz = o.vlz_db.unwrap().value;
        assert!((vlz - (116.990 + 0.46)).abs() < 0.1, "{vlz}");
    }

    #[test]
    fn short_records_and_bad_input() {
        let fs = 1024.0;
        let x = tones(fs, 5.0, &[50.0], 0.0);
        let a = analyze_axis(&x, fs, &AnalysisConfig::default()).unwrap();
        assert_eq!(a.nfft, 5120);
        assert!(!a.spectrum.resolved[0]);
        let i50 = a.spectrum.bands.iter().position(|b| b.n == 17).unwrap();
        assert!((db(a.spectrum.accel_rms[i50]) - 116.990).abs() < 0.01);
        let mut y = x.clone();
        y[777] = f32::NAN;
        assert_eq!(
            analyze_axis(&y, fs, &AnalysisConfig::default()).unwrap_err(),
            DspError::NonFinite { index: 777 }
        );
        // 250 Hz (f2 = 282 Hz) is dropped at fs = 512 Hz
        let a = analyze_axis(&tones(512.0, 10.0, &[5.0], 0.0), 512.0, &AnalysisConfig::default())
            .unwrap();
        assert_eq!(a.spectrum.bands.last().map(|b| b.n), Some(23));
        assert!(a.overall.vlz_db.is_some());
        let a = analyze_axis(&x[..512], fs, &AnalysisConfig::default()).unwrap();
        assert_eq!(a.overall.vlz_db, None);
        let bad = AnalysisConfig { window_s: f64::NAN, ..Default::default() };
        assert!(matches!(
            analyze_axis(&x, fs, &bad),
            Err(DspError::BadParameter { name: "window_s", .. })
        ));
    }

    #[test]
    fn streaming_equals_whole_record() {
        use rand::{Rng, SeedableRng};
        let fs = 1024.0;
        let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let x: Vec<f32> = (0..40_000).map(|_| r.gen_range(-1.0f32..1.0)).collect();
        let bl = bands(0, 24);
        let mut wb = WelchBandAnalyzer::new(fs, 4.0, 0.5, &bl).unwrap();
        let (mut a1, mut v1) = (vec![0.0; 25], vec![0.0; 25]);
        let n1 = wb.record_mean_square_into(&x, &mut a1, &mut v1).unwrap();
        let mut n2 = 0;
        let mut pos = 0;
        for size in [1usize, 100, 4095, 7, 20_000].iter().cycle() {
            if pos >= x.len() {
                break;
            }
            let end = (pos + size).min(x.len());
            n2 += wb.push(&x[pos..end]).unwrap();
            pos = end;
        }
        let (mut a2, mut v2) = (vec![0.0; 25], vec![0.0; 25]);
        assert_eq!(wb.take_mean_square_into(&mut a2, &mut v2), n2);
        assert_eq!(n1, n2);
        assert_eq!(n1, 1 + (40_000 - 4096) / 2048);
        for i in 0..25 {
            assert!((a1[i] / a2[i] - 1.0).abs() < 1e-12 && (v1[i] / v2[i] - 1.0).abs() < 1e-12);
        }
        let tri = wb.triaxial([&x, &[], &x[..10_000]]).unwrap();
        assert_eq!(tri[0], a1);
        assert!(tri[1].is_empty() && tri[2].len() == 25);
    }
}
