//! The track: ordinary (fastened) track of Table 3, and the floating-slab variants CFST and SFST
//! (Table 4 with Table 3's slab values), with their checks.
//!
//! The raw serde schema (`Raw*`, unknown keys denied), converted into `model::site` and checked
//! by `Site::load`. For each slab variant the
//! rigid-slab natural frequency f0 = √(2k/d / (ρ·B·h))/2π is compared with the stated one
//! (track-model §8): beyond 15 % it is a warning, which also guards the density reading of
//! Table 3's "m_s = 2500 kg/m".

use super::problem::Checker;
use crate::model::site::{FstVariant, Track};
use serde::Deserialize;

/// Relative tolerance between computed and stated slab natural frequency.
pub const NATURAL_FREQUENCY_TOLERANCE: f64 = 0.15;

/// Ordinary track: rails on discrete fasteners (Table 3).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTrack {
    /// Rail mass per metre m, kg/m.
    pub rail_mass_kg_m: f64,
    /// Rail bending stiffness EI, N·m².
    pub rail_bending_stiffness_n_m2: f64,
    /// Rail loss factor η.
    pub rail_loss_factor: f64,
    /// Fastener stiffness k_r, N/m.
    pub fastener_stiffness_n_m: f64,
    /// Fastener damping c_r, N·s/m.
    pub fastener_damping_n_s_m: f64,
    /// Fastener spacing L, m.
    pub fastener_spacing_m: f64,
    /// Track gauge, m (not in the paper).
    pub rail_gauge_m: f64,
    /// Lateral half-distance of the wheel–rail contact points, m (not in the paper).
    pub contact_half_spacing_m: f64,
    /// Spring stiffness that turns the FST model into ordinary track, N/m (§3.1: 1e12).
    pub ordinary_track_spring_stiffness_n_m: f64,
}

/// One floating-slab track variant.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFstVariant {
    /// Short id (`cfst`, `sfst`).
    pub id: String,
    /// Description.
    pub name: String,
    /// Slab thickness h, m.
    pub slab_thickness_m: f64,
    /// Slab length, m.
    pub slab_length_m: f64,
    /// Slab width B, m.
    pub slab_width_m: f64,
    /// Slab density ρ_s, kg/m³.
    pub slab_density_kg_m3: f64,
    /// Slab Young's modulus E_s, Pa.
    pub slab_youngs_modulus_pa: f64,
    /// Slab Poisson ratio ν_s.
    pub slab_poisson_ratio: f64,
    /// Slab loss factor η_s.
    pub slab_loss_factor: f64,
    /// Stiffness of one isolator (steel spring), N/m.
    pub isolator_stiffness_n_m: f64,
    /// Damping of one isolator, N·s/m.
    pub isolator_damping_n_s_m: f64,
    /// Longitudinal isolator spacing d, m (two isolators per cross-section).
    pub isolator_spacing_m: f64,
    /// Lateral offset of the isolators from the track centre, m.
    pub isolator_lateral_offset_m: f64,
    /// Natural frequency stated by the paper, Hz, if any.
    #[serde(default)]
    pub stated_natural_frequency_hz: Option<f64>,
}

pub(crate) fn check_track(t: &Track, ck: &mut Checker) {
    let p = "model.track";
    for (k, v) in [
        ("rail_mass_kg_m", t.rail_mass_kg_m),
        ("rail_bending_stiffness_n_m2", t.rail_bending_stiffness_n_m2),
        ("fastener_stiffness_n_m", t.fastener_stiffness_n_m),
        ("fastener_spacing_m", t.fastener_spacing_m),
        ("rail_gauge_m", t.rail_gauge_m),
        ("contact_half_spacing_m", t.contact_half_spacing_m),
        ("ordinary_track_spring_stiffness_n_m", t.ordinary_track_spring_stiffness_n_m),
    ] {
        ck.positive(&format!("{p}.{k}"), v);
    }
    // A rail weighs 30–80 kg/m; a value above 1000 is a density (steel: 7850 kg/m³) given
    // where the mass per metre is expected (off by the rail cross-section ≈ 77 cm²).
    if t.rail_mass_kg_m > 1000.0 {
        ck.err(
            &format!("{p}.rail_mass_kg_m"),
            format!(
                "{} kg/m looks like a density in kg/m³, a mass per metre is expected (a rail is \
                 30–80 kg/m: ρ·A = 7850 kg/m³ × 0.0077 m² = 60.6 kg/m)",
                t.rail_mass_kg_m
            ),
        );
    }
    ck.half_open_range(&format!("{p}.rail_loss_factor"), t.rail_loss_factor, 0.0, 1.0);
    ck.non_negative(&format!("{p}.fastener_damping_n_s_m"), t.fastener_damping_n_s_m);
    if t.ordinary_track_spring_stiffness_n_m < 1e4 * t.fastener_stiffness_n_m {
        ck.warn(
            &format!("{p}.ordinary_track_spring_stiffness_n_m"),
            "less than 10⁴ × the fastener stiffness: the FST model will not reproduce ordinary \
             track (§2.1)",
        );
    }
}

