//! The unit cell of a pile lattice, as the band-structure solver sees it: the lattice period, the
//! matrix (soil) and the concentric rings of a pile (core, sleeve, pipe wall, void) from the
//! centre out, each with linear-elastic constants in the form the element matrices need
//! (shear modulus μ, Lamé λ, density ρ). Validation of the geometry lives here too.

use super::BandgapError;

/// Linear-elastic isotropic constants of one region, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    /// Shear modulus μ = G, Pa.
    pub mu_pa: f64,
    /// Lamé's first parameter λ, Pa (plane strain: λ + 2μ is the P-wave modulus).
    pub lambda_pa: f64,
    /// Density ρ, kg/m³.
    pub rho_kg_m3: f64,
}

impl Elastic {
    /// From Young's modulus E (Pa), Poisson's ratio ν ∈ (−1, 0.5) and ρ.
    pub fn from_e_nu(e: f64, nu: f64, rho: f64) -> Elastic {
        let mu = e / (2.0 * (1.0 + nu));
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        Elastic { mu_pa: mu, lambda_pa: lambda, rho_kg_m3: rho }
    }
    /// From shear and P-wave speeds (m/s) and ρ: μ = ρVs², λ = ρVp² − 2μ.
    pub fn from_velocities(vs: f64, vp: f64, rho: f64) -> Elastic {
        let mu = rho * vs * vs;
        Elastic { mu_pa: mu, lambda_pa: rho * vp * vp - 2.0 * mu, rho_kg_m3: rho }
    }
    /// Shear-wave speed, m/s.
    pub fn vs(&self) -> f64 {
        (self.mu_pa / self.rho_kg_m3).sqrt()
    }
    /// P-wave speed, m/s.
    pub fn vp(&self) -> f64 {
        ((self.lambda_pa + 2.0 * self.mu_pa) / self.rho_kg_m3).sqrt()
    }
    fn check(&self, what: &str) -> Result<(), BandgapError> {
        let ok = |v: f64| v.is_finite() && v > 0.0;
        if !ok(self.mu_pa) || !ok(self.rho_kg_m3) || !self.lambda_pa.is_finite() {
            return Err(BandgapError::Invalid {
                key: what.to_string(),
                reason: format!(
                    "μ = {} Pa, ρ = {} kg/m³ must be positive and finite",
                    self.mu_pa, self.rho_kg_m3
                ),
            });
        }
        // Positive-definite strain energy in 2D plane strain needs λ + μ > 0 (ν < 0.5).
        if self.lambda_pa + self.mu_pa <= 0.0 {
            return Err(BandgapError::Invalid {
                key: what.to_string(),
                reason: format!("λ = {} Pa gives a non-positive bulk modulus", self.lambda_pa),
            });
        }
        Ok(())
    }
}

/// What fills a ring of the pile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fill {
    Solid(Elastic),
    /// Nothing: a traction-free hole (the inside of a hollow pipe pile).
    Void,
}

/// One ring of the pile, from the previous radius (0 for the first) to `outer_radius_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ring {
    pub outer_radius_m: f64,
    pub fill: Fill,
    /// Name for reports (`core`, `sleeve`, `wall`, `void`).
    pub name: &'static str,
}

/// The Bravais lattice of the pile pattern (one pile per primitive cell).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Lattice {
    /// a₁ = (a, 0), a₂ = (0, a); the cell is the square [−a/2, a/2]².
    #[default]
    Square,
    /// a₁ = (a, 0), a₂ = (a/2, a√3/2); the cell is the hexagonal Wigner–Seitz cell (inradius
    /// a/2, vertices at 30° + 60°·n) and the zone path Γ–M–K–Γ.
    Triangular,
}

impl Lattice {
    pub fn name(self) -> &'static str {
        match self {
            Lattice::Square => "square",
            Lattice::Triangular => "triangular",
        }
    }
    /// The primitive vectors a₁, a₂ for lattice constant `a`, m.
    pub fn vectors(self, a: f64) -> [[f64; 2]; 2] {
        match self {
            Lattice::Square => [[a, 0.0], [0.0, a]],
            Lattice::Triangular => [[a, 0.0], [0.5 * a, 0.5 * 3f64.sqrt() * a]],
        }
    }
    /// Area of the primitive cell, m².
    pub fn cell_area(self, a: f64) -> f64 {
        let [p, q] = self.vectors(a);
        (p[0] * q[1] - p[1] * q[0]).abs()
    }
}

