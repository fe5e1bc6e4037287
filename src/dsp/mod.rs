//! Pure signal processing: windows, spectra, 1/3-octave bands, weightings, running RMS, levels.
//!
//! Everything here is a deterministic function of its inputs: no IO, no `.await`, no clock.
//! The analysis of a record or event window is [`analyze`] → [`BandSpectrum`]; the pieces are
//! public so that the daemon can run them incrementally. This file owns the shared result types
//! ([`BandMethod`], [`BandSpectrum`]) and the error type [`DspError`]; each concept lives in its
//! own file:
//!
//! * [`window`]: periodic/symmetric Hann and its S1, S2, ENBW constants (reference §2.1);
//! * [`spectrum`]: the allocation-free Welch PSD analyser on `realfft` (reference §2.2);
//! * [`bandmap`]: precomputed fractional bin→band weights and band mean squares (§2.2–2.3);
//! * [`filterbank`]: the decimated Butterworth 1/3-octave filter bank (§1.3–1.4);
//! * [`weighting`]: Wk, Wd, Wm, ISO 2631-1:1985 z and JGJ/T 170 weightings (§3);
//! * [`levels`]: RMS, peak, crest factor and dB levels with their references (§4);
//! * [`running`]: exponential/linear running RMS, MTVV, VDV, VLz,max, JGJ VLmax (§5.5, 5.6, 6);
//! * [`analyze`]: the top-level per-axis analysis and the streaming Welch band analyser;
//! * [`bank_stream`]: the filter bank run as a stream (state carried across blocks);
//! * [`plans`]: per-thread caches of FFT plans and weighting tables;
//! * [`interval`]: the daemon's per-interval analysis (the batch numbers, computed once per
//!   segment, with the streaming bank for the low bands).
//!
//! # Methods and choices
//!
//! * Bands: IEC 61260-1:2014 base 10, f_m = 10^(n/10) Hz, edges f_m·10^(±1/20). Nominal labels
//!   (0.8, 1, 1.25 … 3.15 … 250) are for display only; everything computes with exact values.
//! * Spectra: periodic Hann window w\[n\] = 0.5 − 0.5·cos(2πn/N) (the paper's Eq. 19 is the
//!   symmetric form; the difference is negligible for long windows and the symmetric one is an
//!   option). PSD G\[k\] = 2|X\[k\]|²/(fs·Σw²); band mean square = Σ G\[k\]·Δf with fractional
//!   weighting of edge bins (each bin's share of f_k ± Δf/2 inside the band). Energy scaling is
//!   used for band sums: squaring amplitude-scaled bins would over-read broadband power by
//!   +1.76 dB (tested). Welch averaging with 50 % overlap for records.
//! * FFT or filter bank: a band is resolved by the FFT when it holds at least 4 bins (the Hann
//!   main lobe). Unresolved bands are measured by a time-domain filter bank: 6th-order Butterworth
//!   band-passes in SOS form (prototype order 3), each band run at the lowest power-of-two
//!   decimated rate ≥ 20·f2 (12th-order Butterworth anti-alias before each halving), with the
//!   start-up transient discarded. It meets the IEC 61260-1 class-1 mask at 1, 10 and 100 Hz
//!   (fs 1024 Hz; worst stop-band margin +1.81 dB, at the band edge); a 4th-order design fails it
//!   by 17 dB. `hybrid` (the default of `analysis.method`) takes the filter bank for exactly the
//!   unresolved bands. Every band in every output says which method measured it.
//! * Event spectra use the paper's method: one Hann window over the whole event window (pre-roll
//!   to post-roll), hybrid for the bands that window cannot resolve.
//! * Velocity per band: bin-wise division by (2πf)² before the band sum (DC excluded);
//!   filter-bank bands use a/(2πf_m), exact for a tone at f_m.
//! * Levels: VAL dB re 1e-6 m/s²; velocity in m/s, dB re 1 nm/s (ISO 1683) and VdB re 1 µin/s
//!   (FTA). Every level carries its reference (`units::Decibel`).
//! * Weightings from the transfer functions of ISO 2631-1:1997 / ISO 8041-1: Wk, Wd, Wm (within
//!   0.003 dB of the ISO 8041-1 Annex B factors); the ISO 2631-1:1985 z-weighting of GB 10071 (the
//!   GB table, rounded to whole dB; the asymptote is an option); the JGJ/T 170-2009 band weights.
//!   The VLz weighting is a site option (`analysis.vlz_weighting = "iso2631_1985"` as GB 10071
//!   prescribes, default, or `"wk_1997"` as HJ 453 practice), recorded in every output: the two
//!   differ by up to 4 dB per band.
//! * Running values: exponential running RMS with the exact coefficient a = e^(−1/(fs·τ)) (τ = 1 s
//!   slow, 0.125 s fast), primed; linear 1 s windows with 0.25 s hop; MTVV (max of the slow RMS of
//!   the Wk-weighted signal), VDV, VLz,max (max over 1 s segments of the weighted 1–80 Hz band
//!   sum), JGJ/T 170 VLmax (per-band max over 1 s windows with 0.25 s hop, weighted, max over
//!   4–200 Hz), FTA max 1 s RMS velocity in VdB. Weighting a signal applies the exact complex H(f)
//!   on the FFT of the record zero-padded by 8 s (equal to causal filtering from rest).
//!
//! # Validation
//!
//! Against SciPy 1.17.1 (`tests/it/dsp_scipy_oracle.rs`: Butterworth responses within 1e-3 dB at
//! 2700 points, Welch PSD per bin), the reference's weighting table §3.4 (every row within
//! 0.01 dB, `tests/it/dsp_weighting_table.rs`), and the unit tests of each file (class-1 mask,
//! Annex B factors, band table, Parseval, tones).
//!
//! # Performance
//!
//! The hot path (`WelchBandAnalyzer`) uses `realfft` with one plan, window and scratch per window
//! length, precomputed fractional bin→band weights and no allocation per segment; FFT in f32,
//! accumulation in f64. `parallel` splits the three axes' windows evenly across threads or
//! pipelines decoding and analysis; results equal the single-thread path (to 1e-12). On the
//! project's 2-core VM (one hour of seeded random triaxial data at 1024 Hz, Hann Welch 50 %
//! overlap, 25 bands 1–250 Hz): 154.8 / 156.8 M samples/s on one core (8 s / 16 s windows), 3.1×
//! numpy's Welch; 283.7 / 253.8 M samples/s on two threads; replay from MCAP 81–136 M samples/s
//! (a day of 16 triaxial sensors, 4.2 G samples, in about 35 s with the two-core pipeline). Under
//! `cargo test --all-targets` the benches run once on a 3-minute signal (`METROVIB_BENCH_HOURS`
//! overrides).
//!
//! The daemon's interval analysis (`interval::IntervalAnalyzer`) gives the batch functions'
//! numbers (tested equal to `analyze_axis`/`jgj_vlmax`/`vdb_max` within 1e-9 relative / 1e-6 dB)
//! but computes each 1 s segment's PSD once and shares it; the hybrid's filter-bank bands come
//! from `bank_stream::StreamingBank`, which carries every filter state across blocks
//! (bit-identical under any block split), so the start-up transient is paid once per continuous
//! segment instead of once per interval: after ≈ 20 s the 1–16 Hz bands of every 10 s interval
//! are resolved. In a profile of the daemon's replay the streaming bank's cascades are 24 % of
//! the CPU (its 12th-order anti-alias stages, run on every input sample, ≈ 60 % of that); running
//! the band-pass cascades of one decimation level in lockstep gave no measurable change. A
//! cheaper anti-alias design (8th order) would help but changes the batch numbers too and needs
//! its own validation. FFT plans and weighting tables are cached per thread (`plans`), and the
//! filter-bank discard is found with early stopping (identical, tested).

