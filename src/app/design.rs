//! `metrovib design piles`: the design search for local-resonance row piles on a site. The
//! target band defaults to the floating slab's natural frequency from the track model
//! (`TrackModel::natural_frequency_hz`, as `predict track` reports it) with a relative
//! margin; the core concrete and the soil matrix come from the site, the sleeve from the site
//! plus a small catalogue. Prints the ranked candidates with their gaps and the pile-length
//! rule, and writes a `metrovib.design-piles/1` JSON document. App wiring (anyhow).

use crate::config::Site;
use crate::doc::design_piles as doc;
use crate::model::bandgap::from_site::{site_cell_checked, PileKind};
use crate::model::bandgap::pile_search::{
    search, Candidate, DesignOptions, DesignSpace, SleeveMaterial,
};
use crate::model::bandgap::{Elastic, Fill};
use crate::model::passage::{track_model, TrackVariant};
use crate::model::site::piles::MaterialReading;
use anyhow::{bail, Context, Result};
use std::path::PathBuf;

/// Options of one design run.
#[derive(Debug, Clone)]
pub struct DesignRun {
    pub site: PathBuf,
    /// Target band, Hz; None: the FST natural frequency × (1 ∓ margin).
    pub target_hz: Option<(f64, f64)>,
    /// The floating-slab variant whose natural frequency sets the default target.
    pub fst: String,
    pub margin: f64,
    /// Lattice-constant and pile-diameter ranges (min, max, step), m.
    pub spacing_m: (f64, f64, f64),
    pub diameter_m: (f64, f64, f64),
    /// Sleeve thickness range (min = the manufacturable minimum, max, step), m.
    pub sleeve_m: (f64, f64, f64),
    pub clearance_m: f64,
    pub rows: Option<usize>,
    pub reading: Option<MaterialReading>,
    pub top: usize,
    pub min_coverage: f64,
    pub fe_candidates: usize,
}

/// The printed summary and the JSON document.
pub struct DesignOutput {
    pub summary: String,
    pub json: serde_json::Value,
}

fn grid((lo, hi, step): (f64, f64, f64), what: &str) -> Result<Vec<f64>> {
    if !(lo > 0.0 && hi >= lo && step > 0.0 && (hi - lo) / step < 1000.0) {
        bail!("{what} range {lo}–{hi} step {step}: need 0 < min ≤ max, step > 0");
    }
    let n = ((hi - lo) / step + 1e-9).floor() as usize;
    // Rounded to 0.1 mm so that grid values print (and compare) cleanly.
    Ok((0..=n).map(|i| ((lo + step * i as f64) * 1e4).round() / 1e4).collect())
}

/// The sleeve catalogue besides the site's own sleeve. Representative values (assumptions,
/// not from the paper): a soft natural rubber, a stiffer rubber, and the paper's rubber under
/// its (Vs, Vp) reading; relative cost per m³ against concrete.
pub fn catalogue() -> Vec<SleeveMaterial> {
    vec![
        SleeveMaterial {
            name: "soft-rubber-1mpa".into(),
            elastic: Elastic::from_e_nu(1.0e6, 0.47, 1100.0),
            relative_cost: 8.0,
        },
        SleeveMaterial {
            name: "rubber-0.6mpa".into(),
            elastic: Elastic::from_e_nu(0.6e6, 0.47, 1200.0),
            relative_cost: 8.0,
        },
        SleeveMaterial {
            name: "paper-rubber-vs-vp".into(),
            elastic: Elastic::from_velocities(39.0, 969.0, 1300.0),
            relative_cost: 8.0,
        },
    ]
}

fn candidate(c: &Candidate) -> doc::Candidate {
    doc::Candidate {
        lattice_constant_m: c.lattice_constant_m,
        core_radius_m: c.core_radius_m,
        sleeve_outer_radius_m: c.sleeve_outer_radius_m,
        pile_diameter_m: 2.0 * c.sleeve_outer_radius_m,
        sleeve_thickness_m: c.sleeve_outer_radius_m - c.core_radius_m,
        sleeve: c.sleeve.clone(),
        gap_hz: c.gap.map(|g| [g.lower_hz, g.upper_hz]),
        coverage: c.coverage,
        lumped_gap_hz: [c.lumped_hz.0, c.lumped_hz.1],
        pile_length: doc::PileLength {
            gap_centre_hz: c.length.gap_centre_hz,
            one_point_six_lambda_m: c.length.one_point_six_lambda_m,
            tunnel_invert_depth_m: c.length.tunnel_invert_depth_m,
            required_m: c.length.required_m,
            governs: c.length.governs,
        },
        concrete_m3_per_m: c.concrete_m3_per_m,
        sleeve_m3_per_m: c.sleeve_m3_per_m,
        cost_proxy_m3_per_m: c.cost_proxy,
    }
}

fn line(i: usize, c: &Candidate) -> String {
    let gap = c.gap.map_or("      no gap      ".to_string(), |g| {
        format!("{:6.2}–{:6.2} Hz", g.lower_hz, g.upper_hz)
    });
    format!(
        "{i:>3}  a {:4.2} m  D {:4.2} m  r1 {:5.3} m  t {:5.3} m  {:20} {gap}  {:5.1} %  \
         L {:5.1} m (1.6·λ {:5.1} m, invert {:4.1} m: {})  cost {:6.3} m³/m\n",
        c.lattice_constant_m,
        2.0 * c.sleeve_outer_radius_m,
        c.core_radius_m,
        c.sleeve_outer_radius_m - c.core_radius_m,
        c.sleeve,
        100.0 * c.coverage,
        c.length.required_m,
        c.length.one_point_six_lambda_m,
        c.length.tunnel_invert_depth_m,
        c.length.governs,
        c.cost_proxy,
    )
}

