//! The (ω, k_y) grid rules of the transfer table, from the physics of the site.
//!
//! **k_max(ω).** The supports sit on the invert fill inside the source layer (layer 2 at the
//! default site, c_s = 290 m/s). Between them and the receivers every wave must cross the
//! source layer up to its top (d = support depth − top of the source layer, 16.7 m at the
//! default site). A component with k_y > k_s = ω/c_s of that layer is evanescent there for
//! every lateral wavenumber k_x: its vertical wavenumber is imaginary with
//! |k_z| ≥ √(k_y² − k_s²), so it arrives attenuated by at least exp(−√(k_y² − k_s²)·d). With a
//! target attenuation A (dB, default 40) the tail above
//! **k_max = √(k_s² + κ²), κ = (A/8.686)/d** is negligible. At the default site κ = 0.276 rad/m:
//! k_max = 0.277 rad/m at 1 Hz (the quasi-static tail) and 2.19 rad/m at 100 Hz. The brief's cap
//! 1.2·ω/c_R of layer 1 (0.062 rad/m at 1 Hz) would cut the quasi-static tail, which still has
//! e^{−1} at 0.06 rad/m, so it is optional ([`GridRules::rayleigh_cap`], off by default); above
//! ≈ 5 Hz it is larger than k_max and would not bind anyway. The mesh resolves k_y up to about
//! 1.2·ω/c_s of each medium at its f_max (the `model::ground` validation), so √(k_s² + κ²) is
//! resolved.
//!
//! **Δk_y(ω).** Sampling G at Δk makes the Δy synthesis periodic in Δy with period L = 2π/Δk
//! (the piecewise-linear interpolant adds a sinc² weight but keeps the images). The supports
//! lie within ±W of the receiver (W = the passage window half-length, 50 m), so the nearest
//! image of a support is L − W away. Take L − W ≥ R_a, the distance at which a surface wave's
//! amplitude, √(r0/R)·exp(−ζ·k_s·R) (cylindrical spreading, material decay with the source
//! layer's ζ and c_s; r0 the shortest support–receiver distance), is down by the alias target
//! (default 30 dB) against the nearest support's: **Δk = 2π/(W + R_a)**, R_a capped at
//! `max_alias_distance_m`. At the default site: R_a ≈ 50 m at 100 Hz (Δk ≈ 0.063 rad/m) and
//! ≈ 2 km at 1 Hz, where the mesh is tiny.
//!
//! **Adaptive refinement.** The builder starts at 2Δk, always adds the midpoints (reaching Δk),
//! and bisects further an interval whose midpoint differs from the linear interpolation of its
//! ends by more than `refine_tol` × the series' maximum |G| (any load, receiver, component
//! z or x), up to `refine_levels` extra levels: the branch points and Rayleigh poles near
//! k_y ≈ ω/c get the dense samples.

use super::table::LoadPoint;
use super::ChainError;
use crate::model::ground::Section;

/// Grid rules (see the module docs for their derivation).
#[derive(Debug, Clone, PartialEq)]
pub struct GridRules {
    /// Evanescent attenuation defining k_max, dB.
    pub evanescent_db: f64,
    /// Alias suppression defining Δk, dB.
    pub alias_db: f64,
    /// Half-length of the support window the synthesis must serve, m.
    pub window_half_length_m: f64,
    /// Upper bound of the alias distance R_a, m.
    pub max_alias_distance_m: f64,
    /// Multiplier on Δk (convergence studies: 0.5 halves the step).
    pub dk_factor: f64,
    /// Multiplier on k_max (convergence studies).
    pub kmax_factor: f64,
    /// Optional cap k_max ≤ this × ω/c_R of the top layer.
    pub rayleigh_cap: Option<f64>,
    /// Refinement tolerance, relative to the series' max |G|.
    pub refine_tol: f64,
    /// Extra bisection levels below Δk.
    pub refine_levels: usize,
    /// Fraction of [0, k_max] over which a cosine taper brings G to zero at k_max.
    pub taper_fraction: f64,
}

impl Default for GridRules {
    fn default() -> Self {
        GridRules {
            evanescent_db: 40.0,
            alias_db: 30.0,
            window_half_length_m: 50.0,
            max_alias_distance_m: 3000.0,
            dk_factor: 1.0,
            kmax_factor: 1.0,
            rayleigh_cap: None,
            refine_tol: 0.05,
            refine_levels: 1,
            taper_fraction: 0.2,
        }
    }
}

/// The k_y grid of one frequency: k_max and the base step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KyGrid {
    /// Highest k_y, rad/m.
    pub k_max: f64,
    /// Base step Δk, rad/m.
    pub dk: f64,
    /// Intervals of the coarse start grid (step ≈ 2Δk), ≥ 2.
    pub n_coarse: usize,
}

