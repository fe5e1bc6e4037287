//! Isotropic elastic material description shared by the tunnel, the track bed and the piles,
//! and the (E, ν, ρ) ↔ (Vs, Vp) consistency checks also used for soil layers.
//!
//! (E, ν, ρ) are primary; wave speeds or a shear modulus given "as printed" are only checked
//! against them, with a 2 % tolerance, and reported as warnings (ground-and-piles §2.2, §4.2).
//! A material may instead be given as (Vs, Vp, ρ) alone: (E, ν) then follow from the speeds
//! when it is read ([`e_nu_from_velocities`]), so every consumer sees (E, ν, ρ); giving
//! neither pair completely is a validation problem naming both.

use super::problem::Checker;
pub use crate::model::site::material::{constrained_modulus, e_nu_from_velocities, shear_modulus};
use crate::model::site::Material;
use serde::Deserialize;

/// Relative tolerance for given-vs-implied wave speeds and moduli (ground-and-piles §2.2).
pub const CONSISTENCY_TOLERANCE: f64 = 0.02;

/// A material as written: either pair of constants may be missing.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMaterial {
    youngs_modulus_pa: Option<f64>,
    poisson_ratio: Option<f64>,
    density_kg_m3: f64,
    #[serde(default)]
    shear_wave_velocity_m_s: Option<f64>,
    #[serde(default)]
    p_wave_velocity_m_s: Option<f64>,
}

impl From<RawMaterial> for Material {
    fn from(r: RawMaterial) -> Material {
        let (e, nu) = primaries(
            r.youngs_modulus_pa,
            r.poisson_ratio,
            r.density_kg_m3,
            r.shear_wave_velocity_m_s,
            r.p_wave_velocity_m_s,
        );
        Material {
            youngs_modulus_pa: e,
            poisson_ratio: nu,
            density_kg_m3: r.density_kg_m3,
            shear_wave_velocity_m_s: r.shear_wave_velocity_m_s,
            p_wave_velocity_m_s: r.p_wave_velocity_m_s,
        }
    }
}

/// (E, ν) as given, or from (Vs, Vp, ρ) when neither E nor ν is given; a missing one is NaN
/// (reported by [`check_elastic`]).
pub(crate) fn primaries(
    e: Option<f64>,
    nu: Option<f64>,
    rho: f64,
    vs: Option<f64>,
    vp: Option<f64>,
) -> (f64, f64) {
    match (e, nu, vs, vp) {
        (None, None, Some(vs), Some(vp)) => e_nu_from_velocities(vs, vp, rho),
        _ => (e.unwrap_or(f64::NAN), nu.unwrap_or(f64::NAN)),
    }
}

/// Validates a material alone: (problems, warnings), each naming `path`'s keys and the
/// disagreeing numbers (for unit-cell files outside a site).
pub fn validate_material(m: &Material, path: &str) -> (Vec<super::Problem>, Vec<super::Problem>) {
    let mut ck = Checker::default();
    check_material(m, path, &mut ck);
    (ck.problems, ck.warnings)
}

pub(crate) fn check_material(m: &Material, path: &str, ck: &mut Checker) {
    check_elastic(
        path,
        ElasticInput {
            e: m.youngs_modulus_pa,
            nu: m.poisson_ratio,
            rho: m.density_kg_m3,
            vs: m.shear_wave_velocity_m_s,
            vp: m.p_wave_velocity_m_s,
            g: None,
        },
        ck,
    );
}

pub(crate) struct ElasticInput {
    pub e: f64,
    pub nu: f64,
    pub rho: f64,
    pub vs: Option<f64>,
    pub vp: Option<f64>,
    pub g: Option<f64>,
}

