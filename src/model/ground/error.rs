//! The ground model's error type: every bad input names the field or object and the value.

use thiserror::Error;

/// Errors of the 2.5D ground model (section checks, meshing, assembly, solve).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GroundError {
    /// A material constant out of range (e.g. ν ≥ 0.5).
    #[error("{what}: {field} = {value} must be {expected}")]
    BadMaterial { what: String, field: &'static str, value: f64, expected: &'static str },
    /// A soil layer of zero (or negative, or non-finite) thickness.
    #[error("soil layer {layer} ({name}): thickness {thickness_m} m must be > 0")]
    LayerThickness { layer: usize, name: String, thickness_m: f64 },
    /// Two tubes overlap.
    #[error("tubes {first} and {second} overlap: axes {distance_m:.3} m apart, need more than {min_m:.3} m")]
    TubesOverlap { first: usize, second: usize, distance_m: f64, min_m: f64 },
    /// Any other impossible geometry (tube out of the ground, across an interface, outside the
    /// domain, ...).
    #[error("geometry: {0}")]
    Geometry(String),
    /// An option out of range.
    #[error("option {field} = {value} must be {expected}")]
    BadOption { field: &'static str, value: f64, expected: &'static str },
    /// A forced element size too coarse for f_max.
    #[error(
        "element size {h_m} m cannot resolve {f_max_hz} Hz in {medium}: quadratic elements need \
         h ≤ λ_s·2/{nodes_per_wavelength} = {required_m:.4} m"
    )]
    MeshTooCoarse {
        h_m: f64,
        required_m: f64,
        medium: String,
        f_max_hz: f64,
        nodes_per_wavelength: f64,
    },
    /// The mesh generator produced an element with a non-positive Jacobian.
    #[error("mesh: element {element} near ({x_m:.3}, {z_m:.3}) m is inverted or degenerate")]
    InvertedElement { element: usize, x_m: f64, z_m: f64 },
    /// A load or receiver that is not inside the physical (non-PML) mesh.
    #[error("{what} {index} at (x = {x_m} m, z = {z_m} m): {reason}")]
    BadPoint { what: &'static str, index: usize, x_m: f64, z_m: f64, reason: String },
    /// A frequency or wavenumber the solver cannot use.
    #[error("{field} = {value}: {expected}")]
    BadPair { field: &'static str, value: f64, expected: &'static str },
    /// The sparse LU failed (singular matrix or out of memory).
    #[error("sparse LU at ω = {omega} rad/s, k_y = {k_y} rad/m: {detail}")]
    Factorisation { omega: f64, k_y: f64, detail: String },
}
