//! The vehicle model's error type: every failure names the parameter (or the requested
//! frequency) and the reason, so a caller can report it without guessing.

use thiserror::Error;

/// Why a vehicle or train model could not be built or evaluated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum VehicleError {
    /// A mass, inertia, stiffness or length that must be strictly positive and finite is not.
    #[error("vehicle parameter `{parameter}` must be positive and finite, got {value}")]
    NonPositive {
        /// Field name of the parameter (e.g. `car_body_mass_kg`).
        parameter: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// A damping coefficient (or gravity) that must be non-negative and finite is not.
    #[error("vehicle parameter `{parameter}` must be non-negative and finite, got {value}")]
    Negative {
        /// Field name of the parameter (e.g. `primary_damping_n_s_m`).
        parameter: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The lengths are individually valid but do not form a car.
    #[error("vehicle geometry `{parameter}`: {reason}")]
    Geometry {
        /// Field name of the offending length.
        parameter: &'static str,
        /// What is inconsistent.
        reason: &'static str,
    },
    /// ω = 0 was requested. The free car has rigid-body and mechanism modes, so its receptance
    /// is singular there; the static axle loads are the separate ω_F = 0 term (track-model §1,
    /// §5.2).
    #[error(
        "vehicle receptance requested at ω = 0 rad/s: the free car has rigid-body modes and its \
         receptance is singular there; apply the static wheel loads (the ω_F = 0 term) separately"
    )]
    ZeroFrequency,
    /// The requested angular frequency is NaN or infinite.
    #[error("vehicle receptance requested at a non-finite angular frequency {omega_rad_s} rad/s")]
    NonFiniteFrequency {
        /// The rejected angular frequency, rad/s.
        omega_rad_s: f64,
    },
    /// The dynamic stiffness K + iωC − ω²M is singular at this frequency (an undamped car driven
    /// exactly at one of its natural frequencies).
    #[error(
        "vehicle dynamic stiffness is singular at ω = {omega_rad_s} rad/s (undamped resonance)"
    )]
    Singular {
        /// The angular frequency, rad/s.
        omega_rad_s: f64,
    },
    /// The symmetric eigenvalue solver did not converge.
    #[error("vehicle eigenvalue problem ({which}) did not converge")]
    Eigen {
        /// Which eigenproblem (free car, clamped wheels, half vehicle).
        which: &'static str,
    },
}

/// Checks that `value` is strictly positive and finite.
pub(crate) fn positive(parameter: &'static str, value: f64) -> Result<(), VehicleError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(VehicleError::NonPositive { parameter, value })
    }
}

/// Checks that `value` is non-negative and finite.
pub(crate) fn non_negative(parameter: &'static str, value: f64) -> Result<(), VehicleError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(VehicleError::Negative { parameter, value })
    }
}

/// Checks that an angular frequency may be passed to a receptance: finite and non-zero.
pub(crate) fn check_omega(omega_rad_s: f64) -> Result<(), VehicleError> {
    if !omega_rad_s.is_finite() {
        Err(VehicleError::NonFiniteFrequency { omega_rad_s })
    } else if omega_rad_s == 0.0 {
        Err(VehicleError::ZeroFrequency)
    } else {
        Ok(())
    }
}
