//! Parameters of the track model (SI, per the paper's Tables 3–4) and their validation, plus
//! conversions from the site description (`model::site::{Track, FstVariant}`).
//!
//! Decisions where the paper is silent (track-model §7.5), all explicit fields with defaults:
//! the cell is one slab plus one joint gap, L_s = slab length + gap (default 25.0 + 0.2 = 25.2 m,
//! so that 42 fasteners at 0.6 m and 21 spring pairs at 1.2 m fit a cell exactly); the first
//! fastener sits 0.3 m and the first spring pair 0.6 m from the slab's leading end; the rails at
//! x = ∓0.7465 m (contact half spacing), the springs at x = ∓1.0 m. L_s must be an integer
//! multiple of the fastener spacing and of the spring spacing, and every fastener and spring must
//! lie on the slab; otherwise [`TrackError::SlabLayout`].

use super::error::{non_negative, positive, TrackError};
use super::rail::Rail;
use crate::model::site::track::{FstVariant, Track};

/// Rail and fastener data (Table 3).
#[derive(Debug, Clone, PartialEq)]
pub struct RailParams {
    /// Rail mass per metre m, kg/m.
    pub mass_kg_m: f64,
    /// Rail bending stiffness EI, N·m².
    pub bending_stiffness_n_m2: f64,
    /// Rail hysteretic loss factor η (EI* = EI(1 + iη·sgn ω)).
    pub loss_factor: f64,
    /// Fastener stiffness k_r, N/m (per fastener, per rail).
    pub fastener_stiffness_n_m: f64,
    /// Fastener viscous damping c_r, N·s/m.
    pub fastener_damping_n_s_m: f64,
    /// Fastener spacing L, m.
    pub fastener_spacing_m: f64,
    /// Lateral position of each rail (and wheel–rail contact) from the track centre, m.
    pub rail_half_spacing_m: f64,
}

/// How the slab mass is given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SlabMass {
    /// Density ρ_s, kg/m³ (the paper's Table 3 "2500 kg/m", track-model §7.2).
    Density(f64),
    /// Mass per metre ρ·B·h, kg/m; must be consistent with the density reading.
    PerMetre {
        /// Density, kg/m³.
        density_kg_m3: f64,
        /// Stated mass per metre, kg/m.
        mass_kg_m: f64,
    },
}

/// Floating slab, its steel springs and the cell layout.
#[derive(Debug, Clone, PartialEq)]
pub struct SlabParams {
    /// Slab length along the track, m.
    pub length_m: f64,
    /// Joint gap to the next slab, m (cell length L_s = length + gap).
    pub joint_gap_m: f64,
    /// Slab width B, m.
    pub width_m: f64,
    /// Slab thickness h, m.
    pub thickness_m: f64,
    /// Slab mass.
    pub mass: SlabMass,
    /// Young's modulus E_s, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson ratio ν_s (not in the paper; default 0.2).
    pub poisson_ratio: f64,
    /// Slab hysteretic loss factor η_s.
    pub loss_factor: f64,
    /// Stiffness of one spring (isolator), N/m.
    pub spring_stiffness_n_m: f64,
    /// Viscous damping of one spring, N·s/m (per isolator, §7.3).
    pub spring_damping_n_s_m: f64,
    /// Longitudinal spring spacing d, m (one spring pair per cross-section).
    pub spring_spacing_m: f64,
    /// Lateral position of the springs from the track centre, m.
    pub spring_half_spacing_m: f64,
    /// First spring pair from the slab's leading end (y = 0), m.
    pub first_spring_offset_m: f64,
    /// First fastener from the slab's leading end, m.
    pub first_fastener_offset_m: f64,
    /// Legendre Ritz basis size along the track.
    pub ritz_along: usize,
    /// Legendre Ritz basis size across the track.
    pub ritz_across: usize,
    /// Free-plate modes above this frequency are dropped from the cell, Hz.
    pub mode_cutoff_hz: f64,
}

impl SlabParams {
    /// Slab density, kg/m³.
    pub fn density(&self) -> f64 {
        match self.mass {
            SlabMass::Density(r) => r,
            SlabMass::PerMetre { density_kg_m3, .. } => density_kg_m3,
        }
    }
    /// Cell length L_s = slab length + joint gap, m.
    pub fn cell_length(&self) -> f64 {
        self.length_m + self.joint_gap_m
    }
    /// Rigid slab-on-springs estimate f0 = √((2k_s/d)/(ρBh))/2π, Hz (track-model §8).
    pub fn rigid_natural_frequency_hz(&self) -> f64 {
        let k = 2.0 * self.spring_stiffness_n_m / self.spring_spacing_m;
        let m = self.density() * self.width_m * self.thickness_m;
        (k / m).sqrt() / (2.0 * std::f64::consts::PI)
    }
}

