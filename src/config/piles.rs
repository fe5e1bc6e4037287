//! The periodic row-pile barrier of §4.2–4.3: lattice, rows, length and target band gap, the
//! local-resonance pile (concrete core in a rubber sleeve) and the hollow pipe-pile variant.
//!
//! The raw serde schema (`Raw*`, unknown keys denied), converted into `model::site` and checked
//! by `Site::load`. Material inconsistencies
//! of the paper (rubber and concrete Vs/Vp against E, ν, ρ) surface as warnings.

use super::material::{check_material, RawMaterial};
use super::problem::Checker;
use crate::model::site::{LocalResonancePile, MaterialReading, Piles, PipePile};
use serde::Deserialize;

/// The pile barrier.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPiles {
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
    pub local_resonance: RawLocalResonancePile,
    /// Hollow pipe pile.
    pub pipe: RawPipePile,
    /// Which constants of the pile materials the band-structure model uses when both (E, ν)
    /// and (Vs, Vp) are given: `e_nu` (default: only it reproduces the paper's 7–9 Hz gap,
    /// ground-and-piles §4.3) or `velocities`.
    #[serde(default)]
    pub material_reading: RawMaterialReading,
    /// Index (0-based) of the soil layer used as the lattice matrix. Default: the layer with the
    /// largest overlap with the pile length (silty clay for the paper's 24 m piles).
    #[serde(default)]
    pub matrix_layer: Option<usize>,
}

/// Which pair of elastic constants is primary for a material given both ways.
#[derive(Debug, Clone, Copy, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum RawMaterialReading {
    /// Young's modulus and Poisson's ratio (with ρ).
    #[default]
    ENu,
    /// Shear and P-wave speeds (with ρ); both must be given.
    Velocities,
}

/// Concrete core of radius r1 in a rubber sleeve to radius r2.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLocalResonancePile {
    /// Core radius r1, m.
    pub core_radius_m: f64,
    /// Sleeve outer radius r2, m.
    pub sleeve_outer_radius_m: f64,
    /// Core material (concrete).
    pub core: RawMaterial,
    /// Sleeve material (rubber).
    pub sleeve: RawMaterial,
}

/// A hollow tube of wall material between two radii.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPipePile {
    /// Inner (hollow) radius, m.
    pub inner_radius_m: f64,
    /// Outer radius, m.
    pub outer_radius_m: f64,
    /// Wall material.
    pub wall: RawMaterial,
}

pub(crate) fn check_piles(p: &Piles, first_layer_vs_m_s: Option<f64>, ck: &mut Checker) {
    let b = "model.piles";
    ck.one_of(&format!("{b}.lattice"), &p.lattice, &["square", "triangular"]);
    ck.positive(&format!("{b}.lattice_constant_m"), p.lattice_constant_m);
    if p.n_rows == 0 {
        ck.err(&format!("{b}.n_rows"), "must be at least 1");
    }
    ck.positive(&format!("{b}.length_m"), p.length_m);
    ck.positive(&format!("{b}.mesh_size_m"), p.mesh_size_m);
    ck.non_negative(&format!("{b}.distance_from_centreline_m"), p.distance_from_centreline_m);
    let [lo, hi] = p.target_band_gap_hz;
    ck.positive(&format!("{b}.target_band_gap_hz[0]"), lo);
    ck.greater(&format!("{b}.target_band_gap_hz[1]"), hi, lo, &format!("must exceed {lo}"));
    let lr = &p.local_resonance;
    let lp = format!("{b}.local_resonance");
    ck.positive(&format!("{lp}.core_radius_m"), lr.core_radius_m);
    let (r1, r2) = (lr.core_radius_m, lr.sleeve_outer_radius_m);
    ck.greater(&format!("{lp}.sleeve_outer_radius_m"), r2, r1, "must exceed core_radius_m");
    if 2.0 * lr.sleeve_outer_radius_m >= p.lattice_constant_m {
        ck.err(&format!("{lp}.sleeve_outer_radius_m"), "neighbouring piles overlap (2·r2 ≥ a)");
    }
    check_material(&lr.core, &format!("{lp}.core"), ck);
    check_material(&lr.sleeve, &format!("{lp}.sleeve"), ck);
    let pp = format!("{b}.pipe");
    ck.positive(&format!("{pp}.inner_radius_m"), p.pipe.inner_radius_m);
    let (ri, ro) = (p.pipe.inner_radius_m, p.pipe.outer_radius_m);
    ck.greater(&format!("{pp}.outer_radius_m"), ro, ri, "must exceed inner_radius_m");
    if 2.0 * p.pipe.outer_radius_m >= p.lattice_constant_m {
        ck.err(&format!("{pp}.outer_radius_m"), "neighbouring piles overlap (2·r ≥ a)");
    }
    check_material(&p.pipe.wall, &format!("{pp}.wall"), ck);
    if p.material_reading == MaterialReading::Velocities {
        for (path, m) in [
            (format!("{lp}.core"), &lr.core),
            (format!("{lp}.sleeve"), &lr.sleeve),
            (format!("{pp}.wall"), &p.pipe.wall),
        ] {
            for (key, v) in [
                ("shear_wave_velocity_m_s", m.shear_wave_velocity_m_s),
                ("p_wave_velocity_m_s", m.p_wave_velocity_m_s),
            ] {
                if v.is_none() {
                    ck.err(
                        &format!("{path}.{key}"),
                        "missing: model.piles.material_reading = \"velocities\" needs Vs and Vp",
                    );
                }
            }
        }
    }
    // The paper's length rule: longer than 1.6·λ_sv in layer 1 at the gap centre (§4.2).
    if let Some(vs) = first_layer_vs_m_s {
        let rule = 1.6 * vs / ((lo + hi) / 2.0);
        if rule.is_finite() && p.length_m < rule {
            ck.warn(
                &format!("{b}.length_m"),
                format!(
                    "{} m is shorter than the paper's 1.6·λ_sv rule ({rule:.1} m at the gap centre)",
                    p.length_m
                ),
            );
        }
    }
}

impl From<RawPiles> for Piles {
    fn from(r: RawPiles) -> Piles {
        Piles {
            lattice: r.lattice,
            lattice_constant_m: r.lattice_constant_m,
            n_rows: r.n_rows,
            length_m: r.length_m,
            target_band_gap_hz: r.target_band_gap_hz,
            mesh_size_m: r.mesh_size_m,
            distance_from_centreline_m: r.distance_from_centreline_m,
            local_resonance: r.local_resonance.into(),
            pipe: r.pipe.into(),
            material_reading: r.material_reading.into(),
            matrix_layer: r.matrix_layer,
        }
    }
}

impl From<RawMaterialReading> for MaterialReading {
    fn from(r: RawMaterialReading) -> MaterialReading {
        match r {
            RawMaterialReading::ENu => MaterialReading::ENu,
            RawMaterialReading::Velocities => MaterialReading::Velocities,
        }
    }
}

impl From<RawLocalResonancePile> for LocalResonancePile {
    fn from(r: RawLocalResonancePile) -> LocalResonancePile {
        LocalResonancePile {
            core_radius_m: r.core_radius_m,
            sleeve_outer_radius_m: r.sleeve_outer_radius_m,
            core: r.core.into(),
            sleeve: r.sleeve.into(),
        }
    }
}

impl From<RawPipePile> for PipePile {
    fn from(r: RawPipePile) -> PipePile {
        PipePile {
            inner_radius_m: r.inner_radius_m,
            outer_radius_m: r.outer_radius_m,
            wall: r.wall.into(),
        }
    }
}