pub mod analyze;
pub mod band_energy;
pub mod bandmap;
pub mod bank_stream;
pub mod filterbank;
pub mod interval;
pub mod levels;
pub mod octave;
pub mod parallel;
pub mod plans;
pub mod running;
pub mod spectrum;
pub mod weighting;
pub mod window;

pub use analyze::{
    analyze_axis, AnalysisConfig, AxisAnalysis, MethodChoice, Overall, WelchBandAnalyzer,
};
pub use bandmap::BandMap;
pub use filterbank::{FilterBank, FilterBankConfig, Sos};
pub use octave::Band;
pub use running::{jgj_vlmax, mtvv, vdv, vlz_max, ExpRms, VlzWeighting};
pub use spectrum::{welch_psd, Psd, WelchAnalyzer};
pub use weighting::{apply_weighting, Weighting};
pub use window::{HannForm, Window};

/// Errors of the dsp layer. Every variant carries the offending values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DspError {
    /// A sample is NaN or ±Inf; the caller flags the block upstream instead of analysing it.
    #[error("non-finite sample at index {index}")]
    NonFinite { index: usize },
    /// The sample rate is not finite and positive.
    #[error("bad sample rate {fs} Hz (must be finite and > 0)")]
    BadSampleRate { fs: f64 },
    /// The analysis window is longer than the record.
    #[error("window of {window} samples is longer than the record of {record} samples")]
    WindowLongerThanRecord { window: usize, record: usize },
    /// The window length is unusable (fewer than 2 samples, or odd where an even length is needed).
    #[error("bad window length {len} samples (must be even and >= 2)")]
    BadWindowLength { len: usize },
    /// Overlap must lie in [0, 1).
    #[error("bad overlap {overlap} (must be in [0, 1))")]
    BadOverlap { overlap: f64 },
    /// A band lies (partly) above the Nyquist frequency of the rate it would be analysed at.
    #[error("band {n} (upper edge {f2} Hz) is above the Nyquist frequency {nyquist} Hz")]
    BandAboveNyquist { n: i32, f2: f64, nyquist: f64 },
    /// The band range is empty (n_lo > n_hi, or all bands above Nyquist).
    #[error("empty band range n = {n_lo}..={n_hi}")]
    EmptyBandRange { n_lo: i32, n_hi: i32 },
    /// A filter parameter is out of range (order 0, edges outside (0, fs/2), ...).
    #[error("bad filter design: {what}")]
    BadFilterDesign { what: String },
    /// The record is too short for the requested quantity.
    #[error("record of {record} samples is too short, {needed} needed for {what}")]
    RecordTooShort { record: usize, needed: usize, what: &'static str },
    /// A duration or other parameter must be finite and positive.
    #[error("bad parameter {name} = {value} (must be finite and > 0)")]
    BadParameter { name: &'static str, value: f64 },
    /// The FFT library refused a buffer (a length bug in this module).
    #[error("fft: {0}")]
    Fft(String),
}

/// Checks a sample rate.
pub fn check_fs(fs: f64) -> Result<(), DspError> {
    if fs.is_finite() && fs > 0.0 {
        Ok(())
    } else {
        Err(DspError::BadSampleRate { fs })
    }
}

/// Checks that a duration or similar parameter is finite and positive.
pub fn check_positive(name: &'static str, value: f64) -> Result<(), DspError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(DspError::BadParameter { name, value })
    }
}

