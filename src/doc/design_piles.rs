//! `metrovib.design-piles/1`: the ranked local-resonance pile designs for a target band, with
//! the search's constraints, the sleeve materials tried and each candidate's gap, coverage,
//! pile-length rule and material volumes. Written with its keys sorted (through
//! `serde_json::Value`), as every metrovib document.

use serde::Serialize;

/// The document.
#[derive(Debug, Clone, Serialize)]
pub struct DesignPilesDoc {
    /// `metrovib.design-piles/1`.
    pub schema: &'static str,
    /// Target band [lower, upper], Hz.
    pub target_hz: [f64; 2],
    /// Where the target came from (given, or the slab's natural frequency ± margin).
    pub target_source: String,
    pub constraints: Constraints,
    pub sleeves: Vec<Sleeve>,
    pub grid_points: usize,
    pub rejected_by_constraints: usize,
    /// Candidates whose gap the FE band structure confirmed.
    pub fe_solved: usize,
    /// Best first.
    pub candidates: Vec<Candidate>,
}

/// The search space and constraints.
#[derive(Debug, Clone, Serialize)]
pub struct Constraints {
    /// [min, max, step], m.
    pub lattice_constant_m: [f64; 3],
    pub pile_diameter_m: [f64; 3],
    pub sleeve_thickness_m: [f64; 3],
    pub min_sleeve_thickness_m: f64,
    pub clearance_m: f64,
    pub rows: usize,
    /// Least fraction of the target band a candidate's gap must cover.
    pub min_coverage: f64,
}

/// One sleeve material tried.
#[derive(Debug, Clone, Serialize)]
pub struct Sleeve {
    pub name: String,
    pub shear_modulus_pa: f64,
    pub density_kg_m3: f64,
    /// Cost per m³ relative to concrete.
    pub relative_cost: f64,
}

/// One ranked design.
#[derive(Debug, Clone, Serialize)]
pub struct Candidate {
    pub lattice_constant_m: f64,
    pub core_radius_m: f64,
    pub sleeve_outer_radius_m: f64,
    pub pile_diameter_m: f64,
    pub sleeve_thickness_m: f64,
    pub sleeve: String,
    /// The FE gap [lower, upper], Hz; `None`: no gap.
    pub gap_hz: Option<[f64; 2]>,
    /// Fraction of the target band the gap covers.
    pub coverage: f64,
    /// The lumped-model gap [lower, upper], Hz.
    pub lumped_gap_hz: [f64; 2],
    pub pile_length: PileLength,
    pub concrete_m3_per_m: f64,
    pub sleeve_m3_per_m: f64,
    pub cost_proxy_m3_per_m: f64,
}

/// The pile-length rule for a candidate's gap.
#[derive(Debug, Clone, Serialize)]
pub struct PileLength {
    pub gap_centre_hz: f64,
    pub one_point_six_lambda_m: f64,
    pub tunnel_invert_depth_m: f64,
    pub required_m: f64,
    /// Which bound governs: `wavelength` or `tunnel`.
    pub governs: &'static str,
}
