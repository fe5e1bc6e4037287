//! The periodic row-pile barrier as the model takes it (§4.2–4.3): lattice, rows, length and
//! target band gap, the local-resonance pile and the hollow pipe pile. Plain SI data;
//! `config::piles` reads and checks it.

use super::material::Material;

/// The pile barrier.
#[derive(Debug, Clone, PartialEq)]
pub struct Piles {
    /// Lattice type: `square` or `triangular` (band structure only; finite rows need square).
    pub lattice: String,
    /// Lattice (period) constant a, m.
    pub lattice_constant_m: f64,
    /// Number of rows.
    pub n_rows: u32,
    /// Pile length, m.
    pub length_m: f64,
    /// Design band gap [lower, upper], Hz.
    pub target_band_gap_hz: [f64; 2],
    /// FE mesh size of the piles, m.
    pub mesh_size_m: f64,
    /// Lateral distance of the first row from the line centreline, m (not in the paper).
    pub distance_from_centreline_m: f64,
    /// Local-resonance pile.
    pub local_resonance: LocalResonancePile,
    /// Hollow pipe pile.
    pub pipe: PipePile,
    /// Which constants of the pile materials the band-structure model uses when both (E, ν)
    /// and (Vs, Vp) are given: `e_nu` (default: only it reproduces the paper's 7–9 Hz gap,
    /// ground-and-piles §4.3) or `velocities`.
    pub material_reading: MaterialReading,
    /// Index (0-based) of the soil layer used as the lattice matrix. Default: the layer with the
    /// largest overlap with the pile length (silty clay for the paper's 24 m piles).
    pub matrix_layer: Option<usize>,
}

/// Which pair of elastic constants is primary for a material given both ways.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MaterialReading {
    /// Young's modulus and Poisson's ratio (with ρ).
    #[default]
    ENu,
    /// Shear and P-wave speeds (with ρ); both must be given.
    Velocities,
}

/// Concrete core of radius r1 in a rubber sleeve to radius r2.
#[derive(Debug, Clone, PartialEq)]
pub struct LocalResonancePile {
    /// Core radius r1, m.
    pub core_radius_m: f64,
    /// Sleeve outer radius r2, m.
    pub sleeve_outer_radius_m: f64,
    /// Core material (concrete).
    pub core: Material,
    /// Sleeve material (rubber).
    pub sleeve: Material,
}

/// A hollow tube of wall material between two radii.
#[derive(Debug, Clone, PartialEq)]
pub struct PipePile {
    /// Inner (hollow) radius, m.
    pub inner_radius_m: f64,
    /// Outer radius, m.
    pub outer_radius_m: f64,
    /// Wall material.
    pub wall: Material,
}