pub(crate) fn check_fst(variants: &[FstVariant], ck: &mut Checker) {
    let mut ids: Vec<&str> = Vec::new();
    for (i, v) in variants.iter().enumerate() {
        let p = format!("model.fst[{i}]");
        if v.id.trim().is_empty() {
            ck.err(&format!("{p}.id"), "must not be empty");
        } else if ids.contains(&v.id.as_str()) {
            ck.err(&format!("{p}.id"), format!("duplicate fst id {:?}", v.id));
        }
        ids.push(&v.id);
        for (k, x) in [
            ("slab_thickness_m", v.slab_thickness_m),
            ("slab_length_m", v.slab_length_m),
            ("slab_width_m", v.slab_width_m),
            ("slab_density_kg_m3", v.slab_density_kg_m3),
            ("slab_youngs_modulus_pa", v.slab_youngs_modulus_pa),
            ("isolator_stiffness_n_m", v.isolator_stiffness_n_m),
            ("isolator_spacing_m", v.isolator_spacing_m),
        ] {
            ck.positive(&format!("{p}.{k}"), x);
        }
        ck.open_range(&format!("{p}.slab_poisson_ratio"), v.slab_poisson_ratio, 0.0, 0.5);
        ck.half_open_range(&format!("{p}.slab_loss_factor"), v.slab_loss_factor, 0.0, 1.0);
        ck.non_negative(&format!("{p}.isolator_damping_n_s_m"), v.isolator_damping_n_s_m);
        ck.non_negative(&format!("{p}.isolator_lateral_offset_m"), v.isolator_lateral_offset_m);
        if v.isolator_lateral_offset_m > v.slab_width_m / 2.0 {
            ck.err(&format!("{p}.isolator_lateral_offset_m"), "isolators lie outside the slab");
        }
        if let Some(f) = v.stated_natural_frequency_hz {
            ck.positive(&format!("{p}.stated_natural_frequency_hz"), f);
            let f0 = v.natural_frequency_hz();
            ck.consistent(
                &format!("{p}.stated_natural_frequency_hz"),
                f,
                f0,
                NATURAL_FREQUENCY_TOLERANCE,
                "the rigid-slab model √(2k/d/(ρBh))/2π",
            );
        }
    }
}

impl From<RawTrack> for Track {
    fn from(r: RawTrack) -> Track {
        Track {
            rail_mass_kg_m: r.rail_mass_kg_m,
            rail_bending_stiffness_n_m2: r.rail_bending_stiffness_n_m2,
            rail_loss_factor: r.rail_loss_factor,
            fastener_stiffness_n_m: r.fastener_stiffness_n_m,
            fastener_damping_n_s_m: r.fastener_damping_n_s_m,
            fastener_spacing_m: r.fastener_spacing_m,
            rail_gauge_m: r.rail_gauge_m,
            contact_half_spacing_m: r.contact_half_spacing_m,
            ordinary_track_spring_stiffness_n_m: r.ordinary_track_spring_stiffness_n_m,
        }
    }
}

impl From<RawFstVariant> for FstVariant {
    fn from(r: RawFstVariant) -> FstVariant {
        FstVariant {
            id: r.id,
            name: r.name,
            slab_thickness_m: r.slab_thickness_m,
            slab_length_m: r.slab_length_m,
            slab_width_m: r.slab_width_m,
            slab_density_kg_m3: r.slab_density_kg_m3,
            slab_youngs_modulus_pa: r.slab_youngs_modulus_pa,
            slab_poisson_ratio: r.slab_poisson_ratio,
            slab_loss_factor: r.slab_loss_factor,
            isolator_stiffness_n_m: r.isolator_stiffness_n_m,
            isolator_damping_n_s_m: r.isolator_damping_n_s_m,
            isolator_spacing_m: r.isolator_spacing_m,
            isolator_lateral_offset_m: r.isolator_lateral_offset_m,
            stated_natural_frequency_hz: r.stated_natural_frequency_hz,
        }
    }
}
