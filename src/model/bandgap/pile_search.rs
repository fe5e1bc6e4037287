//! Design search for local-resonance row piles (`metrovib design piles`): over a grid of lattice
//! constant a, pile (sleeve outer) diameter 2·r2, sleeve thickness r2 − r1 and a small
//! catalogue of sleeve materials, within constraints (diameter and spacing ranges, a minimum
//! manufacturable sleeve thickness, soil clearance r2 < a/2 − c). The lumped local-resonance
//! estimate (`lumped`) scores every point and prunes; the finite-element cell solve
//! (out-of-plane, coarse path) confirms the best ones. Ranking: coverage of the target band
//! by the FE gap (to 1 %), then a cost proxy. Each candidate carries the paper's pile-length
//! rule. Pure: no IO, deterministic order.
//!
//! Cost proxy, per metre of barrier (along the rows): rows/a piles per metre, each of the
//! required length L, concrete π·r1²·L and sleeve π(r2² − r1²)·L, in concrete-equivalent m³
//! with the sleeve weighted by its catalogue factor (an assumption, below).
//!
//! Defaults: the target is the FST natural frequency from the track model
//! (`TrackModel::natural_frequency_hz`, the number `predict track` prints: SFST ≈ 7.57 Hz, CFST
//! ≈ 9.85 Hz) ± 10 %. The sleeve materials are the site's sleeve plus a small catalogue (soft
//! rubber E = 1 MPa and 0.6 MPa, ν = 0.47; the paper's rubber under its (Vs, Vp) reading); the
//! minimum sleeve thickness (0.05 m) is the manufacturable minimum. The lumped estimate (f0 with
//! ⅓ sleeve mass, upper edge with the sleeve in the matrix) scores every point; the best
//! `--fe-candidates` by (lumped coverage to 1 %, cost) are solved by FE (out-of-plane, 10 path
//! points, 4 bands, a coarse mesh of 8 elements around and 0.2 m radially: on the paper's cell
//! 7.310–9.007 Hz against 7.307–9.006 Hz on the default mesh). Candidates are those whose FE gap
//! covers at least `--min-coverage` of the target.
//!
//! Cost proxy (an assumption): concrete-equivalent m³ per metre of barrier,
//! rows/a × L × (π·r1² + 8·π(r2² − r1²)), the sleeve costing 8× concrete per m³ (catalogue
//! `relative_cost`). Pile length L per candidate: the larger of 1.6·λ_sv of soil layer 1 at the
//! FE gap centre and the tunnel invert depth, both printed with the one that governs. An
//! unreachable target is an error naming the target, the coverage threshold and the best point.
//!
//! Results for 7–9 Hz on the default site (2268 grid points, 648 outside the constraints, 40 FE
//! solves): the paper's cell (a 1.50, D 1.00, r1 0.40 m, site sleeve) is 8th, FE gap
//! 7.31–9.01 Hz, 84.6 % coverage, L = 25.5 m (1.6·λ_sv governs over the 21.0 m invert); full
//! coverage needs e.g. a 1.75 m, D 1.30 m, r1 0.575 m (7.00–9.49 Hz) or a 1.50, D 1.10,
//! r1 0.45 m (6.88–9.02 Hz). The default target (SFST f0 = 7.57 Hz ± 10 % = 6.81–8.32 Hz) ranks
//! a 2.00 m, D 1.40 m, r1 0.625 m site-sleeve cell first (6.70–8.74 Hz). Time (release,
//! `time metrovib design piles --target-hz 7-9`, the 2-core VM, load ≈ 5.9): 4.6 s wall (2.8 s
//! user); the default-target run (track model included) 4.8 s; with the default mesh for the FE
//! step it would be 14 s.
//!
//! Tests (`tests/it/model_piles_design.rs`): the paper's cell is among the candidates for 7–9 Hz with
//! its gap, every candidate respects the constraints and the ranking order, the length rule
//! reproduces 26.0 m (and the invert governing at 12 Hz), an unreachable 1–2 Hz target is an error
//! with the message, and the default target from the SFST track model centres on ≈ 7.57 Hz.

use super::cell::{Elastic, UnitCell};
use super::lumped::lumped_gap;
use super::path::Gap;
use super::solve::Polarisation;
use super::{band_structure, BandOptions, BandgapError, MeshOptions};
use rayon::prelude::*;
use std::f64::consts::PI;

/// A sleeve material of the catalogue.
#[derive(Debug, Clone, PartialEq)]
pub struct SleeveMaterial {
    pub name: String,
    pub elastic: Elastic,
    /// Cost of one m³ relative to one m³ of concrete.
    pub relative_cost: f64,
}

