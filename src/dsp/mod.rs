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
