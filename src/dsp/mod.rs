//! Pure signal processing: windows, spectra, 1/3-octave bands, weightings, running RMS, levels.
//!
//! Everything here is a deterministic function of its inputs: no IO, no `.await`, no clock.
//! The analysis of a record or event window is [`analyze`] → [`BandSpectrum`]; the pieces are
//! public so that the daemon can run them incrementally.

pub mod octave;

pub use octave::Band;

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
