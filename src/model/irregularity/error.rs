//! The error type of the irregularity module: every variant names the offending parameter or key
//! and carries its value, so a caller can report it without context.

/// Errors of `model::irregularity`. Values are in the units of the parameter they name (m, m/s,
/// rad/m, dB re 1 µm).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IrregularityError {
    /// The train speed must be finite and > 0.
    #[error("speed_m_s = {speed_m_s} m/s (must be finite and > 0)")]
    NonPositiveSpeed { speed_m_s: f64 },
    /// A length, wavenumber or factor must be finite and > 0.
    #[error("{name} = {value} (must be finite and > 0)")]
    NonPositive { name: &'static str, value: f64 },
    /// The wavelength (or wavenumber) range is empty or inverted.
    #[error("wavelength range inverted: wavelength_min_m = {min_m} m must be < wavelength_max_m = {max_m} m")]
    InvertedWavelengthRange { min_m: f64, max_m: f64 },
    /// FRA classes are 1–6.
    #[error("fra_class = {class} is not an FRA class (1–6)")]
    UnknownFraClass { class: u32 },
    /// The synthesis needs at least one component.
    #[error("n_components = {n} (must be at least 1)")]
    NoComponents { n: usize },
    /// A wavelength is not within 2 % of an exact base-10 one-third-octave centre 10^(n/10) m.
    #[error("wavelength {wavelength_m} m is not a one-third-octave band centre")]
    NotThirdOctaveBand { wavelength_m: f64 },
    /// The same wavelength band appears twice in one roughness spectrum.
    #[error("wavelength band {wavelength_m} m appears twice")]
    DuplicateBand { wavelength_m: f64 },
    /// The measured bands leave a gap (a band between two given bands is missing).
    #[error("roughness bands have a gap between {longer_m} m and {shorter_m} m")]
    BandGap { longer_m: f64, shorter_m: f64 },
    /// A roughness level is NaN or infinite.
    #[error("roughness level at {wavelength_m} m is {level_db} dB (must be finite)")]
    NonFiniteLevel { wavelength_m: f64, level_db: f64 },
    /// No roughness band was given (or no record matched).
    #[error("no roughness bands")]
    EmptyRoughness,
    /// The CSV text lacks a required column.
    #[error("roughness CSV lacks column `{column}`")]
    MissingColumn { column: &'static str },
    /// A CSV row cannot be read or a field cannot be parsed.
    #[error("roughness CSV line {line}, column `{column}`: {message}")]
    Csv { line: u64, column: String, message: String },
    /// The switch-over wavelength of a combined spectrum lies outside the range the long- or the
    /// short-wave part covers.
    #[error("switch_wavelength_m = {switch_wavelength_m} m lies outside the {part}-wave spectrum's range {min_m}–{max_m} m")]
    SwitchOutsideCoverage { switch_wavelength_m: f64, part: &'static str, min_m: f64, max_m: f64 },
    /// A configuration constant disagrees with the FRA class table.
    #[error("{key} = {config} disagrees with FRA class {class} table value {table}")]
    ConfigMismatch { key: &'static str, config: f64, class: u32, table: f64 },
    /// The configuration names a spectrum this module does not know.
    #[error("{key} = `{name}` is not a known spectrum")]
    UnknownSpectrum { key: &'static str, name: String },
    /// A configuration key is inconsistent with the spectrum it builds.
    #[error("{key}: {reason}")]
    Config { key: &'static str, reason: String },
    /// A wheel or component index is out of range.
    #[error("{name} = {index} out of range (count {count})")]
    IndexOutOfRange { name: &'static str, index: usize, count: usize },
}

/// Checks that `value` is finite and > 0, naming `name` otherwise.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, IrregularityError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(IrregularityError::NonPositive { name, value })
    }
}

/// Checks a train speed.
pub(crate) fn speed(speed_m_s: f64) -> Result<f64, IrregularityError> {
    if speed_m_s.is_finite() && speed_m_s > 0.0 {
        Ok(speed_m_s)
    } else {
        Err(IrregularityError::NonPositiveSpeed { speed_m_s })
    }
}