/// Physical inputs of the rules from a section and its load/receiver points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteScales {
    /// Shear speed and damping ratio of the source layer.
    pub cs_source_m_s: f64,
    pub zeta_source: f64,
    /// Source-layer thickness the waves cross, m.
    pub crossing_m: f64,
    /// Shortest load–receiver distance, m.
    pub r0_m: f64,
    /// Rayleigh speed of the top layer (≈ 0.93 c_s for ν 0.3–0.45), m/s.
    pub cr_top_m_s: f64,
}

impl SiteScales {
    /// From the section (layers), the load points and the surface receivers.
    pub fn new(
        section: &Section,
        loads: &[LoadPoint],
        receivers_x_m: &[f64],
    ) -> Result<SiteScales, ChainError> {
        let z_load = loads.iter().map(|l| l.z_m).fold(f64::INFINITY, f64::min);
        if !z_load.is_finite() || section.layers.is_empty() {
            return Err(ChainError::BadSpec {
                field: "load points",
                value: format!("{}", loads.len()),
                expected: "at least one load in a layered section".into(),
            });
        }
        let li = section.layer_at(z_load);
        let top = if li == 0 { 0.0 } else { section.interfaces_m()[li - 1] };
        let m = section.layers[li].medium;
        let mut r0 = f64::INFINITY;
        for l in loads {
            for x in receivers_x_m {
                r0 = r0.min(((x - l.x_m).powi(2) + l.z_m.powi(2)).sqrt());
            }
        }
        let top_layer = section.layers[0].medium;
        let nu = top_layer.poisson_ratio;
        // Viktorov's approximation of the Rayleigh speed.
        let cr = top_layer.cs_m_s() * (0.862 + 1.14 * nu) / (1.0 + nu);
        Ok(SiteScales {
            cs_source_m_s: m.cs_m_s(),
            zeta_source: m.damping_ratio.max(1e-4),
            crossing_m: (z_load - top).max(1.0),
            r0_m: r0.max(1.0),
            cr_top_m_s: cr,
        })
    }
}

impl GridRules {
    /// Checks the values.
    pub fn validate(&self) -> Result<(), ChainError> {
        let pos = [
            ("rules.evanescent_db", self.evanescent_db),
            ("rules.alias_db", self.alias_db),
            ("rules.window_half_length_m", self.window_half_length_m),
            ("rules.max_alias_distance_m", self.max_alias_distance_m),
            ("rules.dk_factor", self.dk_factor),
            ("rules.kmax_factor", self.kmax_factor),
            ("rules.refine_tol", self.refine_tol),
        ];
        for (field, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(ChainError::BadSpec {
                    field,
                    value: v.to_string(),
                    expected: "finite and > 0".into(),
                });
            }
        }
        if !(0.0..0.9).contains(&self.taper_fraction) {
            return Err(ChainError::BadSpec {
                field: "rules.taper_fraction",
                value: self.taper_fraction.to_string(),
                expected: "in [0, 0.9)".into(),
            });
        }
        Ok(())
    }

    /// k_max(ω), rad/m.
    pub fn k_max(&self, s: &SiteScales, omega: f64) -> f64 {
        let ks = omega / s.cs_source_m_s;
        let kappa = self.evanescent_db / (20.0 * std::f64::consts::LOG10_E) / s.crossing_m;
        let mut k = (ks * ks + kappa * kappa).sqrt() * self.kmax_factor;
        if let Some(c) = self.rayleigh_cap {
            k = k.min(c * omega / s.cr_top_m_s);
        }
        k
    }

    /// The alias distance R_a(ω), m: √(r0/R)·exp(−ζ k_s (R − r0)) = 10^{−A/20}, bisection.
    pub fn alias_distance_m(&self, s: &SiteScales, omega: f64) -> f64 {
        let target = (-self.alias_db / 20.0 * std::f64::consts::LN_10).exp();
        let decay = s.zeta_source * omega / s.cs_source_m_s;
        let ratio = |r: f64| (s.r0_m / r).sqrt() * (-decay * (r - s.r0_m)).exp();
        let (mut lo, mut hi) = (s.r0_m, self.max_alias_distance_m.max(s.r0_m));
        if ratio(hi) > target {
            return hi;
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if ratio(mid) > target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    /// The grid at ω.
    pub fn ky_grid(&self, s: &SiteScales, omega: f64) -> KyGrid {
        let k_max = self.k_max(s, omega);
        let dk = 2.0 * std::f64::consts::PI
            / (self.window_half_length_m + self.alias_distance_m(s, omega))
            * self.dk_factor;
        let n_coarse = ((k_max / (2.0 * dk)).ceil() as usize).max(2);
        KyGrid { k_max, dk, n_coarse }
    }
}

/// Solve frequencies of a band: geometric midpoints of `n` equal (log) sub-bands, Hz.
pub fn band_solve_freqs_hz(lower_hz: f64, upper_hz: f64, n: usize) -> Vec<f64> {
    let r = upper_hz / lower_hz;
    (0..n).map(|i| lower_hz * r.powf((i as f64 + 0.5) / n as f64)).collect()
}
