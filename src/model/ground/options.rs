//! Numerical settings of the 2.5D ground model: resolution, domain extent, absorbing boundary
//! (PML or Liu viscous-spring), damping model, tunnel-interior geometry, with documented
//! defaults and range checks.

use super::factor::SparseSolver;
use super::section::DEFAULT_FILL_DEPTH_M;
use super::GroundError;
use crate::model::site::ModelSite;

/// Which speed sets the PML amplitude σ0 = (m+1)·c·ln(1/R)/(2L).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PmlSpeed {
    /// The shear-wave speed of the PML medium (default: S and Rayleigh waves carry the surface
    /// response; P waves then get the weaker ln(1/R)·c_s/c_p).
    Shear,
    /// The P-wave speed.
    Pressure,
}

/// Perfectly matched layer: frequency-domain complex stretching s(ξ) = 1 − i·σ(ξ)/ω in x at the
/// sides and in z at the bottom (and top for the full-space case), σ(ξ) = σ0·(ξ/L)^m, ξ the
/// depth into the layer. For a wave of speed c entering at normal incidence the round-trip
/// amplitude is exp(−2σ0L/((m+1)c)) = R, independent of frequency (ground-and-piles §2.4,
/// Basu & Chopra 2003 with a0 = ωb/c folded into σ/ω; applied element by element in the spirit
/// of Kausel & Barbosa 2012).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PmlOptions {
    /// Element layers through the PML (thickness = layers × the local element size).
    pub layers: usize,
    /// Target normal-incidence reflection coefficient R (amplitude).
    pub reflection: f64,
    /// Polynomial order m of the profile.
    pub order: i32,
    /// Reference speed for σ0.
    pub speed: PmlSpeed,
}

impl Default for PmlOptions {
    fn default() -> Self {
        PmlOptions { layers: 8, reflection: 1e-3, order: 2, speed: PmlSpeed::Shear }
    }
}

/// The absorbing boundary.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoundaryKind {
    /// PML strips (default).
    Pml(PmlOptions),
    /// Liu et al. (2006) viscous-spring boundary on the sides and bottom of the physical box:
    /// per unit length K_N = α_N·G/R, K_T = α_T·G/R, C_N = ρc_p, C_T = ρc_s (ground-and-piles
    /// §2.1), R the distance of the boundary point from `source` (x, z).
    LiuViscousSpring { alpha_normal: f64, alpha_tangential: f64, source: [f64; 2] },
}

/// Material damping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// Complex Lamé constants λ(1 + iη), μ(1 + iη), η = 2ζ per medium (default).
    Hysteretic,
    /// The paper's C = αM + βK: Z = K(1 + iωβ) + (iωα − ω²)M, media undamped otherwise.
    Rayleigh { alpha_per_s: f64, beta_s: f64 },
}

/// All numerical settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundOptions {
    /// Highest frequency the mesh resolves, Hz.
    pub f_max_hz: f64,
    /// Nodes per shear wavelength (quadratic elements: h ≤ 2λ_s/this). Default 8.
    pub nodes_per_wavelength: f64,
    /// Force a uniform element size, m (an error if it cannot resolve f_max).
    pub element_size_m: Option<f64>,
    /// Left edge of the physical domain, m (PML beyond). Default −30 m: the receivers are on
    /// the +x side, the PML absorbs whatever leaves to the left.
    pub x_min_m: f64,
    /// Right edge of the physical domain, m. Default 70 m (receivers to 60 m + 10 m).
    pub x_max_m: f64,
    /// Depth of the physical domain, m (layers below continue into the bottom PML). Default
    /// the site's `model.fe.height_m` (40 m).
    pub depth_m: f64,
    /// Traction-free surface at z = 0 (false: PML above too, the full-space validation case).
    pub free_surface: bool,
    /// Absorbing boundary.
    pub boundary: BoundaryKind,
    /// Damping model.
    pub damping: Damping,
    /// Invert fill depth at the tube centreline, m.
    pub fill_depth_m: f64,
    /// Soil between the lining and the tube's square block, m.
    pub ogrid_margin_m: f64,
    /// Element rings through the lining.
    pub lining_elements: usize,
    /// Use 3:1 transitions under a slow top layer.
    pub transition: bool,
    /// Sparse direct solver.
    pub solver: SparseSolver,
}

