//! A correction of the irregularity PSD by wavelength: the calibrated ΔL_R(λ) of calibration
//! (`calibrate::params`), applied to the site spectrum when a passage is simulated with a
//! calibration snapshot (`predict ground --snapshot`). Pure data and one evaluation rule.
//!
//! ΔL(λ) is the level, plus the interpolation of the nodes (linear in ln λ, constant beyond
//! the end nodes), plus slope·max(0, log₂(λ_s/λ)) (the parametric short-wave term), in dB of
//! PSD; the PSD is multiplied by 10^{ΔL/10}.

/// ΔL_R(λ) in dB.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RoughnessCorrection {
    /// (wavelength m, dB), sorted by wavelength.
    pub nodes: Vec<(f64, f64)>,
    /// Uniform level, dB.
    pub level_db: f64,
    /// (switch wavelength λ_s m, slope dB per octave of wavelength below λ_s).
    pub short_wave: Option<(f64, f64)>,
}

impl RoughnessCorrection {
    /// ΔL at wavelength `wavelength_m`, dB.
    pub fn db(&self, wavelength_m: f64) -> f64 {
        let mut d = self.level_db;
        if let (Some(first), Some(last)) = (self.nodes.first(), self.nodes.last()) {
            d += if wavelength_m <= first.0 {
                first.1
            } else if wavelength_m >= last.0 {
                last.1
            } else {
                let j = self.nodes.partition_point(|n| n.0 <= wavelength_m).saturating_sub(1);
                let (a, b) = (self.nodes[j], self.nodes[j + 1]);
                let t = (wavelength_m / a.0).ln() / (b.0 / a.0).ln();
                a.1 + t * (b.1 - a.1)
            };
        }
        if let Some((ls, slope)) = self.short_wave {
            d += slope * (ls / wavelength_m).log2().max(0.0);
        }
        d
    }

    /// The PSD factor at spatial angular frequency `omega_rad_m` (λ = 2π/Ω).
    pub fn factor(&self, omega_rad_m: f64) -> f64 {
        10f64.powf(self.db(2.0 * std::f64::consts::PI / omega_rad_m) / 10.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nodes_interpolate_in_ln_lambda_and_hold_beyond_the_ends() {
        let c = RoughnessCorrection {
            nodes: vec![(0.5, 2.0), (2.0, -2.0)],
            level_db: 1.0,
            short_wave: Some((1.0, 3.0)),
        };
        assert_eq!(c.db(0.1), 1.0 + 2.0 + 3.0 * 10f64.log2());
        assert!((c.db(1.0) - 1.0).abs() < 1e-12, "midpoint in ln λ, no short-wave term");
        assert_eq!(c.db(8.0), -1.0);
        assert!((c.factor(2.0 * std::f64::consts::PI / 8.0) - 10f64.powf(-0.1)).abs() < 1e-12);
        assert_eq!(RoughnessCorrection::default().db(3.0), 0.0);
    }
}