/// A unit cell of lattice constant `a` with one pile at its centre.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitCell {
    /// Lattice constant a (nearest-neighbour pile spacing), m.
    pub lattice_constant_m: f64,
    /// Square (default) or triangular.
    pub lattice: Lattice,
    /// Rings from the centre outwards (strictly increasing radii, the last < a/2).
    pub rings: Vec<Ring>,
    /// The matrix (soil) between the pile and the cell boundary.
    pub matrix: Elastic,
}

impl UnitCell {
    /// A coated cylinder: core radius r1, sleeve to r2 (the local-resonance pile).
    pub fn coated(a: f64, r1: f64, r2: f64, core: Elastic, sleeve: Elastic, soil: Elastic) -> Self {
        UnitCell {
            lattice_constant_m: a,
            lattice: Lattice::Square,
            rings: vec![
                Ring { outer_radius_m: r1, fill: Fill::Solid(core), name: "core" },
                Ring { outer_radius_m: r2, fill: Fill::Solid(sleeve), name: "sleeve" },
            ],
            matrix: soil,
        }
    }
    /// A hollow pipe pile: `fill` inside r_i (Void or a soft fill), wall to r_o.
    pub fn pipe(a: f64, ri: f64, ro: f64, inner: Fill, wall: Elastic, soil: Elastic) -> Self {
        UnitCell {
            lattice_constant_m: a,
            lattice: Lattice::Square,
            rings: vec![
                Ring { outer_radius_m: ri, fill: inner, name: "void" },
                Ring { outer_radius_m: ro, fill: Fill::Solid(wall), name: "wall" },
            ],
            matrix: soil,
        }
    }
    /// A homogeneous cell (the empty-lattice check): one "ring" of the matrix material.
    pub fn homogeneous(a: f64, m: Elastic) -> Self {
        UnitCell {
            lattice_constant_m: a,
            lattice: Lattice::Square,
            rings: vec![Ring { outer_radius_m: 0.3 * a, fill: Fill::Solid(m), name: "matrix" }],
            matrix: m,
        }
    }

    /// The same cell on another lattice.
    pub fn with_lattice(mut self, lattice: Lattice) -> UnitCell {
        self.lattice = lattice;
        self
    }

    /// Matrix area per cell, m² (the cell area minus the pile's).
    pub fn matrix_area_m2(&self) -> f64 {
        let r = self.rings.last().map_or(0.0, |r| r.outer_radius_m);
        self.lattice.cell_area(self.lattice_constant_m) - std::f64::consts::PI * r * r
    }

    /// Checks radii and materials; errors name the ring.
    pub fn validate(&self) -> Result<(), BandgapError> {
        let a = self.lattice_constant_m;
        if !(a.is_finite() && a > 0.0) {
            return Err(BandgapError::Invalid {
                key: "lattice_constant_m".into(),
                reason: format!("{a} must be positive"),
            });
        }
        if self.rings.is_empty() {
            return Err(BandgapError::Invalid {
                key: "rings".into(),
                reason: "a cell needs at least one ring".into(),
            });
        }
        let mut prev = 0.0;
        for (i, r) in self.rings.iter().enumerate() {
            let key = format!("rings[{i}] ({})", r.name);
            if !(r.outer_radius_m.is_finite() && r.outer_radius_m > prev) {
                return Err(BandgapError::Invalid {
                    key,
                    reason: format!(
                        "outer radius {} m must exceed the previous radius {prev} m",
                        r.outer_radius_m
                    ),
                });
            }
            if let Fill::Solid(m) = r.fill {
                m.check(&key)?;
            } else if i != 0 {
                return Err(BandgapError::Invalid {
                    key,
                    reason: "only the innermost ring may be void".into(),
                });
            }
            prev = r.outer_radius_m;
        }
        // Leave room for at least one element ring between the pile and the cell boundary.
        if prev >= 0.49 * a {
            return Err(BandgapError::Invalid {
                key: "rings".into(),
                reason: format!(
                    "outer pile radius {prev} m leaves no matrix to the cell boundary a/2 = {} m",
                    a / 2.0
                ),
            });
        }
        self.matrix.check("matrix")
    }
}