impl Default for GroundOptions {
    fn default() -> Self {
        GroundOptions {
            f_max_hz: 100.0,
            nodes_per_wavelength: 8.0,
            element_size_m: None,
            x_min_m: -30.0,
            x_max_m: 70.0,
            depth_m: 40.0,
            free_surface: true,
            boundary: BoundaryKind::Pml(PmlOptions::default()),
            damping: Damping::Hysteretic,
            fill_depth_m: DEFAULT_FILL_DEPTH_M,
            ogrid_margin_m: 1.5,
            lining_elements: 2,
            transition: true,
            solver: SparseSolver::ComplexLdlt,
        }
    }
}

/// Build a band's mesh for f_max = this × the band's upper edge: with 8 nodes per λ_s the band
/// level then changes by < 0.5 dB under refinement (0.17 dB measured at 0.71·f_max, 0.58 dB at
/// 0.9·f_max; `tests/it/model_ground.rs::mesh_convergence_band_levels_within_half_db`).
pub const CONVERGED_MESH_FACTOR: f64 = 1.25;

impl GroundOptions {
    /// Defaults for a site at `f_max_hz`: depth from `model.fe.height_m`.
    pub fn for_site(site: &ModelSite, f_max_hz: f64) -> GroundOptions {
        GroundOptions { f_max_hz, depth_m: site.fe.height_m, ..GroundOptions::default() }
    }

    /// Defaults for a site whose mesh serves frequencies up to `upper_edge_hz` (a band's upper
    /// edge) with the converged-mesh margin [`CONVERGED_MESH_FACTOR`].
    pub fn for_band(site: &ModelSite, upper_edge_hz: f64) -> GroundOptions {
        GroundOptions::for_site(site, CONVERGED_MESH_FACTOR * upper_edge_hz)
    }

    /// The paper's Rayleigh damping (site `[model.fe.rayleigh]`) instead of hysteretic.
    pub fn with_site_rayleigh(self, site: &ModelSite) -> GroundOptions {
        let r = &site.fe.rayleigh;
        GroundOptions {
            damping: Damping::Rayleigh { alpha_per_s: r.alpha_per_s, beta_s: r.beta_s },
            ..self
        }
    }

    pub(super) fn validate(&self) -> Result<(), GroundError> {
        let bad = |field: &'static str, value: f64, expected: &'static str| {
            Err(GroundError::BadOption { field, value, expected })
        };
        if !(self.f_max_hz.is_finite() && self.f_max_hz > 0.0) {
            return bad("f_max_hz", self.f_max_hz, "> 0");
        }
        if !(self.nodes_per_wavelength >= 4.0 && self.nodes_per_wavelength.is_finite()) {
            return bad("nodes_per_wavelength", self.nodes_per_wavelength, "≥ 4");
        }
        if let Some(h) = self.element_size_m {
            if !(h.is_finite() && h > 0.0) {
                return bad("element_size_m", h, "> 0");
            }
        }
        if self.x_max_m.partial_cmp(&self.x_min_m) != Some(std::cmp::Ordering::Greater) {
            return bad("x_max_m", self.x_max_m, "> x_min_m");
        }
        if !(self.depth_m.is_finite() && self.depth_m > 0.0) {
            return bad("depth_m", self.depth_m, "> 0");
        }
        if self.fill_depth_m.is_nan() || self.fill_depth_m <= 0.0 {
            return bad("fill_depth_m", self.fill_depth_m, "> 0");
        }
        if self.ogrid_margin_m.is_nan() || self.ogrid_margin_m <= 0.0 {
            return bad("ogrid_margin_m", self.ogrid_margin_m, "> 0");
        }
        match self.boundary {
            BoundaryKind::Pml(p) => {
                if p.layers == 0 {
                    return bad("pml.layers", 0.0, "≥ 1");
                }
                if !(p.reflection > 0.0 && p.reflection < 1.0) {
                    return bad("pml.reflection", p.reflection, "in (0, 1)");
                }
                if p.order < 0 {
                    return bad("pml.order", p.order as f64, "≥ 0");
                }
            }
            BoundaryKind::LiuViscousSpring { alpha_normal, alpha_tangential, .. } => {
                if !(alpha_normal > 0.0 && alpha_tangential > 0.0) {
                    return bad("liu.alpha", alpha_normal.min(alpha_tangential), "> 0");
                }
                if !self.free_surface {
                    return bad(
                        "free_surface",
                        0.0,
                        "true with the Liu boundary (it has no top boundary)",
                    );
                }
            }
        }
        if let Damping::Rayleigh { alpha_per_s, beta_s } = self.damping {
            if !(alpha_per_s >= 0.0 && beta_s >= 0.0) {
                return bad("rayleigh", alpha_per_s.min(beta_s), "≥ 0");
            }
        }
        Ok(())
    }
}