/// What carries the fasteners.
#[derive(Debug, Clone, PartialEq)]
pub enum Support {
    /// Fasteners on a rigid base (the direct ordinary-track check, track-model §3.4–3.5).
    RigidBase,
    /// Fasteners on a floating slab on springs to a rigid base (CFST, SFST, or ordinary track
    /// with stiff springs).
    FloatingSlab(SlabParams),
}

/// Complete track parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackParams {
    /// Rails and fasteners.
    pub rail: RailParams,
    /// Support.
    pub support: Support,
}

/// Default slab joint gap, m (not in the paper).
pub const DEFAULT_JOINT_GAP_M: f64 = 0.2;

impl RailParams {
    /// From the project's `[model.track]`.
    pub fn from_site(t: &Track) -> Self {
        RailParams {
            mass_kg_m: t.rail_mass_kg_m,
            bending_stiffness_n_m2: t.rail_bending_stiffness_n_m2,
            loss_factor: t.rail_loss_factor,
            fastener_stiffness_n_m: t.fastener_stiffness_n_m,
            fastener_damping_n_s_m: t.fastener_damping_n_s_m,
            fastener_spacing_m: t.fastener_spacing_m,
            rail_half_spacing_m: t.contact_half_spacing_m,
        }
    }

    pub(crate) fn rail(&self) -> Rail {
        Rail { ei: self.bending_stiffness_n_m2, mass: self.mass_kg_m, eta: self.loss_factor }
    }

    /// Validate; a rail "mass per metre" above 1000 kg/m is a density (steel ≈ 7850 kg/m³).
    pub fn validate(&self) -> Result<(), TrackError> {
        positive("rail.mass_kg_m", self.mass_kg_m, "rail mass per metre")?;
        if self.mass_kg_m > 1000.0 {
            return Err(TrackError::Invalid {
                key: "rail.mass_kg_m".into(),
                reason: format!(
                    "{} kg/m is not a rail mass per metre (30–80 kg/m); it looks like a density in kg/m³",
                    self.mass_kg_m
                ),
            });
        }
        positive("rail.bending_stiffness_n_m2", self.bending_stiffness_n_m2, "rail EI")?;
        positive("rail.loss_factor", self.loss_factor, "rail loss factor (needs damping > 0)")?;
        positive("rail.fastener_stiffness_n_m", self.fastener_stiffness_n_m, "fastener stiffness")?;
        non_negative(
            "rail.fastener_damping_n_s_m",
            self.fastener_damping_n_s_m,
            "fastener damping",
        )?;
        positive("rail.fastener_spacing_m", self.fastener_spacing_m, "fastener spacing")?;
        positive("rail.rail_half_spacing_m", self.rail_half_spacing_m, "rail lateral position")?;
        Ok(())
    }
}

impl SlabParams {
    /// From a `[[model.fst]]` variant, with the documented layout defaults.
    pub fn from_site(v: &FstVariant) -> Self {
        SlabParams {
            length_m: v.slab_length_m,
            joint_gap_m: DEFAULT_JOINT_GAP_M,
            width_m: v.slab_width_m,
            thickness_m: v.slab_thickness_m,
            mass: SlabMass::Density(v.slab_density_kg_m3),
            youngs_modulus_pa: v.slab_youngs_modulus_pa,
            poisson_ratio: v.slab_poisson_ratio,
            loss_factor: v.slab_loss_factor,
            spring_stiffness_n_m: v.isolator_stiffness_n_m,
            spring_damping_n_s_m: v.isolator_damping_n_s_m,
            spring_spacing_m: v.isolator_spacing_m,
            spring_half_spacing_m: v.isolator_lateral_offset_m,
            first_spring_offset_m: 0.6,
            first_fastener_offset_m: 0.3,
            ritz_along: 28,
            ritz_across: 5,
            mode_cutoff_hz: 800.0,
        }
    }

