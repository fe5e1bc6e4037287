//! Band structure of periodic row piles (`model::bandgap`, paper §4.2–4.3): 2D finite elements
//! on the horizontal cross-section of an infinitely long pile lattice, Bloch–Floquet periodic
//! boundary conditions by master–slave reduction, both polarisations, the Γ–X–M–Γ path plus a
//! scan of the irreducible zone, and the gaps per polarisation and complete. Pure: no IO.
//!
//! * [`cell`]: the unit cell (lattice constant, pile rings, matrix) and material constants.
//! * [`mesh`]: the body-fitted periodic O-grid of Q9 elements and the striped 1D cell.
//! * [`element`]: Q9 element matrices (anti-plane; in-plane with selective reduced integration).
//! * [`solve`]: Bloch assembly and the dense Hermitian generalized eigen-solve (faer).
//! * [`path`]: k-points and gap extraction.
//! * [`lumped`]: the lumped local-resonance estimate used as a check.
//!
//! * [`barrier`]: transmission through N finite rows (supercell, PML, insertion loss).
//! * [`design`]: the design search over (a, r1, r2, sleeve material), lumped prune + FE confirm.
//! * [`material`]: materials given as (E, ν, ρ) and/or (Vs, Vp, ρ), the reading, the checks.
//!
//! Lattices: square (Γ–X–M–Γ) and triangular (hexagonal Wigner–Seitz cell, Γ–M–K–Γ).
//! Scope and limits: k_z = 0 (infinitely long piles; real rows are 24 m long in a layered
//! half-space, so the 2D gap is a design indicator, not an attenuation).

pub mod barrier;
pub mod cell;
pub mod design;
pub mod element;
pub mod from_config;
pub mod lumped;
pub mod material;
pub mod mesh;
pub mod path;
pub mod solve;

pub use cell::{Elastic, Fill, Lattice, Ring, UnitCell};
pub use material::{MaterialSpec, MaterialWarning};
pub use mesh::{Mesh, MeshOptions};
pub use path::{Gap, KPoint};
pub use solve::{BlochSystem, Polarisation};

use rayon::prelude::*;

/// Why a band-structure computation failed.
#[derive(Debug, thiserror::Error)]
pub enum BandgapError {
    #[error("invalid unit cell: {key}: {reason}")]
    Invalid { key: String, reason: String },
    #[error("mesh: {reason}")]
    Mesh { reason: String },
    #[error("{polarisation} eigen-solve at k = ({:.4}, {:.4}) rad/m failed: {reason}", k_rad_m[0], k_rad_m[1])]
    Eigen { k_rad_m: [f64; 2], polarisation: &'static str, reason: String },
}

/// What to compute.
#[derive(Debug, Clone, PartialEq)]
pub struct BandOptions {
    pub mesh: MeshOptions,
    /// Points along Γ–X–M–Γ (40: the paper-cell benchmark size).
    pub n_path: usize,
    /// Intervals per side of the irreducible-zone scan (0: no scan). 4 adds 3 interior points.
    pub n_scan: usize,
    /// Bands per k-point.
    pub n_bands: usize,
    /// Relative margin for a gap to count as open.
    pub gap_tolerance: f64,
}

impl Default for BandOptions {
    fn default() -> Self {
        BandOptions {
            mesh: MeshOptions::default(),
            n_path: 40,
            n_scan: 4,
            n_bands: 10,
            gap_tolerance: 1e-4,
        }
    }
}

/// The bands of one polarisation.
#[derive(Debug, Clone, PartialEq)]
pub struct Bands {
    pub polarisation: Polarisation,
    /// Path points, then scan points.
    pub k_points: Vec<KPoint>,
    /// `frequencies_hz[i][n]`: band n at k-point i, ascending in n.
    pub frequencies_hz: Vec<Vec<f64>>,
    /// Gaps from all sampled k (path and scan).
    pub gaps: Vec<Gap>,
    /// Gaps from the path alone (equal to `gaps` when the scan finds no off-path extremum).
    pub path_gaps: Vec<Gap>,
    pub n_dofs: usize,
}

/// Both polarisations and the complete gaps.
#[derive(Debug, Clone, PartialEq)]
pub struct BandStructure {
    pub out_of_plane: Option<Bands>,
    pub in_plane: Option<Bands>,
    /// Frequencies inside a gap of every computed polarisation.
    pub complete_gaps: Vec<Gap>,
    pub n_nodes: usize,
    pub n_elements: usize,
}

/// Bands of one polarisation over the path and scan.
pub fn bands(mesh: &Mesh, pol: Polarisation, opts: &BandOptions) -> Result<Bands, BandgapError> {
    let sys = BlochSystem::new(mesh, pol)?;
    let a = mesh.lattice_constant_m;
    let path = path::lattice_path(mesh.lattice, a, opts.n_path);
    let n_path = path.len();
    let mut k_points = path;
    k_points.extend(path::lattice_scan(mesh.lattice, a, opts.n_scan));
    let freqs: Result<Vec<Vec<f64>>, BandgapError> =
        k_points.par_iter().map(|kp| sys.frequencies(kp.k, opts.n_bands)).collect();
    let frequencies_hz = freqs?;
    let gaps = path::gaps(&frequencies_hz, opts.gap_tolerance);
    let path_gaps = path::gaps(&frequencies_hz[..n_path], opts.gap_tolerance);
    Ok(Bands { polarisation: pol, k_points, frequencies_hz, gaps, path_gaps, n_dofs: sys.n_dofs() })
}

/// The band structure of `cell` for the requested polarisations.
pub fn band_structure(
    cell: &UnitCell,
    pols: &[Polarisation],
    opts: &BandOptions,
) -> Result<BandStructure, BandgapError> {
    let mesh = Mesh::o_grid(cell, &opts.mesh)?;
    let mut out = BandStructure {
        out_of_plane: None,
        in_plane: None,
        complete_gaps: Vec::new(),
        n_nodes: mesh.nodes.len(),
        n_elements: mesh.elements.len(),
    };
    for &p in pols {
        let b = bands(&mesh, p, opts)?;
        match p {
            Polarisation::OutOfPlane => out.out_of_plane = Some(b),
            Polarisation::InPlane => out.in_plane = Some(b),
        }
    }
    out.complete_gaps = match (&out.out_of_plane, &out.in_plane) {
        (Some(o), Some(i)) => path::intersect(&o.gaps, &i.gaps),
        (Some(o), None) => o.gaps.clone(),
        (None, Some(i)) => i.gaps.clone(),
        (None, None) => Vec::new(),
    };
    Ok(out)
}