/// The searched space and its constraints.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignSpace {
    /// Lattice constants a, m.
    pub lattice_constants_m: Vec<f64>,
    /// Pile (sleeve outer) diameters 2·r2, m.
    pub pile_diameters_m: Vec<f64>,
    /// Sleeve thicknesses r2 − r1, m.
    pub sleeve_thicknesses_m: Vec<f64>,
    pub sleeves: Vec<SleeveMaterial>,
    /// Manufacturable minimum sleeve thickness, m.
    pub min_sleeve_thickness_m: f64,
    /// Minimum soil between neighbouring piles on each side: r2 ≤ a/2 − clearance, m.
    pub clearance_m: f64,
    /// Rows of the barrier (for the cost proxy).
    pub rows: usize,
}

/// The pile-length rule (paper §4.2): longer than 1.6·λ_sv of soil layer 1 at the gap centre,
/// and reaching below the tunnel invert.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PileLength {
    pub gap_centre_hz: f64,
    /// 1.6·Vs₁/f_c, m.
    pub one_point_six_lambda_m: f64,
    /// Depth of the tunnel invert, m.
    pub tunnel_invert_depth_m: f64,
    /// The larger of the two, m.
    pub required_m: f64,
    /// `1.6·λ_sv` or `tunnel invert`: which of the two is the larger.
    pub governs: &'static str,
}

/// The rule for layer-1 shear speed `vs1` (m/s), gap centre `f_c` (Hz) and invert depth (m).
pub fn pile_length(vs1: f64, f_c: f64, invert_depth_m: f64) -> PileLength {
    let rule = 1.6 * vs1 / f_c;
    let (required, governs) = if rule >= invert_depth_m {
        (rule, "1.6·λ_sv")
    } else {
        (invert_depth_m, "tunnel invert")
    };
    PileLength {
        gap_centre_hz: f_c,
        one_point_six_lambda_m: rule,
        tunnel_invert_depth_m: invert_depth_m,
        required_m: required,
        governs,
    }
}

/// How the search runs.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOptions {
    /// Target band [lower, upper], Hz.
    pub target_hz: (f64, f64),
    /// FE-confirmed candidates (the best by the lumped score).
    pub fe_candidates: usize,
    /// Minimum FE coverage of the target band for a candidate to count.
    pub min_coverage: f64,
    /// The confirming band solve (out-of-plane only).
    pub band: BandOptions,
    /// Soil layer 1 shear speed (m/s) and tunnel invert depth (m) for the length rule.
    pub layer1_vs_m_s: f64,
    pub tunnel_invert_depth_m: f64,
}

impl DesignOptions {
    /// Coarse defaults: 10 path points, no scan, 4 bands, a coarse mesh (8 elements around,
    /// 0.2 m radially: the paper cell's gap edges within 0.05 % of the default mesh's, at
    /// about a tenth of the cost).
    pub fn new(target_hz: (f64, f64), layer1_vs_m_s: f64, tunnel_invert_depth_m: f64) -> Self {
        DesignOptions {
            target_hz,
            fe_candidates: 24,
            min_coverage: 0.8,
            band: BandOptions {
                mesh: MeshOptions { n_theta: 8, radial_size_m: 0.2 },
                n_path: 10,
                n_scan: 0,
                n_bands: 4,
                gap_tolerance: 1e-4,
            },
            layer1_vs_m_s,
            tunnel_invert_depth_m,
        }
    }
}

/// One design point.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    pub lattice_constant_m: f64,
    pub core_radius_m: f64,
    pub sleeve_outer_radius_m: f64,
    pub sleeve: String,
    /// Lumped gap (f0 with ⅓ sleeve mass, mass-in-mass upper edge with the sleeve in the
    /// matrix), Hz.
    pub lumped_hz: (f64, f64),
    pub lumped_coverage: f64,
    /// The FE out-of-plane gap overlapping the target most (None: not confirmed or no gap).
    pub gap: Option<Gap>,
    /// Fraction of the target band inside `gap`.
    pub coverage: f64,
    pub length: PileLength,
    /// Concrete and sleeve volume per metre of barrier, m³/m.
    pub concrete_m3_per_m: f64,
    pub sleeve_m3_per_m: f64,
    /// Concrete-equivalent m³ per metre of barrier.
    pub cost_proxy: f64,
}

/// What the search did.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignResult {
    pub grid_points: usize,
    pub rejected_by_constraints: usize,
    pub fe_solved: usize,
    /// FE-confirmed candidates with coverage ≥ `min_coverage`, ranked.
    pub candidates: Vec<Candidate>,
    /// The best FE-solved point regardless of the coverage threshold (for a "cannot be met"
    /// message), if any was solved.
    pub best_solved: Option<Candidate>,
}

fn coverage(lo: f64, hi: f64, target: (f64, f64)) -> f64 {
    ((hi.min(target.1) - lo.max(target.0)) / (target.1 - target.0)).max(0.0)
}

