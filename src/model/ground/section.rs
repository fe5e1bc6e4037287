//! The physical cross-section the 2.5D model discretises: horizontal soil layers, circular
//! lined tubes with a flat-topped invert fill, and the materials, all in SI units, with the
//! checks that make a mesh possible (positive thicknesses, ν < 0.5, tubes that neither overlap
//! nor leave the ground). Built from a [`ModelSite`] by [`Section::from_site`], or
//! by hand for validation cases (homogeneous full space and half-space).
//!
//! Coordinates: x lateral (m, 0 = line centreline, midway between the tubes), z depth (m,
//! positive downward, 0 = ground surface), y along the track (the transformed direction).

use super::GroundError;
use crate::model::site::ModelSite;

/// An isotropic, hysteretically damped medium.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Medium {
    /// Young's modulus E, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio ν, in (0, 0.5).
    pub poisson_ratio: f64,
    /// Density ρ, kg/m³.
    pub density_kg_m3: f64,
    /// Damping ratio ζ; the hysteretic loss factor is η = 2ζ (complex Lamé constants
    /// λ(1 + iη), μ(1 + iη)).
    pub damping_ratio: f64,
}

impl Medium {
    /// Shear modulus μ = E/(2(1+ν)), Pa.
    pub fn mu_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }
    /// Lamé λ = Eν/((1+ν)(1−2ν)), Pa.
    pub fn lambda_pa(&self) -> f64 {
        let nu = self.poisson_ratio;
        self.youngs_modulus_pa * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    }
    /// Shear-wave speed (undamped), m/s.
    pub fn cs_m_s(&self) -> f64 {
        (self.mu_pa() / self.density_kg_m3).sqrt()
    }
    /// P-wave speed (undamped), m/s.
    pub fn cp_m_s(&self) -> f64 {
        ((self.lambda_pa() + 2.0 * self.mu_pa()) / self.density_kg_m3).sqrt()
    }
    /// Hysteretic loss factor η = 2ζ.
    pub fn loss_factor(&self) -> f64 {
        2.0 * self.damping_ratio
    }

    fn check(&self, what: &str) -> Result<(), GroundError> {
        let bad = |field: &'static str, value: f64, expected: &'static str| {
            Err(GroundError::BadMaterial { what: what.to_string(), field, value, expected })
        };
        if !(self.youngs_modulus_pa.is_finite() && self.youngs_modulus_pa > 0.0) {
            return bad("youngs_modulus_pa", self.youngs_modulus_pa, "> 0");
        }
        if !(self.poisson_ratio > 0.0 && self.poisson_ratio < 0.5) {
            return bad("poisson_ratio", self.poisson_ratio, "in (0, 0.5)");
        }
        if !(self.density_kg_m3.is_finite() && self.density_kg_m3 > 0.0) {
            return bad("density_kg_m3", self.density_kg_m3, "> 0");
        }
        if !(self.damping_ratio >= 0.0 && self.damping_ratio < 0.5) {
            return bad("damping_ratio", self.damping_ratio, "in [0, 0.5)");
        }
        Ok(())
    }
}

/// One horizontal soil layer, top down. The last layer continues below the model base (into
/// the bottom PML, i.e. it is a half-space).
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Name, e.g. "silty clay".
    pub name: String,
    /// Thickness, m (> 0; ignored for the last layer, which extends downward without end).
    pub thickness_m: f64,
    /// Its medium.
    pub medium: Medium,
}

/// One lined circular tube with a concrete invert fill (track bed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tube {
    /// Lateral position of the axis, m.
    pub x_m: f64,
    /// Depth of the axis, m.
    pub axis_depth_m: f64,
    /// Outer radius of the lining, m.
    pub outer_radius_m: f64,
    /// Lining thickness, m.
    pub lining_m: f64,
    /// Depth of the invert fill at the tube's centreline, measured up from the lining's inner
    /// surface, m. Its flat top (a chord of the inner circle) is the support level.
    pub fill_depth_m: f64,
}

impl Tube {
    /// Inner radius of the lining, m.
    pub fn inner_radius_m(&self) -> f64 {
        self.outer_radius_m - self.lining_m
    }
    /// Depth of the flat top of the invert fill (the support level), m.
    pub fn support_depth_m(&self) -> f64 {
        self.axis_depth_m + self.inner_radius_m() - self.fill_depth_m
    }
    /// Half-width of the fill's flat top, m.
    pub fn support_half_width_m(&self) -> f64 {
        let r = self.inner_radius_m();
        let h = r - self.fill_depth_m;
        (r * r - h * h).max(0.0).sqrt()
    }
    /// Whether (x, z) lies in the tube's air space (inside the lining, above the fill).
    pub fn in_air(&self, x: f64, z: f64) -> bool {
        let (dx, dz) = (x - self.x_m, z - self.axis_depth_m);
        (dx * dx + dz * dz).sqrt() < self.inner_radius_m() && z < self.support_depth_m()
    }
}

/// The cross-section: layers, tubes and the structural materials.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Soil layers from the surface down.
    pub layers: Vec<Layer>,
    /// Tubes (none for the free-field validation cases).
    pub tubes: Vec<Tube>,
    /// Lining concrete.
    pub lining: Medium,
    /// Invert fill / track-bed concrete.
    pub fill: Medium,
}

