//! The daemon's interval analysis as a stateful, allocation-light analyser: the same numbers as
//! [`analyze_axis`] plus [`jgj_vlmax`](super::running::jgj_vlmax) and
//! [`vdb_max`](super::running::vdb_max) on each interval, at a fraction of the cost, and with the
//! filter-bank bands continuous across intervals.
//!
//! Owns the per-sensor analysis state between interval boundaries:
//!
//! * **FFT bands, statistics, VLz, JGJ VLmax, FTA VdB** are computed from the interval's samples
//!   when it closes, exactly as the batch functions do on that interval (tested against them):
//!   Welch over the interval with the configured window and overlap, 1 s Hann segments for the
//!   running maxima. What is shared: when the analysis window is 1 s, every segment's PSD is
//!   computed once and serves the Welch average, VLz (segments every `vlz_hop_s`) and the 1 s /
//!   0.25 s JGJ and VdB maxima; the FFT plans, windows and bin→band tables are built once.
//! * **Filter-bank bands** (the hybrid's low bands, which a 1 s window cannot resolve) come from a
//!   [`StreamingBank`] fed sample by sample: the start-up transient is paid once per continuous
//!   segment instead of once per interval, so after the first ≈ 20 s every interval is resolved
//!   down to 1 Hz (the batch bank, restarted on a 10 s interval, leaves the lowest bands
//!   unresolved every time). This is the one intended difference from [`analyze_axis`] on the
//!   interval alone.
//! * **Breaks.** [`IntervalAnalyzer::restart`] drops the open interval and the bank state (the
//!   caller calls it at a gap, a rate change or a flagged block).
//!
//! No IO and no clock: intervals are closed by the caller ([`IntervalAnalyzer::close`]).

use super::analyze::{analyze_axis, bank_bands_mask, capped_bands, AnalysisConfig, MethodChoice};
use super::bank_stream::StreamingBank;
use super::levels::{stats, Stats};
use super::running::{bands_below_nyquist, window_len};
use super::spectrum::{WelchAnalyzer, WelchOptions};
use super::weighting::Weighting;
use super::{check_finite, check_fs, BandMap, BandMethod, BandSpectrum, DspError, FilterBank};
use crate::units::{Decibel, LevelRef};
use std::f64::consts::PI;

/// Which single-number quantities the interval needs besides the spectrum (JGJ and VdB each
/// cost a pass over the 0.25 s-hop segments, so they are computed only for criteria using them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntervalOptions {
    pub analysis: AnalysisConfig,
    pub jgj_vlmax: bool,
    pub vdb_max: bool,
}

/// One closed interval.
#[derive(Debug, Clone, PartialEq)]
pub struct IntervalResult {
    pub spectrum: BandSpectrum,
    /// Mean, RMS and peak about the interval mean, m/s².
    pub stats: Stats,
    /// Maximum 1 s VLz, dB re 1e-6 m/s² (`None` below 1 s of record).
    pub vlz_db: Option<f64>,
    /// JGJ/T 170 VLmax, dB re 1e-6 m/s² (when asked for and ≥ 1 s of record).
    pub jgj_vlmax_db: Option<f64>,
    /// FTA VdB re 1 µin/s (when asked for and ≥ 1 s of record).
    pub vdb_max: Option<f64>,
    /// Samples in the interval.
    pub samples: usize,
}

/// JGJ and VdB segments: 1 s windows every 0.25 s (the functions' fixed arguments in the daemon).
const MAXIMA_HOP_S: f64 = 0.25;

/// The interval analyser of one axis at one rate.
pub struct IntervalAnalyzer {
    fs: f64,
    opts: IntervalOptions,
    bands: Vec<crate::dsp::Band>,
    /// Per analysis band: measured by the streaming bank.
    use_bank: Vec<bool>,
    bank: Option<StreamingBank>,
    /// Welch over the analysis window (shared with the 1 s segments when the window is 1 s).
    welch_nfft: usize,
    welch_hop: usize,
    welch_map: BandMap,
    /// 1 s segment analyser and its map over the bands of the maxima (0..=23 below Nyquist).
    seg: WelchAnalyzer,
    seg_map: BandMap,
    /// Own analyser when the analysis window is not 1 s.
    welch_own: Option<WelchAnalyzer>,
    vlz_gain: Vec<f64>,
    jgj_gain: Vec<f64>,
    vdb_band: Vec<bool>,
    buf: Vec<f32>,
    g: Vec<f64>,
    gsum: Vec<f64>,
    seg_a: Vec<f64>,
    seg_v: Vec<f64>,
    band_max: Vec<f64>,
}

impl std::fmt::Debug for IntervalAnalyzer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("IntervalAnalyzer")
            .field("fs", &self.fs)
            .field("bands", &self.bands.len())
            .field("buffered", &self.buf.len())
            .finish()
    }
}

