//! `metrovib.bandgap/1`: the band structure of a pile lattice (or of a unit cell from a file),
//! its gaps per polarisation, the paper's pile-length rule, and with `--rows N` the
//! insertion-loss spectra of N finite rows. Written with its keys sorted (through
//! `serde_json::Value`), as every metrovib document.

use serde::Serialize;

/// The document.
#[derive(Debug, Clone, Serialize)]
pub struct BandgapDoc {
    /// `metrovib.bandgap/1`.
    pub schema: &'static str,
    /// Which constants of the pile materials were primary: `e_nu` or `velocities`.
    pub material_reading: &'static str,
    pub mesh: CellMesh,
    /// Points along Γ–X–M–Γ, zone-scan points per side, bands computed.
    pub n_path: usize,
    pub n_scan: usize,
    pub n_bands: usize,
    /// The first cell's band structure (`cells[0].bands`); `None` without cells.
    pub bands: Option<Vec<KPoint>>,
    /// Every cell's gaps, flattened.
    pub gaps: Vec<CellGap>,
    pub cells: Vec<Cell>,
    /// The pile-length rule (site cells only).
    pub pile_length: Option<PileLengthRule>,
    /// Every cell's insertion-loss spectra, flattened (`--rows N` only).
    pub insertion_loss: Vec<CellInsertionLoss>,
    pub warnings: Vec<String>,
}

/// The unit-cell mesh settings.
#[derive(Debug, Clone, Serialize)]
pub struct CellMesh {
    /// Elements around the circumference.
    pub n_theta: usize,
    /// Radial element size, m.
    pub radial_size_m: f64,
}

/// One gap.
#[derive(Debug, Clone, Serialize)]
pub struct Gap {
    /// `out_of_plane`, `in_plane` or `complete`.
    pub polarisation: &'static str,
    pub lower_hz: f64,
    pub upper_hz: f64,
    /// (upper − lower) / centre.
    pub relative_width: f64,
}

/// One gap with its cell (the flattened `gaps[]`).
#[derive(Debug, Clone, Serialize)]
pub struct CellGap {
    pub cell: String,
    pub polarisation: &'static str,
    pub lower_hz: f64,
    pub upper_hz: f64,
}

/// One k-point of the band structure.
#[derive(Debug, Clone, Serialize)]
pub struct KPoint {
    /// Bloch wave vector, rad/m.
    pub k_rad_m: [f64; 2],
    /// Position along Γ–X–M–Γ; `None` for zone-scan points.
    pub path_s: Option<f64>,
    /// `Γ`, `X`, `M` at the corners.
    pub label: Option<&'static str>,
    pub out_of_plane_hz: Option<Vec<f64>>,
    pub in_plane_hz: Option<Vec<f64>>,
}

/// One unit cell and its results.
#[derive(Debug, Clone, Serialize)]
pub struct Cell {
    pub name: String,
    pub lattice_constant_m: f64,
    pub rings: Vec<Ring>,
    pub matrix: Elastic,
    pub mesh_nodes: usize,
    pub mesh_elements: usize,
    /// Degrees of freedom per polarisation.
    pub dofs: Vec<(&'static str, usize)>,
    pub bands: Vec<KPoint>,
    pub gaps: Vec<Gap>,
    pub complete_gaps: Vec<Gap>,
    /// Gaps found only when the zone scan is included (an extremum off Γ–X–M–Γ).
    pub off_path_extrema: bool,
    /// The lumped-mass estimate of the out-of-plane gap (a core in a soft sleeve only).
    pub lumped_out_of_plane: Option<LumpedGap>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub insertion_loss: Option<Vec<InsertionLoss>>,
}

/// One ring of a cell, from the centre out.
#[derive(Debug, Clone, Serialize)]
pub struct Ring {
    pub name: &'static str,
    pub outer_radius_m: f64,
    /// `None`: void.
    pub material: Option<Elastic>,
}

/// An isotropic elastic material as the band-structure model uses it.
#[derive(Debug, Clone, Serialize)]
pub struct Elastic {
    pub shear_modulus_pa: f64,
    pub lame_lambda_pa: f64,
    pub density_kg_m3: f64,
    pub vs_m_s: f64,
    pub vp_m_s: f64,
}

/// The lumped core-on-sleeve estimate of the out-of-plane gap.
#[derive(Debug, Clone, Serialize)]
pub struct LumpedGap {
    pub lower_hz: f64,
    pub lower_with_sleeve_hz: f64,
    pub upper_hz: f64,
    pub upper_with_sleeve_hz: f64,
    pub sleeve_stiffness_n_m2: f64,
    pub core_mass_kg_m: f64,
}

/// The pile-length rule of §4.2 with its numbers.
#[derive(Debug, Clone, Serialize)]
pub struct PileLengthRule {
    pub rule: &'static str,
    pub layer1_vs_m_s: f64,
    pub gap_centre_hz: f64,
    pub one_point_six_lambda_m: f64,
    pub tunnel_invert_depth_m: f64,
    pub required_length_m: f64,
    /// Which bound governs: `wavelength` or `tunnel`.
    pub governs: &'static str,
    pub configured_length_m: f64,
    pub satisfied: bool,
    /// The soil layer used as the lattice matrix.
    pub matrix_layer: Option<String>,
}

/// The insertion-loss spectrum of N finite rows for one incident wave.
#[derive(Debug, Clone, Serialize)]
pub struct InsertionLoss {
    /// `SH`, `P` or `SV`.
    pub wave: &'static str,
    pub rows: usize,
    pub incidence_deg: f64,
    pub loss_factor: f64,
    pub frequency_hz: Vec<f64>,
    pub insertion_loss_db: Vec<f64>,
    pub transmission: Vec<f64>,
}

/// One insertion-loss spectrum with its cell (the flattened `insertion_loss[]`).
#[derive(Debug, Clone, Serialize)]
pub struct CellInsertionLoss {
    pub cell: String,
    pub wave: &'static str,
    pub rows: usize,
    pub frequency_hz: Vec<f64>,
    pub insertion_loss_db: Vec<f64>,
}
