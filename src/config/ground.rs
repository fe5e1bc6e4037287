//! Ground-side model description: soil layers (Table 1), the twin shield tunnel (§2.2) and the
//! FE model settings (size, mesh, time integration, Rayleigh damping, boundary; §2.2, §3.1,
//! Table 2), with their range and consistency checks.
//!
//! The raw serde schema (`Raw*`, unknown keys denied), converted into `model::site` and checked;
//! only [`Site::load`](super::Site::load) hands the result out, after validation.

use super::material::{check_elastic, check_material, ElasticInput, RawMaterial};
use super::problem::Checker;
use crate::model::site::{
    Boundary, BoundaryCoefficients, DepthReference, FeModel, Rayleigh, Soil, SoilLayer, Tunnel,
};
use serde::Deserialize;

/// The layered soil, top down.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSoil {
    /// Layers from the surface down (Table 1).
    pub layers: Vec<RawSoilLayer>,
}

/// A soil layer as written: either pair of elastic constants may be missing.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSoilLayer {
    name: String,
    thickness_m: f64,
    density_kg_m3: f64,
    youngs_modulus_pa: Option<f64>,
    poisson_ratio: Option<f64>,
    #[serde(default)]
    shear_wave_velocity_m_s: Option<f64>,
    #[serde(default)]
    p_wave_velocity_m_s: Option<f64>,
    #[serde(default)]
    shear_modulus_pa: Option<f64>,
    damping_ratio: f64,
}

impl From<RawSoilLayer> for SoilLayer {
    fn from(r: RawSoilLayer) -> SoilLayer {
        let (e, nu) = super::material::primaries(
            r.youngs_modulus_pa,
            r.poisson_ratio,
            r.density_kg_m3,
            r.shear_wave_velocity_m_s,
            r.p_wave_velocity_m_s,
        );
        SoilLayer {
            name: r.name,
            thickness_m: r.thickness_m,
            density_kg_m3: r.density_kg_m3,
            youngs_modulus_pa: e,
            poisson_ratio: nu,
            shear_wave_velocity_m_s: r.shear_wave_velocity_m_s,
            p_wave_velocity_m_s: r.p_wave_velocity_m_s,
            shear_modulus_pa: r.shear_modulus_pa,
            damping_ratio: r.damping_ratio,
        }
    }
}

/// Which point the tunnel's buried depth is measured to.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RawDepthReference {
    /// Depth of the crown (top of the lining), i.e. the cover.
    Crown,
    /// Depth of the tunnel axis.
    Axis,
}

/// The twin-bore shield tunnel.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTunnel {
    /// Construction type; only `double_hole_shield` is known.
    pub kind: String,
    /// Outer diameter of each tube, m.
    pub outer_diameter_m: f64,
    /// Segment (lining) thickness, m.
    pub lining_thickness_m: f64,
    /// Buried depth as stated, m; see `buried_depth_to`.
    pub buried_depth_m: f64,
    /// What `buried_depth_m` is measured to.
    pub buried_depth_to: RawDepthReference,
    /// Centre-to-centre distance of the two tubes, m (not stated in the paper).
    pub tube_spacing_m: f64,
    /// Reinforced-concrete lining.
    pub lining: RawMaterial,
    /// Foundation backfill and roadbed plate.
    pub track_bed: RawMaterial,
}

/// FE model of the track bed–tunnel–soil system.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFeModel {
    /// Model length along the track, m.
    pub length_m: f64,
    /// Model width (lateral), m.
    pub width_m: f64,
    /// Model height (depth), m.
    pub height_m: f64,
    /// Mesh size at the roadbed and tunnel, m.
    pub mesh_near_field_m: f64,
    /// Mesh size in the far field of layers 1–2, m.
    pub mesh_far_field_m: f64,
    /// Mesh size of the bottom layer, m.
    pub mesh_bottom_layer_m: f64,
    /// Number of elements reported by the paper.
    pub n_elements: u64,
    /// Integration time step, s.
    pub time_step_s: f64,
    /// Response duration, s.
    pub duration_s: f64,
    /// Rayleigh damping as used by the paper.
    pub rayleigh: RawRayleigh,
    /// Absorbing boundary.
    pub boundary: RawBoundary,
}

/// Rayleigh damping C = αM + βK, two-point fit of ζ at f1 and f2.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRayleigh {
    /// Target damping ratio ζ at f1 and f2.
    pub damping_ratio: f64,
    /// Lower fit frequency, Hz.
    pub f1_hz: f64,
    /// Upper fit frequency, Hz.
    pub f2_hz: f64,
    /// Mass-proportional coefficient α, 1/s.
    pub alpha_per_s: f64,
    /// Stiffness-proportional coefficient β, s.
    pub beta_s: f64,
}

/// Absorbing-boundary settings.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBoundary {
    /// `liu_viscous_spring` (K = α·G/R, c = ρc) or `midas_compat` (use `paper_table2`).
    pub method: String,
    /// Liu normal spring factor α_N.
    pub alpha_normal: f64,
    /// Liu tangential spring factor α_T.
    pub alpha_tangential: f64,
    /// Table 2 as printed (SI), one entry per layer.
    #[serde(default)]
    pub paper_table2: Vec<RawBoundaryCoefficients>,
}