impl IntervalAnalyzer {
    /// The analyser for rate `fs` Hz. Errors as [`analyze_axis`] would on the configuration.
    pub fn new(fs: f64, opts: IntervalOptions) -> Result<IntervalAnalyzer, DspError> {
        let cfg = &opts.analysis;
        check_fs(fs)?;
        super::check_positive("window_s", cfg.window_s)?;
        super::check_positive("vlz_hop_s", cfg.vlz_hop_s)?;
        let bands = capped_bands(cfg.n_lo, cfg.n_hi, fs)?;
        let welch_nfft = window_len(cfg.window_s, fs);
        let welch_map = BandMap::new(fs, welch_nfft, &bands)?;
        let use_bank = bank_bands_mask(&bands, welch_map.resolved(), cfg.method);
        let bank_bands: Vec<_> =
            bands.iter().zip(&use_bank).filter(|(_, &u)| u).map(|(b, _)| *b).collect();
        let bank = if bank_bands.is_empty() {
            None
        } else {
            Some(StreamingBank::new(FilterBank::new(fs, &bank_bands, cfg.filter_bank)?))
        };
        let n1 = window_len(1.0, fs);
        let seg = WelchAnalyzer::new(fs, n1)?;
        let seg_bands = bands_below_nyquist(0, 23, fs)?;
        let seg_map = BandMap::new(fs, n1, &seg_bands)?;
        let welch_opts = WelchOptions { overlap: cfg.overlap, ..Default::default() };
        let welch_own = if welch_nfft == n1 {
            None
        } else {
            Some(WelchAnalyzer::with_options(fs, welch_nfft, welch_opts)?)
        };
        let welch_hop = WelchAnalyzer::with_options(fs, welch_nfft, welch_opts)?.hop();
        let lin = |db: Option<f64>| db.map_or(0.0, |d| 10f64.powf(d / 10.0));
        let vlz_gain = seg_bands
            .iter()
            .map(|b| if b.n <= 19 { lin(cfg.vlz_weighting.band_gain_db(b)) } else { 0.0 })
            .collect();
        let jgj_gain = seg_bands
            .iter()
            .map(|b| {
                if (6..=23).contains(&b.n) {
                    Weighting::Jgj170.band_gain_db(b).unwrap_or(f64::NEG_INFINITY)
                } else {
                    f64::NAN
                }
            })
            .collect();
        let vdb_band = seg_bands.iter().map(|b| b.n <= 19).collect();
        let nbins = seg.n_bins();
        let nseg = seg_bands.len();
        Ok(IntervalAnalyzer {
            fs,
            opts,
            use_bank,
            bank,
            welch_nfft,
            welch_hop,
            welch_map,
            seg,
            seg_map,
            welch_own,
            vlz_gain,
            jgj_gain,
            vdb_band,
            buf: Vec::new(),
            g: vec![0.0; nbins],
            gsum: vec![0.0; nbins],
            seg_a: vec![0.0; nseg],
            seg_v: vec![0.0; nseg],
            band_max: vec![0.0; nseg],
            bands,
        })
    }

    /// Rate, Hz.
    pub fn fs(&self) -> f64 {
        self.fs
    }

    /// Samples in the open interval.
    pub fn buffered(&self) -> usize {
        self.buf.len()
    }

    /// Drops the open interval and the filter-bank state (a break in the signal).
    pub fn restart(&mut self) {
        self.buf.clear();
        if let Some(b) = &mut self.bank {
            b.restart();
        }
    }

    /// Adds samples (m/s²) to the open interval. Errors on a non-finite sample (nothing is
    /// added then).
    pub fn push(&mut self, x: &[f32]) -> Result<(), DspError> {
        check_finite(x)?;
        if let Some(b) = &mut self.bank {
            b.push(x)?;
        }
        self.buf.extend_from_slice(x);
        Ok(())
    }

    /// Closes the open interval: its analysis, then an empty interval is opened (the bank's
    /// filter state carries on). Errors on fewer than 2 samples.
    pub fn close(&mut self) -> Result<IntervalResult, DspError> {
        let x = std::mem::take(&mut self.buf);
        let r = self.analyse(&x);
        self.buf = x;
        self.buf.clear();
        r
    }