/// Default invert-fill depth at the tube centreline, m (not in the paper; a reading: the
/// concrete fill of a 5.4 m shield tube under a floating slab is typically 0.8–1.2 m deep at
/// the centre). Parameter [`super::GroundOptions::fill_depth_m`].
pub const DEFAULT_FILL_DEPTH_M: f64 = 1.0;

impl Section {
    /// The site's section: Table 1 layers (the last continues below the model base: the
    /// site's "layer 3 truncated at the model bottom" becomes layer 3 extending into the PML),
    /// the twin tubes at ±spacing/2 with the site's buried-depth reading, lining and track bed
    /// from `[model.tunnel]`. Concrete has no damping in the site file: it gets the paper's
    /// Rayleigh target ζ (`model.fe.rayleigh.damping_ratio`, 0.03) as a hysteretic ratio.
    pub fn from_site(site: &ModelSite, fill_depth_m: f64) -> Result<Section, GroundError> {
        let m = site;
        let layers = m
            .soil
            .layers
            .iter()
            .map(|l| Layer {
                name: l.name.clone(),
                thickness_m: l.thickness_m,
                medium: Medium {
                    youngs_modulus_pa: l.youngs_modulus_pa,
                    poisson_ratio: l.poisson_ratio,
                    density_kg_m3: l.density_kg_m3,
                    damping_ratio: l.damping_ratio,
                },
            })
            .collect();
        let t = &m.tunnel;
        let zeta = m.fe.rayleigh.damping_ratio;
        let concrete = |c: &crate::model::site::material::Material| Medium {
            youngs_modulus_pa: c.youngs_modulus_pa,
            poisson_ratio: c.poisson_ratio,
            density_kg_m3: c.density_kg_m3,
            damping_ratio: zeta,
        };
        let tube = |x: f64| Tube {
            x_m: x,
            axis_depth_m: t.axis_depth_m(),
            outer_radius_m: t.outer_diameter_m / 2.0,
            lining_m: t.lining_thickness_m,
            fill_depth_m,
        };
        let s = Section {
            layers,
            tubes: vec![tube(-t.tube_spacing_m / 2.0), tube(t.tube_spacing_m / 2.0)],
            lining: concrete(&t.lining),
            fill: concrete(&t.track_bed),
        };
        s.validate()?;
        Ok(s)
    }

    /// A single-medium section without tubes (validation cases).
    pub fn homogeneous(medium: Medium) -> Section {
        Section {
            layers: vec![Layer { name: "homogeneous".into(), thickness_m: 1.0, medium }],
            tubes: Vec::new(),
            lining: medium,
            fill: medium,
        }
    }

    /// Depths of the layer interfaces (tops of layers 2..), m.
    pub fn interfaces_m(&self) -> Vec<f64> {
        let mut z = 0.0;
        let mut out = Vec::new();
        for l in self.layers.iter().take(self.layers.len().saturating_sub(1)) {
            z += l.thickness_m;
            out.push(z);
        }
        out
    }

    /// Index of the layer at depth z (z ≥ 0; the last layer below all interfaces).
    pub fn layer_at(&self, z: f64) -> usize {
        self.interfaces_m().iter().take_while(|&&zi| z > zi).count()
    }

    /// Checks materials, thicknesses and tube geometry.
    pub fn validate(&self) -> Result<(), GroundError> {
        if self.layers.is_empty() {
            return Err(GroundError::Geometry("the section has no soil layer".into()));
        }
        let n = self.layers.len();
        for (i, l) in self.layers.iter().enumerate() {
            l.medium.check(&format!("layer {} ({})", i + 1, l.name))?;
            if i + 1 < n && !(l.thickness_m.is_finite() && l.thickness_m > 0.0) {
                return Err(GroundError::LayerThickness {
                    layer: i + 1,
                    name: l.name.clone(),
                    thickness_m: l.thickness_m,
                });
            }
        }
        self.lining.check("lining")?;
        self.fill.check("track bed")?;
        for (i, t) in self.tubes.iter().enumerate() {
            let ok = t.outer_radius_m > 0.0
                && t.lining_m > 0.0
                && t.lining_m < t.outer_radius_m
                && t.fill_depth_m > 0.0
                && t.fill_depth_m < t.inner_radius_m();
            if !ok {
                return Err(GroundError::Geometry(format!(
                    "tube {}: radius {} m, lining {} m, fill depth {} m: need 0 < lining < radius \
                     and 0 < fill depth < inner radius",
                    i + 1,
                    t.outer_radius_m,
                    t.lining_m,
                    t.fill_depth_m
                )));
            }
            if t.axis_depth_m - t.outer_radius_m <= 0.0 {
                return Err(GroundError::Geometry(format!(
                    "tube {}: crown at depth {} m is not below the surface",
                    i + 1,
                    t.axis_depth_m - t.outer_radius_m
                )));
            }
            for (j, u) in self.tubes.iter().enumerate().skip(i + 1) {
                let d =
                    ((t.x_m - u.x_m).powi(2) + (t.axis_depth_m - u.axis_depth_m).powi(2)).sqrt();
                if d <= t.outer_radius_m + u.outer_radius_m {
                    return Err(GroundError::TubesOverlap {
                        first: i + 1,
                        second: j + 1,
                        distance_m: d,
                        min_m: t.outer_radius_m + u.outer_radius_m,
                    });
                }
            }
        }
        Ok(())
    }
}