pub(crate) fn check_elastic(path: &str, m: ElasticInput, ck: &mut Checker) {
    let n0 = ck.problems.len();
    if m.e.is_nan() || m.nu.is_nan() {
        ck.err(
            path,
            "give youngs_modulus_pa and poisson_ratio, or shear_wave_velocity_m_s and \
             p_wave_velocity_m_s (with density_kg_m3)",
        );
        return;
    }
    ck.positive(&format!("{path}.youngs_modulus_pa"), m.e);
    ck.open_range(&format!("{path}.poisson_ratio"), m.nu, 0.0, 0.5);
    ck.positive(&format!("{path}.density_kg_m3"), m.rho);
    for (key, v) in [
        ("shear_wave_velocity_m_s", m.vs),
        ("p_wave_velocity_m_s", m.vp),
        ("shear_modulus_pa", m.g),
    ] {
        if let Some(v) = v {
            ck.positive(&format!("{path}.{key}"), v);
        }
    }
    if ck.problems.len() > n0 {
        return; // consistency is meaningless on invalid primaries
    }
    let g = shear_modulus(m.e, m.nu);
    let what = "(E, ν, ρ)";
    if let Some(vs) = m.vs {
        let k = format!("{path}.shear_wave_velocity_m_s");
        ck.consistent(&k, vs, (g / m.rho).sqrt(), CONSISTENCY_TOLERANCE, what);
    }
    if let Some(vp) = m.vp {
        let k = format!("{path}.p_wave_velocity_m_s");
        let implied = (constrained_modulus(m.e, m.nu) / m.rho).sqrt();
        ck.consistent(&k, vp, implied, CONSISTENCY_TOLERANCE, what);
    }
    if let Some(gg) = m.g {
        ck.consistent(&format!("{path}.shear_modulus_pa"), gg, g, CONSISTENCY_TOLERANCE, "(E, ν)");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wave_speeds_and_consistency() {
        // Table 1 layer 3: (E, ν, ρ) imply Vs = 345.0 m/s (ground-and-piles §2.2).
        let m = Material {
            youngs_modulus_pa: 680e6,
            poisson_ratio: 0.36,
            density_kg_m3: 2100.0,
            shear_wave_velocity_m_s: Some(360.0),
            p_wave_velocity_m_s: None,
        };
        assert!((m.vs_m_s() - 345.03).abs() < 0.01);
        let mut ck = Checker::default();
        check_material(&m, "x", &mut ck);
        assert!(ck.problems.is_empty());
        assert_eq!(ck.warnings.len(), 1);
        assert_eq!(ck.warnings[0].path, "x.shear_wave_velocity_m_s");
        // Rubber, reading A: Vs = 8.88 m/s, Vp = 33.83 m/s.
        let r = Material {
            youngs_modulus_pa: 0.3e6,
            poisson_ratio: 0.463,
            density_kg_m3: 1300.0,
            shear_wave_velocity_m_s: None,
            p_wave_velocity_m_s: None,
        };
        assert!((r.vs_m_s() - 8.88).abs() < 0.01 && (r.vp_m_s() - 33.83).abs() < 0.01);
        // (Vs, Vp, ρ) alone: the paper's rubber under its printed speeds, ν = 0.4992.
        let v: Material = toml::from_str::<RawMaterial>(
            "density_kg_m3 = 1300.0\nshear_wave_velocity_m_s = 39.0\np_wave_velocity_m_s = 969.0",
        )
        .unwrap()
        .into();
        assert!((v.poisson_ratio - 0.49919).abs() < 1e-5, "{}", v.poisson_ratio);
        assert!((v.vs_m_s() - 39.0).abs() < 1e-9 && (v.vp_m_s() - 969.0).abs() < 1e-9);
        assert!(validate_material(&v, "v").0.is_empty() && validate_material(&v, "v").1.is_empty());
        let half: Material =
            toml::from_str::<RawMaterial>("density_kg_m3 = 1300.0\npoisson_ratio = 0.3")
                .unwrap()
                .into();
        let (problems, _) = validate_material(&half, "h");
        assert_eq!(problems.len(), 1);
        assert!(problems[0].to_string().contains("or shear_wave_velocity_m_s"), "{}", problems[0]);
        let bad = Material { poisson_ratio: 0.5, ..r };
        let mut ck = Checker::default();
        check_material(&bad, "y", &mut ck);
        assert_eq!(ck.problems.len(), 1);
        assert_eq!(ck.problems[0].to_string(), "y.poisson_ratio: 0.5 is outside (0, 0.5)");
    }
}