    fn analyse(&mut self, x: &[f32]) -> Result<IntervalResult, DspError> {
        let bank = self.bank.as_mut().map(|b| b.take());
        if x.len() < 2 {
            return Err(DspError::RecordTooShort { record: x.len(), needed: 2, what: "analysis" });
        }
        let st = stats(x)?;
        let fs = self.fs;
        let n1 = self.seg.nfft();
        let long = x.len() >= n1 && x.len() as f64 >= fs;
        let share = self.welch_own.is_none();
        let mut spectrum = if x.len() < self.welch_nfft {
            // interval shorter than the window: the batch analysis shrinks the window
            let mut cfg = self.opts.analysis;
            cfg.method = MethodChoice::Fft;
            analyze_axis(x, fs, &cfg)?.spectrum
        } else {
            BandSpectrum {
                bands: self.bands.clone(),
                accel_rms: Vec::new(),
                velocity_rms: Vec::new(),
                resolved: self.welch_map.resolved().to_vec(),
                method: vec![BandMethod::Fft; self.bands.len()],
            }
        };
        let full_welch = spectrum.accel_rms.is_empty();
        let vlz_hop = ((self.opts.analysis.vlz_hop_s * fs).round() as usize).max(1);
        let max_hop = ((MAXIMA_HOP_S * fs).round() as usize).max(1);
        let maxima = self.opts.jgj_vlmax || self.opts.vdb_max;
        self.gsum.iter_mut().for_each(|v| *v = 0.0);
        self.band_max.iter_mut().for_each(|v| *v = 0.0);
        let (mut welch_segs, mut vlz_best, mut vdb_best) = (0usize, f64::NEG_INFINITY, 0.0f64);
        if long || (share && full_welch) {
            // every grid in use is a multiple of the step
            let mut step = 0;
            for (on, hop) in
                [(share && full_welch, self.welch_hop), (long, vlz_hop), (long && maxima, max_hop)]
            {
                if on {
                    step = gcd(step, hop);
                }
            }
            let step = step.max(1);
            let mut p = 0;
            while p + n1 <= x.len() {
                let for_welch = share && full_welch && p % self.welch_hop == 0;
                let for_vlz = long && p % vlz_hop == 0;
                let for_max = long && maxima && p % max_hop == 0;
                if for_welch || for_vlz || for_max {
                    self.seg.reset();
                    self.seg.add_segment_unchecked(&x[p..p + n1])?;
                    self.seg.psd_into(&mut self.g);
                    if for_welch {
                        self.gsum.iter_mut().zip(&self.g).for_each(|(s, v)| *s += v);
                        welch_segs += 1;
                    }
                    if for_vlz || for_max {
                        self.seg_map.accel_mean_square_into(&self.g, &mut self.seg_a);
                    }
                    if for_vlz {
                        let s: f64 =
                            self.seg_a.iter().zip(&self.vlz_gain).map(|(m, g)| m * g).sum();
                        vlz_best =
                            vlz_best.max(Decibel::from_rms(s.sqrt(), LevelRef::Accel1um).value);
                    }
                    if for_max {
                        for (m, a) in self.band_max.iter_mut().zip(&self.seg_a) {
                            *m = m.max(*a);
                        }
                        if self.opts.vdb_max {
                            self.seg_map.velocity_mean_square_into(&self.g, &mut self.seg_v);
                            let v: f64 = self
                                .seg_v
                                .iter()
                                .zip(&self.vdb_band)
                                .filter(|(_, &u)| u)
                                .map(|(v, _)| v)
                                .sum();
                            vdb_best = vdb_best.max(v);
                        }
                    }
                }
                p += step;
            }
        }
        if full_welch {
            let g = if let Some(w) = &mut self.welch_own {
                w.reset();
                w.add_record(x)?;
                let mut g = vec![0.0; w.n_bins()];
                w.psd_into(&mut g);
                g
            } else {
                let k = 1.0 / welch_segs.max(1) as f64;
                self.gsum.iter().map(|v| v * k).collect()
            };
            let a = self.welch_map.accel_mean_square(&g);
            let v = self.welch_map.velocity_mean_square(&g);
            spectrum.accel_rms = a.iter().map(|m| m.sqrt()).collect();
            spectrum.velocity_rms = v.iter().map(|m| m.sqrt()).collect();
        }
        if let Some(out) = bank {
            let idx = (0..self.bands.len()).filter(|&i| self.use_bank[i]);
            for (j, i) in idx.enumerate() {
                let a = out.mean_square[j].sqrt();
                spectrum.accel_rms[i] = a;
                spectrum.velocity_rms[i] = a / (2.0 * PI * self.bands[i].center_hz);
                spectrum.resolved[i] = out.resolved[j];
                spectrum.method[i] = BandMethod::FilterBank;
            }
        }
        let jgj = (long && self.opts.jgj_vlmax).then(|| {
            self.band_max
                .iter()
                .zip(&self.jgj_gain)
                .filter(|(_, g)| !g.is_nan())
                .map(|(m, g)| Decibel::from_rms(m.sqrt(), LevelRef::Accel1um).value + g)
                .fold(f64::NEG_INFINITY, f64::max)
        });
        let vdb = (long && self.opts.vdb_max)
            .then(|| Decibel::from_rms(vdb_best.sqrt(), LevelRef::VelocityMicroInch).value);
        Ok(IntervalResult {
            spectrum,
            stats: st,
            vlz_db: long.then_some(vlz_best),
            jgj_vlmax_db: jgj,
            vdb_max: vdb,
            samples: x.len(),
        })
    }
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}