/// One row of Table 2, converted to SI (N/m³, N·s/m³).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBoundaryCoefficients {
    /// Stratum number (1-based, as in Table 1).
    pub layer: u32,
    /// Spring coefficient k_x, N/m³.
    pub k_x_n_m3: f64,
    /// Spring coefficient k_y, N/m³.
    pub k_y_n_m3: f64,
    /// Spring coefficient k_z, N/m³ ("--" in the table for layers 1–2).
    #[serde(default)]
    pub k_z_n_m3: Option<f64>,
    /// P dashpot per unit area, N·s/m³.
    pub c_p_n_s_m3: f64,
    /// S dashpot per unit area, N·s/m³.
    pub c_s_n_s_m3: f64,
}

pub(crate) fn check_soil(s: &Soil, ck: &mut Checker) {
    if s.layers.is_empty() {
        ck.err("model.soil.layers", "at least one layer is required");
    }
    for (i, l) in s.layers.iter().enumerate() {
        let p = format!("model.soil.layers[{i}]");
        if l.name.trim().is_empty() {
            ck.err(&format!("{p}.name"), "must not be empty");
        }
        ck.positive(&format!("{p}.thickness_m"), l.thickness_m);
        ck.half_open_range(&format!("{p}.damping_ratio"), l.damping_ratio, 0.0, 1.0);
        check_elastic(
            &p,
            ElasticInput {
                e: l.youngs_modulus_pa,
                nu: l.poisson_ratio,
                rho: l.density_kg_m3,
                vs: l.shear_wave_velocity_m_s,
                vp: l.p_wave_velocity_m_s,
                g: l.shear_modulus_pa,
            },
            ck,
        );
    }
}

pub(crate) fn check_tunnel(t: &Tunnel, ck: &mut Checker) {
    let p = "model.tunnel";
    ck.one_of(&format!("{p}.kind"), &t.kind, &["double_hole_shield"]);
    ck.positive(&format!("{p}.outer_diameter_m"), t.outer_diameter_m);
    ck.positive(&format!("{p}.lining_thickness_m"), t.lining_thickness_m);
    if t.lining_thickness_m.is_finite() && t.lining_thickness_m * 2.0 >= t.outer_diameter_m {
        ck.err(&format!("{p}.lining_thickness_m"), "lining fills the whole tube");
    }
    ck.positive(&format!("{p}.buried_depth_m"), t.buried_depth_m);
    if t.tube_spacing_m.is_finite() && t.tube_spacing_m <= t.outer_diameter_m {
        ck.err(
            &format!("{p}.tube_spacing_m"),
            format!("{} m does not exceed the outer diameter (tubes overlap)", t.tube_spacing_m),
        );
    }
    if t.buried_depth_to == DepthReference::Axis && t.buried_depth_m <= t.outer_diameter_m / 2.0 {
        ck.err(&format!("{p}.buried_depth_m"), "axis depth leaves no cover above the crown");
    }
    check_material(&t.lining, &format!("{p}.lining"), ck);
    check_material(&t.track_bed, &format!("{p}.track_bed"), ck);
}