/// Searches `space` for coated piles with a concrete `core` in `soil`.
pub fn search(
    space: &DesignSpace,
    core: Elastic,
    soil: Elastic,
    opts: &DesignOptions,
) -> Result<DesignResult, BandgapError> {
    let (t_lo, t_hi) = opts.target_hz;
    if !(t_lo > 0.0 && t_hi > t_lo && t_hi.is_finite()) {
        return Err(BandgapError::Invalid {
            key: "target_hz".into(),
            reason: format!("{t_lo}–{t_hi} Hz: need 0 < lower < upper"),
        });
    }
    let mut grid_points = 0;
    let mut rejected = 0;
    let mut pts = Vec::new();
    for &a in &space.lattice_constants_m {
        for &d in &space.pile_diameters_m {
            for &t in &space.sleeve_thicknesses_m {
                for s in &space.sleeves {
                    grid_points += 1;
                    let r2 = d / 2.0;
                    let r1 = r2 - t;
                    if t < space.min_sleeve_thickness_m - 1e-12
                        || r1 <= 0.0
                        || r2 > a / 2.0 - space.clearance_m + 1e-12
                    {
                        rejected += 1;
                        continue;
                    }
                    let lg = lumped_gap(
                        a,
                        r1,
                        r2,
                        s.elastic.mu_pa,
                        core.rho_kg_m3,
                        s.elastic.rho_kg_m3,
                        soil.rho_kg_m3,
                    );
                    let (lo, hi) = (lg.lower_with_sleeve_hz, lg.upper_with_sleeve_hz);
                    let length = pile_length(
                        opts.layer1_vs_m_s,
                        0.5 * (lo + hi),
                        opts.tunnel_invert_depth_m,
                    );
                    let per_m = space.rows as f64 / a * length.required_m;
                    let conc = per_m * PI * r1 * r1;
                    let sleeve = per_m * PI * (r2 * r2 - r1 * r1);
                    pts.push(Candidate {
                        lattice_constant_m: a,
                        core_radius_m: r1,
                        sleeve_outer_radius_m: r2,
                        sleeve: s.name.clone(),
                        lumped_hz: (lo, hi),
                        lumped_coverage: coverage(lo, hi, opts.target_hz),
                        gap: None,
                        coverage: 0.0,
                        length,
                        concrete_m3_per_m: conc,
                        sleeve_m3_per_m: sleeve,
                        cost_proxy: conc + s.relative_cost * sleeve,
                    });
                }
            }
        }
    }
    // Best by the lumped score (coverage to 1 %, then cost); ties keep grid order.
    let rank = |c: &Candidate, cov: f64| ((cov * 100.0).round() as i64, c.cost_proxy);
    pts.sort_by(|p, q| {
        let (a, b) = (rank(p, p.lumped_coverage), rank(q, q.lumped_coverage));
        b.0.cmp(&a.0).then(a.1.total_cmp(&b.1))
    });
    let n_fe = opts.fe_candidates.min(pts.iter().filter(|c| c.lumped_coverage > 0.0).count());
    let sleeves = &space.sleeves;
    let solved: Result<Vec<Candidate>, BandgapError> = pts[..n_fe]
        .par_iter()
        .map(|c| {
            let s = sleeves.iter().find(|s| s.name == c.sleeve).map_or(soil, |s| s.elastic);
            let cell = UnitCell::coated(
                c.lattice_constant_m,
                c.core_radius_m,
                c.sleeve_outer_radius_m,
                core,
                s,
                soil,
            );
            let bs = band_structure(&cell, &[Polarisation::OutOfPlane], &opts.band)?;
            let gaps = bs.out_of_plane.map(|b| b.gaps).unwrap_or_default();
            let best = gaps.iter().copied().max_by(|g, h| {
                coverage(g.lower_hz, g.upper_hz, opts.target_hz).total_cmp(&coverage(
                    h.lower_hz,
                    h.upper_hz,
                    opts.target_hz,
                ))
            });
            let mut out = c.clone();
            if let Some(g) = best {
                out.coverage = coverage(g.lower_hz, g.upper_hz, opts.target_hz);
                out.length = pile_length(
                    opts.layer1_vs_m_s,
                    0.5 * (g.lower_hz + g.upper_hz),
                    opts.tunnel_invert_depth_m,
                );
                let f = out.length.required_m / c.length.required_m;
                out.concrete_m3_per_m *= f;
                out.sleeve_m3_per_m *= f;
                out.cost_proxy *= f;
            }
            out.gap = best;
            Ok(out)
        })
        .collect();
    let mut solved = solved?;
    solved.sort_by(|p, q| {
        let (a, b) = (rank(p, p.coverage), rank(q, q.coverage));
        b.0.cmp(&a.0).then(a.1.total_cmp(&b.1))
    });
    let best_solved = solved.first().cloned();
    let candidates = solved.into_iter().filter(|c| c.coverage >= opts.min_coverage).collect();
    Ok(DesignResult {
        grid_points,
        rejected_by_constraints: rejected,
        fe_solved: n_fe,
        candidates,
        best_solved,
    })
}
