//! The ground side of a site as the model takes it: soil layers (Table 1), the twin shield
//! tunnel (§2.2) and the FE model settings (size, mesh, time integration, Rayleigh damping,
//! boundary; §2.2, §3.1, Table 2). Plain SI data; `config::ground` reads and checks it.

use super::material::Material;

/// The layered soil, top down.
#[derive(Debug, Clone, PartialEq)]
pub struct Soil {
    /// Layers from the surface down (Table 1).
    pub layers: Vec<SoilLayer>,
}

/// One horizontal soil layer. (E, ν, ρ) are primary; Vs and G are "as given" and checked. A
/// layer given by (Vs, Vp, ρ) alone gets (E, ν) from them when it is read.
#[derive(Debug, Clone, PartialEq)]
pub struct SoilLayer {
    /// Soil type, e.g. "silty clay".
    pub name: String,
    /// Layer thickness, m (> 0).
    pub thickness_m: f64,
    /// Density ρ, kg/m³.
    pub density_kg_m3: f64,
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν, in (0, 0.5).
    pub poisson_ratio: f64,
    /// Shear-wave speed as printed, m/s (checked against (E, ν, ρ)).
    pub shear_wave_velocity_m_s: Option<f64>,
    /// P-wave speed as printed, m/s (checked).
    pub p_wave_velocity_m_s: Option<f64>,
    /// Shear modulus as printed, Pa (checked against E/(2(1+ν))).
    pub shear_modulus_pa: Option<f64>,
    /// Material damping ratio ζ (hysteretic loss factor η = 2ζ), in [0, 1).
    pub damping_ratio: f64,
}

/// Which point the tunnel's buried depth is measured to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DepthReference {
    /// Depth of the crown (top of the lining), i.e. the cover.
    Crown,
    /// Depth of the tunnel axis.
    Axis,
}

/// The twin-bore shield tunnel.
#[derive(Debug, Clone, PartialEq)]
pub struct Tunnel {
    /// Construction type; only `double_hole_shield` is known.
    pub kind: String,
    /// Outer diameter of each tube, m.
    pub outer_diameter_m: f64,
    /// Segment (lining) thickness, m.
    pub lining_thickness_m: f64,
    /// Buried depth as stated, m; see `buried_depth_to`.
    pub buried_depth_m: f64,
    /// What `buried_depth_m` is measured to.
    pub buried_depth_to: DepthReference,
    /// Centre-to-centre distance of the two tubes, m (not stated in the paper).
    pub tube_spacing_m: f64,
    /// Reinforced-concrete lining.
    pub lining: Material,
    /// Foundation backfill and roadbed plate.
    pub track_bed: Material,
}

/// FE model of the track bed–tunnel–soil system.
#[derive(Debug, Clone, PartialEq)]
pub struct FeModel {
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
    pub rayleigh: Rayleigh,
    /// Absorbing boundary.
    pub boundary: Boundary,
}

/// Rayleigh damping C = αM + βK, two-point fit of ζ at f1 and f2.
#[derive(Debug, Clone, PartialEq)]
pub struct Rayleigh {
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
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// `liu_viscous_spring` (K = α·G/R, c = ρc) or `midas_compat` (use `paper_table2`).
    pub method: String,
    /// Liu normal spring factor α_N.
    pub alpha_normal: f64,
    /// Liu tangential spring factor α_T.
    pub alpha_tangential: f64,
    /// Table 2 as printed (SI), one entry per layer.
    pub paper_table2: Vec<BoundaryCoefficients>,
}

/// One row of Table 2, converted to SI (N/m³, N·s/m³).
#[derive(Debug, Clone, PartialEq)]
pub struct BoundaryCoefficients {
    /// Stratum number (1-based, as in Table 1).
    pub layer: u32,
    /// Spring coefficient k_x, N/m³.
    pub k_x_n_m3: f64,
    /// Spring coefficient k_y, N/m³.
    pub k_y_n_m3: f64,
    /// Spring coefficient k_z, N/m³ ("--" in the table for layers 1–2).
    pub k_z_n_m3: Option<f64>,
    /// P dashpot per unit area, N·s/m³.
    pub c_p_n_s_m3: f64,
    /// S dashpot per unit area, N·s/m³.
    pub c_s_n_s_m3: f64,
}

impl SoilLayer {
    /// The layer's elastic material (primaries only).
    pub fn material(&self) -> Material {
        Material {
            youngs_modulus_pa: self.youngs_modulus_pa,
            poisson_ratio: self.poisson_ratio,
            density_kg_m3: self.density_kg_m3,
            shear_wave_velocity_m_s: None,
            p_wave_velocity_m_s: None,
        }
    }
}

impl Tunnel {
    /// Depth of the tube axis below the surface, m.
    pub fn axis_depth_m(&self) -> f64 {
        match self.buried_depth_to {
            DepthReference::Crown => self.buried_depth_m + self.outer_diameter_m / 2.0,
            DepthReference::Axis => self.buried_depth_m,
        }
    }
    /// Depth of the invert (bottom of the lining), m.
    pub fn invert_depth_m(&self) -> f64 {
        self.axis_depth_m() + self.outer_diameter_m / 2.0
    }
}

impl Rayleigh {
    /// ζ(f) = α/(2ω) + βω/2.
    pub fn damping_at(&self, f_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f_hz;
        self.alpha_per_s / (2.0 * w) + self.beta_s * w / 2.0
    }
}
