//! PML stretch functions s(ξ) = 1 − i·σ(ξ)/ω, σ(ξ) = σ0·(ξ/L)^m with
//! σ0 = (m + 1)·c·ln(1/R)/(2L), per direction, ξ the distance into the layer (0 outside).

use super::options::{PmlOptions, PmlSpeed};
use super::section::Medium;
use super::section_mesh::DomainBox;
use crate::model::C64;

/// The stretch of one PML medium at one ω.
#[derive(Debug, Clone, Copy)]
pub struct Stretch {
    domain: DomainBox,
    /// σ0 per side (left, right, top, bottom), 1/s.
    sigma0: [f64; 4],
    order: i32,
    omega: f64,
}

impl Stretch {
    /// Stretch for an element of `medium` at angular frequency `omega` (> 0).
    pub fn new(domain: DomainBox, opts: &PmlOptions, medium: &Medium, omega: f64) -> Stretch {
        let c = match opts.speed {
            PmlSpeed::Shear => medium.cs_m_s(),
            PmlSpeed::Pressure => medium.cp_m_s(),
        };
        let m = opts.order as f64;
        let s0 = |l: f64| {
            if l > 0.0 {
                (m + 1.0) * c * (1.0 / opts.reflection).ln() / (2.0 * l)
            } else {
                0.0
            }
        };
        let p = domain.pml_m;
        Stretch {
            domain,
            sigma0: [s0(p[0]), s0(p[1]), s0(p[2]), s0(p[3])],
            order: opts.order,
            omega,
        }
    }

    fn profile(&self, side: usize, xi: f64) -> f64 {
        let l = self.domain.pml_m[side];
        if xi <= 0.0 || l <= 0.0 {
            return 0.0;
        }
        self.sigma0[side] * (xi / l).min(1.0).powi(self.order)
    }

    /// (s_x, s_z) at (x, z).
    pub fn at(&self, p: [f64; 2]) -> (C64, C64) {
        let d = &self.domain;
        let sx = self.profile(0, d.x_min_m - p[0]) + self.profile(1, p[0] - d.x_max_m);
        let sz = self.profile(2, d.z_min_m - p[1]) + self.profile(3, p[1] - d.z_max_m);
        (C64::new(1.0, -sx / self.omega), C64::new(1.0, -sz / self.omega))
    }
}
