//! Band structure of periodic row piles (`model::bandgap`, paper §4.2–4.3): 2D finite elements
//! on the horizontal cross-section of an infinitely long pile lattice, Bloch–Floquet periodic
//! boundary conditions by master–slave reduction, both polarisations, the Γ–X–M–Γ path plus a
//! scan of the irreducible zone, and the gaps per polarisation and complete. Pure: no IO.
//!
//! * [`cell`]: the unit cell (lattice constant, pile rings, matrix) and material constants.
//! * [`cell_mesh`]: the body-fitted periodic O-grid of Q9 elements and the striped 1D cell.
//! * [`element`]: Q9 element matrices (anti-plane; in-plane with selective reduced integration).
//! * [`solve`]: Bloch assembly and the dense Hermitian generalized eigen-solve (faer).
//! * [`path`]: k-points and gap extraction.
//! * [`lumped`]: the lumped local-resonance estimate used as a check.
//!
//! * [`finite_rows`]: transmission through N finite rows (supercell, PML, insertion loss).
//! * [`pile_search`]: the design search over (a, r1, r2, sleeve material), lumped prune + FE confirm.
//! * [`cell_material`]: materials given as (E, ν, ρ) and/or (Vs, Vp, ρ), the reading, the checks.
//!
//! Lattices: square (Γ–X–M–Γ) and triangular (hexagonal Wigner–Seitz cell, Γ–M–K–Γ).
//! Scope and limits: k_z = 0 (infinitely long piles; real rows are 24 m long in a layered
//! half-space, so the 2D gap is a design indicator, not an attenuation).
//!
//! # Method
//!
//! 2D finite elements on the horizontal cross-section of infinitely long piles (k_z = 0), where
//! the vertical (out-of-plane, anti-plane) and horizontal (in-plane, plane strain) families
//! decouple exactly. A body-fitted periodic O-grid of 9-node quadrilaterals (12 elements around,
//! radial size 0.15 m by default; every interface is an element edge, the mesh is periodic by
//! construction); Bloch–Floquet conditions by master–slave reduction, so K(k) and M(k) are
//! Hermitian; in-plane stiffness with selective reduced integration of the λ term (free of
//! locking for ν → 0.5). One dense Hermitian generalized eigen-solve per k (faer: Cholesky of M,
//! L⁻¹KL⁻ᴴ, Hermitian eigenvalues), rayon-parallel over k. Gaps come from band extrema over all
//! sampled k, per polarisation and complete (both).
//!
//! The square cell is `(−a/2, a/2)²` with the path Γ–X–M–Γ. The triangular cell
//! (`lattice = "triangular"` in `[model.piles]` or a cell file; a₁ = (a, 0),
//! a₂ = (a/2, a√3/2)) is the hexagonal Wigner–Seitz cell (inradius a/2): the same O-grid
//! with hexagonal outer and core surfaces (the core block is three rhombi with tan-spaced
//! tensor grids matching the uniform rays), `n_theta` a multiple of 6; Bloch partners are
//! found by translations ±a₁, ±a₂, ±(a₁ − a₂) and share the lowest-numbered node as master.
//! Path Γ–M–K–Γ with M = (π/a, π/(√3a)), K = (4π/(3a), 0), and a barycentric scan of the
//! triangle Γ–M–K.
//!
//! # Validation (`tests/it/model_bandgap.rs`)
//!
//! * The empty lattice reproduces c·|k+G|/2π for the six lowest folded waves at Γ, X, M and a
//!   general point within 0.5 % (shear and P waves in-plane); a striped cell matches the Rytov
//!   bilayer roots within 0.5 %; K and M are Hermitian, the rigid modes at Γ are zero; the bands
//!   are symmetric under the lattice mirrors (1e-6).
//! * Triangular empty lattice (`triangular_empty_lattice_at_gamma_m_k`): the seven lowest folded
//!   waves at Γ, M, K and a general point within 0.5 % (M two-fold at c/(√3a), K three-fold at
//!   2c/(3a), the first Γ ring six-fold at 2c/(√3a)); the paper's pile on a triangular lattice of
//!   the same spacing has its gap within 5–7 % of the lumped estimate with the smaller matrix mass
//!   (`triangular_paper_cell_has_a_local_resonance_gap`).
//!
//! # The paper's cell
//!
//! a = 1.5 m, r1 = 0.4 m, r2 = 0.5 m, concrete core, rubber read as E = 0.3 MPa, ν = 0.463,
//! ρ = 1300, silty-clay matrix: **out-of-plane gap 7.307–9.006 Hz**, against the lumped
//! local-resonance estimate 7.28 (⅓ sleeve mass) – 7.63 Hz for the lower edge and 9.04–9.21 Hz
//! for the upper edge, and the paper's 7–9 Hz. Mesh convergence of the edges: 7.3072/9.0058,
//! 7.3068/9.0056, 7.3065/9.0049 Hz for (12, 0.15 m) (the default), (16, 0.12 m), (24, 0.08 m)
//! elements around / radial size (< 0.01 %). In-plane there is no gap at 7–9 Hz (its first gap is
//! 20.0–24.3 Hz), so there is no complete gap there: the design gap is a vertical-polarisation
//! gap, as the reference says. The hollow pipe pile (concrete tube 0.4–0.5 m around a void) has
//! no out-of-plane gap in the lowest 10 bands and only a narrow in-plane gap at 247.7–253.3 Hz:
//! without a resonator there is nothing below the Bragg range (c_s/2a ≈ 97 Hz).
//!
//! # Materials
//!
//! Every material of a cell file (`matrix`, `rings[].material`) may give `youngs_modulus_pa` +
//! `poisson_ratio`, or `shear_wave_velocity_m_s` + `p_wave_velocity_m_s`, or both, with
//! `density_kg_m3` (`cell_material::MaterialSpec`). The reading (`material_reading` in the file or
//! `[model.piles]`, `--reading`) is a preference: `e_nu` uses (E, ν) and falls back to (Vs, Vp)
//! when E or ν is missing; `velocities` uses (Vs, Vp), takes a missing Vp from Vs and ν
//! (Vp = Vs·√(2(1−ν)/(1−2ν)), for soil tables that print Vs only) and falls back to (E, ν) when
//! Vs is missing; neither complete is an error naming the key. When both are given, each printed
//! speed is checked against the one (E, ν, ρ) imply, and a difference over 2 % is a warning
//! naming both numbers and the reading used (e.g.
//! `model.piles.local_resonance.sleeve.shear_wave_velocity_m_s: given 39 m/s, (E, ν, ρ) imply
//! 8.88 m/s (339.1 % off); using (E, ν, ρ)`). For a site the reading applies to the soil matrix
//! too, and every soil layer and pile material is checked (`site_material_checks`; tests
//! `materials_given_either_way_and_the_paper_inconsistencies`,
//! `site_material_checks_flag_the_rubber_and_soil_layer_3`). Site materials (soil layers,
//! tunnel, track bed, piles) may also be given as (Vs, Vp, ρ) alone: G = ρVs²,
//! ν = (Vp² − 2Vs²)/(2(Vp² − Vs²)) when the file is read, and giving neither pair is one problem
//! naming both (`site_materials_may_be_given_as_velocities_only`).
//!
//! Findings: with `--reading velocities` (the paper's Vs = 39, Vp = 969 m/s for the rubber) the
//! sleeve is 19× stiffer in shear and the gap moves to ≈ 30–40 Hz: only the (E, ν) reading
//! produces the paper's gap, hence the default `model.piles.material_reading = "e_nu"`.
//! `check-site` and `bandgap` warn, naming the numbers, for the rubber (Vs 39 given vs 8.88
//! implied, Vp 969 vs 33.8), the concrete (2688/4545 vs 2366/4099 m/s) and soil layer 3 (Vs 360
//! vs 345 m/s). The lattice matrix is the soil layer with the largest overlap with the pile length
//! (silty clay for 24 m piles; `model.piles.matrix_layer` overrides).
//!
//! Pile length: the paper's rule (longer than 1.6·λ_sv of layer 1 at the gap centre, and below
//! the tunnel invert) gives 1.6 × 130/8 = 26.0 m; the invert is at 21.0 m; the paper's 24 m is
//! shorter than its own rule (printed, and a `check-site` warning).
//!
//! # Output and cost
//!
//! `metrovib.bandgap/1`: `bands[]` (per k-point: `k_rad_m`, `path_s`, `label`, `out_of_plane_hz`,
//! `in_plane_hz`), `gaps[]` (`cell`, `polarisation`, `lower_hz`, `upper_hz`), `cells[]` (rings,
//! materials, mesh sizes, DOFs, complete gaps, the lumped estimate), `pile_length`, `warnings[]`.
//! The SVG shows both families with the gaps shaded.
//!
//! Benchmark (`cargo bench --bench bandgap`, release, the 2-core VM, load average ≈ 2.5 from one
//! other build): the paper's cell, 40 path points + 3 scan points, 10 bands, both polarisations
//! (337 nodes; 324 out-of-plane and 648 in-plane DOFs after the periodic reduction), **3.00 s**
//! (2.94–3.06 s; target ≤ 10 s). The (16, 0.12 m) mesh takes 9.48 s (7.94–11.41 s). The cost per
//! k is dominated by the dense in-plane solve (≈ n³, n = reduced DOFs); k-points run in parallel.
//!
//! Not implemented: finite rows of a triangular lattice (the barrier needs the square lattice and
//! says so), oblique in-plane incidence, hollow piles and other non-coated designs in the design
//! search.

pub mod cell;
pub mod cell_material;
pub mod cell_mesh;
pub mod element;
pub mod finite_rows;
pub mod from_site;
pub mod lumped;
pub mod path;
pub mod pile_search;
pub mod solve;

pub use cell::{Elastic, Fill, Lattice, Ring, UnitCell};
pub use cell_material::{MaterialSpec, MaterialWarning};
pub use cell_mesh::{Mesh, MeshOptions};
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