    /// Validate the slab against the rail layout; returns (N_r fasteners, N_s spring pairs).
    pub fn validate(&self, rail: &RailParams) -> Result<(usize, usize), TrackError> {
        positive("slab.length_m", self.length_m, "slab length")?;
        non_negative("slab.joint_gap_m", self.joint_gap_m, "joint gap")?;
        positive("slab.width_m", self.width_m, "slab width")?;
        positive("slab.thickness_m", self.thickness_m, "slab thickness")?;
        positive("slab.youngs_modulus_pa", self.youngs_modulus_pa, "slab Young's modulus")?;
        positive("slab.spring_stiffness_n_m", self.spring_stiffness_n_m, "spring stiffness")?;
        non_negative("slab.spring_damping_n_s_m", self.spring_damping_n_s_m, "spring damping")?;
        positive("slab.spring_spacing_m", self.spring_spacing_m, "spring spacing")?;
        positive(
            "slab.spring_half_spacing_m",
            self.spring_half_spacing_m,
            "spring lateral position",
        )?;
        positive("slab.loss_factor", self.loss_factor, "slab loss factor (needs damping > 0)")?;
        positive("slab.mode_cutoff_hz", self.mode_cutoff_hz, "mode cut-off")?;
        if !(self.poisson_ratio > 0.0 && self.poisson_ratio < 0.5) {
            return Err(TrackError::Invalid {
                key: "slab.poisson_ratio".into(),
                reason: format!("{} must lie in (0, 0.5)", self.poisson_ratio),
            });
        }
        if self.ritz_along < 2 || self.ritz_across < 2 {
            return Err(TrackError::Invalid {
                key: "slab.ritz_along/ritz_across".into(),
                reason: "at least 2 × 2 Legendre terms (the rigid-body modes)".into(),
            });
        }
        let area = self.width_m * self.thickness_m;
        match self.mass {
            SlabMass::Density(r) => {
                positive("slab.density_kg_m3", r, "slab density")?;
            }
            SlabMass::PerMetre { density_kg_m3, mass_kg_m } => {
                positive("slab.density_kg_m3", density_kg_m3, "slab density")?;
                positive("slab.mass_kg_m", mass_kg_m, "slab mass per metre")?;
                let expected = density_kg_m3 * area;
                if (mass_kg_m / expected - 1.0).abs() > 1e-3 {
                    if (mass_kg_m / density_kg_m3 - 1.0).abs() < 0.05 {
                        return Err(TrackError::DensityForMassPerMetre {
                            key: "slab.mass_kg_m".into(),
                            value: mass_kg_m,
                            expected_kg_m: expected,
                            area_m2: area,
                        });
                    }
                    return Err(TrackError::Invalid {
                        key: "slab.mass_kg_m".into(),
                        reason: format!(
                            "{mass_kg_m} kg/m disagrees with ρ·B·h = {expected:.1} kg/m"
                        ),
                    });
                }
            }
        }
        if self.spring_half_spacing_m > self.width_m / 2.0
            || rail.rail_half_spacing_m > self.width_m / 2.0
        {
            return Err(TrackError::SlabLayout {
                key: "slab.spring_half_spacing_m".into(),
                reason: "springs or rails lie outside the slab width".into(),
            });
        }
        let ls = self.cell_length();
        let nr = integer_ratio(ls, rail.fastener_spacing_m).ok_or_else(|| TrackError::SlabLayout {
            key: "slab.length_m".into(),
            reason: format!(
                "cell length L_s = length + gap = {ls} m is not an integer multiple of the fastener \
                 spacing {} m",
                rail.fastener_spacing_m
            ),
        })?;
        let ns =
            integer_ratio(ls, self.spring_spacing_m).ok_or_else(|| TrackError::SlabLayout {
                key: "slab.length_m".into(),
                reason: format!(
                "cell length L_s = length + gap = {ls} m is not an integer multiple of the spring \
                 spacing {} m",
                self.spring_spacing_m
            ),
            })?;
        let last_f = self.first_fastener_offset_m + (nr as f64 - 1.0) * rail.fastener_spacing_m;
        let last_s = self.first_spring_offset_m + (ns as f64 - 1.0) * self.spring_spacing_m;
        if self.first_fastener_offset_m < 0.0 || last_f > self.length_m + 1e-9 {
            return Err(TrackError::SlabLayout {
                key: "slab.first_fastener_offset_m".into(),
                reason: format!(
                    "fasteners span {}–{last_f} m, outside the slab 0–{} m",
                    self.first_fastener_offset_m, self.length_m
                ),
            });
        }
        if self.first_spring_offset_m < 0.0 || last_s > self.length_m + 1e-9 {
            return Err(TrackError::SlabLayout {
                key: "slab.first_spring_offset_m".into(),
                reason: format!(
                    "springs span {}–{last_s} m, outside the slab 0–{} m",
                    self.first_spring_offset_m, self.length_m
                ),
            });
        }
        Ok((nr, ns))
    }
}

fn integer_ratio(a: f64, b: f64) -> Option<usize> {
    let r = a / b;
    let n = r.round();
    if n >= 1.0 && (r - n).abs() < 1e-6 {
        Some(n as usize)
    } else {
        None
    }
}

impl TrackParams {
    /// Ordinary track on a rigid base (the direct check of the stiff-spring limit).
    pub fn rigid_base(track: &Track) -> Self {
        TrackParams { rail: RailParams::from_site(track), support: Support::RigidBase }
    }

    /// A floating-slab variant (CFST, SFST) from the configuration.
    pub fn floating_slab(track: &Track, fst: &FstVariant) -> Self {
        TrackParams {
            rail: RailParams::from_site(track),
            support: Support::FloatingSlab(SlabParams::from_site(fst)),
        }
    }

    /// Ordinary track as the paper models it: the slab geometry of `fst` with springs of
    /// `track.ordinary_track_spring_stiffness_n_m` (10⁶ MN/m, ≥ 10⁴ × the fastener stiffness).
    pub fn ordinary(track: &Track, fst: &FstVariant) -> Self {
        let mut p = Self::floating_slab(track, fst);
        if let Support::FloatingSlab(s) = &mut p.support {
            s.spring_stiffness_n_m = track.ordinary_track_spring_stiffness_n_m;
        }
        p
    }
}