/// Returns the index of the first non-finite sample as an error.
pub fn check_finite(x: &[f32]) -> Result<(), DspError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(DspError::NonFinite { index }),
        None => Ok(()),
    }
}

/// Which method produced a band level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BandMethod {
    /// Hann-window FFT (Welch-averaged) with fractional weighting of edge bins.
    Fft,
    /// Time-domain Butterworth filter bank (SOS, decimated for low bands).
    FilterBank,
}

/// One-third-octave band levels of one axis over one analysis window (a record or an event).
///
/// Invariant: all vectors have the length of `bands`, in ascending band order.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct BandSpectrum {
    pub bands: Vec<Band>,
    /// RMS acceleration per band, m/s².
    pub accel_rms: Vec<f64>,
    /// RMS velocity per band, m/s (from acceleration bin-wise ÷(2πf)² before the band sum).
    pub velocity_rms: Vec<f64>,
    /// Whether the method resolves the band at this window length (FFT: enough bins inside the
    /// band for the Hann main lobe; filter bank: record long enough after the discarded transient).
    pub resolved: Vec<bool>,
    /// The method used for each band (a hybrid analysis mixes them).
    pub method: Vec<BandMethod>,
}

impl BandSpectrum {
    /// Band acceleration levels, dB re 1e-6 m/s².
    pub fn accel_levels(&self) -> Vec<crate::units::Decibel> {
        self.accel_rms.iter().map(|&a| levels::accel_level(a)).collect()
    }
    /// Band velocity levels against `reference` (a velocity reference).
    pub fn velocity_levels(&self, reference: crate::units::LevelRef) -> Vec<crate::units::Decibel> {
        self.velocity_rms.iter().map(|&v| crate::units::Decibel::from_rms(v, reference)).collect()
    }
}