pub(crate) fn check_fe(fe: &FeModel, soil: &Soil, tunnel: &Tunnel, ck: &mut Checker) {
    let p = "model.fe";
    for (k, v) in [
        ("length_m", fe.length_m),
        ("width_m", fe.width_m),
        ("height_m", fe.height_m),
        ("mesh_near_field_m", fe.mesh_near_field_m),
        ("mesh_far_field_m", fe.mesh_far_field_m),
        ("mesh_bottom_layer_m", fe.mesh_bottom_layer_m),
        ("time_step_s", fe.time_step_s),
        ("duration_s", fe.duration_s),
    ] {
        ck.positive(&format!("{p}.{k}"), v);
    }
    let total: f64 = soil.layers.iter().map(|l| l.thickness_m).sum();
    if total.is_finite() && fe.height_m.is_finite() && total > fe.height_m + 1e-9 {
        ck.warn(
            &format!("{p}.height_m"),
            format!(
                "soil layers total {total} m but the model is {} m high: the bottom layer is \
                 truncated at the model base",
                fe.height_m
            ),
        );
    }
    if tunnel.invert_depth_m() >= fe.height_m {
        ck.err(&format!("{p}.height_m"), "the tunnel does not fit inside the model depth");
    }
    let r = &fe.rayleigh;
    let rp = format!("{p}.rayleigh");
    ck.open_range(&format!("{rp}.damping_ratio"), r.damping_ratio, 0.0, 1.0);
    ck.positive(&format!("{rp}.f1_hz"), r.f1_hz);
    ck.positive(&format!("{rp}.f2_hz"), r.f2_hz);
    ck.non_negative(&format!("{rp}.alpha_per_s"), r.alpha_per_s);
    ck.non_negative(&format!("{rp}.beta_s"), r.beta_s);
    if r.f2_hz > r.f1_hz && r.f1_hz > 0.0 {
        // Two-point fit: α = 2ζω1ω2/(ω1+ω2), β = 2ζ/(ω1+ω2).
        let (w1, w2) = (2.0 * std::f64::consts::PI * r.f1_hz, 2.0 * std::f64::consts::PI * r.f2_hz);
        let alpha = 2.0 * r.damping_ratio * w1 * w2 / (w1 + w2);
        let beta = 2.0 * r.damping_ratio / (w1 + w2);
        ck.consistent(&format!("{rp}.alpha_per_s"), r.alpha_per_s, alpha, 0.01, "the ζ fit");
        ck.consistent(&format!("{rp}.beta_s"), r.beta_s, beta, 0.01, "the ζ fit");
    } else {
        ck.err(&format!("{rp}.f2_hz"), "must exceed f1_hz");
    }
    let b = &fe.boundary;
    let bp = format!("{p}.boundary");
    ck.one_of(&format!("{bp}.method"), &b.method, &["liu_viscous_spring", "midas_compat"]);
    ck.positive(&format!("{bp}.alpha_normal"), b.alpha_normal);
    ck.positive(&format!("{bp}.alpha_tangential"), b.alpha_tangential);
    for (i, row) in b.paper_table2.iter().enumerate() {
        let rp = format!("{bp}.paper_table2[{i}]");
        if row.layer == 0 || row.layer as usize > soil.layers.len() {
            ck.err(&format!("{rp}.layer"), format!("{} is not a soil layer number", row.layer));
        }
        for (k, v) in [
            ("k_x_n_m3", Some(row.k_x_n_m3)),
            ("k_y_n_m3", Some(row.k_y_n_m3)),
            ("k_z_n_m3", row.k_z_n_m3),
            ("c_p_n_s_m3", Some(row.c_p_n_s_m3)),
            ("c_s_n_s_m3", Some(row.c_s_n_s_m3)),
        ] {
            if let Some(v) = v {
                ck.positive(&format!("{rp}.{k}"), v);
            }
        }
    }
    if b.method == "midas_compat" && b.paper_table2.len() != soil.layers.len() {
        ck.err(&format!("{bp}.paper_table2"), "midas_compat needs one row per soil layer");
    }
}

impl From<RawSoil> for Soil {
    fn from(r: RawSoil) -> Soil {
        Soil { layers: r.layers.into_iter().map(Into::into).collect() }
    }
}

impl From<RawDepthReference> for DepthReference {
    fn from(r: RawDepthReference) -> DepthReference {
        match r {
            RawDepthReference::Crown => DepthReference::Crown,
            RawDepthReference::Axis => DepthReference::Axis,
        }
    }
}

impl From<RawTunnel> for Tunnel {
    fn from(r: RawTunnel) -> Tunnel {
        Tunnel {
            kind: r.kind,
            outer_diameter_m: r.outer_diameter_m,
            lining_thickness_m: r.lining_thickness_m,
            buried_depth_m: r.buried_depth_m,
            buried_depth_to: r.buried_depth_to.into(),
            tube_spacing_m: r.tube_spacing_m,
            lining: r.lining.into(),
            track_bed: r.track_bed.into(),
        }
    }
}

impl From<RawFeModel> for FeModel {
    fn from(r: RawFeModel) -> FeModel {
        FeModel {
            length_m: r.length_m,
            width_m: r.width_m,
            height_m: r.height_m,
            mesh_near_field_m: r.mesh_near_field_m,
            mesh_far_field_m: r.mesh_far_field_m,
            mesh_bottom_layer_m: r.mesh_bottom_layer_m,
            n_elements: r.n_elements,
            time_step_s: r.time_step_s,
            duration_s: r.duration_s,
            rayleigh: r.rayleigh.into(),
            boundary: r.boundary.into(),
        }
    }
}

impl From<RawRayleigh> for Rayleigh {
    fn from(r: RawRayleigh) -> Rayleigh {
        Rayleigh {
            damping_ratio: r.damping_ratio,
            f1_hz: r.f1_hz,
            f2_hz: r.f2_hz,
            alpha_per_s: r.alpha_per_s,
            beta_s: r.beta_s,
        }
    }
}

impl From<RawBoundary> for Boundary {
    fn from(r: RawBoundary) -> Boundary {
        Boundary {
            method: r.method,
            alpha_normal: r.alpha_normal,
            alpha_tangential: r.alpha_tangential,
            paper_table2: r.paper_table2.into_iter().map(Into::into).collect(),
        }
    }
}

impl From<RawBoundaryCoefficients> for BoundaryCoefficients {
    fn from(r: RawBoundaryCoefficients) -> BoundaryCoefficients {
        BoundaryCoefficients {
            layer: r.layer,
            k_x_n_m3: r.k_x_n_m3,
            k_y_n_m3: r.k_y_n_m3,
            k_z_n_m3: r.k_z_n_m3,
            c_p_n_s_m3: r.c_p_n_s_m3,
            c_s_n_s_m3: r.c_s_n_s_m3,
        }
    }
}
