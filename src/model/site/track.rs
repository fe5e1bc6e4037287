//! The track as the model takes it: ordinary (fastened) track of Table 3 and the floating-slab
//! variants (Table 4 with Table 3's slab values). Plain SI data; `config::track` reads and checks
//! it.

/// Ordinary track: rails on discrete fasteners (Table 3).
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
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
#[derive(Debug, Clone, PartialEq)]
pub struct FstVariant {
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
    pub stated_natural_frequency_hz: Option<f64>,
}

impl FstVariant {
    /// Rigid-slab natural frequency f0 = √(K/m)/2π with K = 2k/d, m = ρ·B·h, Hz.
    pub fn natural_frequency_hz(&self) -> f64 {
        let k = 2.0 * self.isolator_stiffness_n_m / self.isolator_spacing_m;
        let m = self.slab_density_kg_m3 * self.slab_width_m * self.slab_thickness_m;
        (k / m).sqrt() / (2.0 * std::f64::consts::PI)
    }
}
