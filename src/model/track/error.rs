//! The track model's error type: every rejected parameter names its key and the reason, and
//! every numerical failure (near-singular cell or coupling system, non-finite kernel value) is
//! reported as an error value instead of a panic or a NaN.

use thiserror::Error;

/// Errors of `model::track`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrackError {
    /// A parameter that must be positive and finite is not.
    #[error("{key} = {value}: must be positive and finite ({reason})")]
    NonPositive {
        /// Parameter key, e.g. `rail.mass_kg_m`.
        key: String,
        /// Offending value.
        value: f64,
        /// What the parameter is.
        reason: &'static str,
    },
    /// A parameter is out of its admissible range or otherwise invalid.
    #[error("{key}: {reason}")]
    Invalid {
        /// Parameter key.
        key: String,
        /// Why it is rejected.
        reason: String,
    },
    /// A value given as a mass per metre is recognisably a density (off by the cross-section).
    #[error(
        "{key} = {value} kg/m looks like a density in kg/m³, a mass per metre is expected \
         (ρ·B·h = {expected_kg_m:.1} kg/m; off by the cross-section B·h = {area_m2:.3} m²)"
    )]
    DensityForMassPerMetre {
        /// Parameter key.
        key: String,
        /// The value given.
        value: f64,
        /// The mass per metre the density implies, kg/m.
        expected_kg_m: f64,
        /// Slab cross-section B·h, m².
        area_m2: f64,
    },
    /// The slab layout (length, joint gap, fastener and spring spacing, offsets) is inconsistent.
    #[error("{key}: slab layout inconsistent: {reason}")]
    SlabLayout {
        /// Parameter key.
        key: String,
        /// Why.
        reason: String,
    },
    /// The support-force frequency grid does not reach the highest excitation line plus the
    /// Floquet spread v·β_cut/2π (the spectra and time histories would be truncated).
    #[error(
        "grid: f_max = {f_max_hz:.3} Hz does not cover the excitation up to {line_hz:.3} Hz plus \
         the β·v spread {spread_hz:.3} Hz (need ≥ {required_hz:.3} Hz: raise n_time or lower \
         beta_cut)"
    )]
    GridCoverage {
        /// Top of the grid N·Δf/2, Hz.
        f_max_hz: f64,
        /// Highest excitation line |ω_F|/2π, Hz.
        line_hz: f64,
        /// v·β_cut/2π, Hz.
        spread_hz: f64,
        /// line + spread, Hz.
        required_hz: f64,
    },
    /// The train speed is not below the critical speed of the track.
    #[error(
        "speed {speed_m_s} m/s is not below the critical speed {critical_m_s:.1} m/s ({which})"
    )]
    AboveCriticalSpeed {
        /// Requested speed, m/s.
        speed_m_s: f64,
        /// Critical speed, m/s.
        critical_m_s: f64,
        /// Which subsystem sets it.
        which: &'static str,
    },
    /// A linear system is singular or nearly so.
    #[error(
        "near-singular system in {context} at ω = {omega} rad/s, β = {beta} rad/m \
         (pivot ratio {pivot_ratio:e})"
    )]
    Singular {
        /// Which solve.
        context: &'static str,
        /// Response angular frequency, rad/s.
        omega: f64,
        /// Floquet wavenumber, rad/m (0 where not applicable).
        beta: f64,
        /// Smallest over largest pivot modulus after row equilibration.
        pivot_ratio: f64,
    },
    /// A kernel or solve produced a non-finite value.
    #[error("non-finite value in {context} at ω = {omega} rad/s, β = {beta} rad/m")]
    NonFinite {
        /// Which computation.
        context: &'static str,
        /// Response angular frequency, rad/s.
        omega: f64,
        /// Floquet wavenumber, rad/m.
        beta: f64,
    },
    /// Input arrays of inconsistent size.
    #[error("{what}: expected {expected} entries, got {got}")]
    Dimension {
        /// Which input.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        got: usize,
    },
    /// ω_F = 0 passed to Eq. 14 (singular: free-vehicle rigid-body modes); the static load is
    /// applied separately as a moving constant load.
    #[error("excitation frequency ω_F = {omega_f} rad/s is not allowed in Eq. 14 (must be > 0)")]
    ZeroExcitationFrequency {
        /// The offending ω_F.
        omega_f: f64,
    },
}

pub(crate) fn positive(key: &str, value: f64, reason: &'static str) -> Result<f64, TrackError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(TrackError::NonPositive { key: key.to_string(), value, reason })
    }
}

pub(crate) fn non_negative(key: &str, value: f64, reason: &str) -> Result<f64, TrackError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(TrackError::Invalid {
            key: key.to_string(),
            reason: format!("{value} must be finite and ≥ 0 ({reason})"),
        })
    }
}