/// Runs the search.
pub fn run(r: &DesignRun) -> Result<DesignOutput> {
    let site = Site::load(&r.site)?;
    let m = site.model()?;
    let (target, target_src) = match r.target_hz {
        Some(t) => (t, "given".to_string()),
        None => {
            if !m.fst.iter().any(|v| v.id == r.fst) {
                bail!("--fst {:?}: the site has no model.fst variant with this id", r.fst);
            }
            // TrackVariant carries a &'static str id: leaking one short string per run is
            // the price of not changing the track model's API.
            let id: &'static str = Box::leak(r.fst.clone().into_boxed_str());
            let tm = track_model(m, TrackVariant::Fst(id))?;
            let f0 = tm
                .natural_frequency_hz()?
                .with_context(|| format!("{}: the track model has no natural frequency", r.fst))?;
            (
                (f0 * (1.0 - r.margin), f0 * (1.0 + r.margin)),
                format!("{} natural frequency {f0:.2} Hz ± {:.0} %", r.fst, 100.0 * r.margin),
            )
        }
    };
    let (cell, _) = site_cell_checked(m, PileKind::LocalResonance, r.reading)?;
    let (core, site_sleeve) = match (cell.rings[0].fill, cell.rings.get(1).map(|g| g.fill)) {
        (Fill::Solid(c), Some(Fill::Solid(s))) => (c, s),
        _ => bail!("the site's local-resonance pile must have a solid core and sleeve"),
    };
    let mut sleeves = vec![SleeveMaterial {
        name: "site-sleeve".into(),
        elastic: site_sleeve,
        relative_cost: 8.0,
    }];
    sleeves.extend(catalogue());
    let space = DesignSpace {
        lattice_constants_m: grid(r.spacing_m, "spacing")?,
        pile_diameters_m: grid(r.diameter_m, "pile diameter")?,
        sleeve_thicknesses_m: grid(r.sleeve_m, "sleeve thickness")?,
        sleeves,
        min_sleeve_thickness_m: r.sleeve_m.0,
        clearance_m: r.clearance_m,
        rows: r.rows.unwrap_or(m.piles.n_rows as usize),
    };
    let vs1 = m.soil.layers.first().map(|l| l.material().vs_m_s()).context("no soil layers")?;
    let mut opts = DesignOptions::new(target, vs1, m.tunnel.invert_depth_m());
    opts.min_coverage = r.min_coverage;
    opts.fe_candidates = r.fe_candidates;
    let res = search(&space, core, cell.matrix, &opts)?;
    let mut summary = format!(
        "target {:.2}–{:.2} Hz ({target_src}); {} grid points, {} outside the constraints, \
         {} confirmed by FE (out-of-plane, {} k-points)\n",
        target.0,
        target.1,
        res.grid_points,
        res.rejected_by_constraints,
        res.fe_solved,
        opts.band.n_path
    );
    if res.candidates.is_empty() {
        let best = res
            .best_solved
            .as_ref()
            .map_or("no design point's lumped gap even overlaps the target".to_string(), |b| {
                format!("the best reaches {:.0} %:\n{}", 100.0 * b.coverage, line(1, b))
            });
        bail!(
            "{summary}no candidate covers at least {:.0} % of {:.2}–{:.2} Hz within the \
             constraints; {best}widen the ranges, lower --min-coverage or change the target",
            100.0 * r.min_coverage,
            target.0,
            target.1
        );
    }
    for (i, c) in res.candidates.iter().take(r.top).enumerate() {
        summary.push_str(&line(i + 1, c));
    }
    let d = doc::DesignPilesDoc {
        schema: "metrovib.design-piles/1",
        target_hz: [target.0, target.1],
        target_source: target_src,
        constraints: doc::Constraints {
            lattice_constant_m: [r.spacing_m.0, r.spacing_m.1, r.spacing_m.2],
            pile_diameter_m: [r.diameter_m.0, r.diameter_m.1, r.diameter_m.2],
            sleeve_thickness_m: [r.sleeve_m.0, r.sleeve_m.1, r.sleeve_m.2],
            min_sleeve_thickness_m: r.sleeve_m.0,
            clearance_m: r.clearance_m,
            rows: space.rows,
            min_coverage: r.min_coverage,
        },
        sleeves: space
            .sleeves
            .iter()
            .map(|s| doc::Sleeve {
                name: s.name.clone(),
                shear_modulus_pa: s.elastic.mu_pa,
                density_kg_m3: s.elastic.rho_kg_m3,
                relative_cost: s.relative_cost,
            })
            .collect(),
        grid_points: res.grid_points,
        rejected_by_constraints: res.rejected_by_constraints,
        fe_solved: res.fe_solved,
        candidates: res.candidates.iter().map(candidate).collect(),
    };
    // Through a Value: keys sorted, as in every document.
    let json = serde_json::to_value(&d)?;
    Ok(DesignOutput { summary, json })
}
