//! `metrovib bandgap`: the band structure of the site's pile lattice (or of a unit cell given
//! in a TOML file), both polarisations, as a `metrovib.bandgap/1` JSON document and a band
//! diagram SVG, plus the paper's pile-length rule with its numbers; with `--rows N` also the
//! insertion-loss spectrum of N finite rows (`insertion_loss[]`, an IL SVG). App wiring (anyhow).

use crate::config::Site;
use crate::doc::bandgap::{
    BandgapDoc, Cell, CellGap, CellInsertionLoss, CellMesh, Elastic, Gap, KPoint, LumpedGap,
    PileLengthRule, Ring,
};
use crate::model::bandgap::from_site::{matrix_layer, site_cell, site_material_checks, PileKind};
use crate::model::bandgap::lumped::lumped_gap;
use crate::model::bandgap::pile_search::pile_length;
use crate::model::bandgap::{self, BandOptions, Bands, Fill, Polarisation, UnitCell};
use crate::model::site::piles::MaterialReading;
use crate::report::bandplot::{diagram, diagram_f_max};
use anyhow::Result;
use std::path::PathBuf;

mod cell_file;
mod rows;

use cell_file::load_cell_file;
pub use cell_file::{CellFile, CellFileRing};
use rows::insertion_loss;
pub use rows::{frequency_grid, parse_hz_range, BarrierRun};

/// Where the cell comes from.
#[derive(Debug, Clone)]
pub enum CellSource {
    /// The site's `[model.piles]`, one or both pile kinds.
    Site { site: PathBuf, piles: Vec<PileKind> },
    /// A unit-cell TOML file ([`CellFile`]).
    File(PathBuf),
}

/// Options of one run.
#[derive(Debug, Clone)]
pub struct BandgapRun {
    pub source: CellSource,
    pub polarisations: Vec<Polarisation>,
    pub reading: Option<MaterialReading>,
    pub options: BandOptions,
    /// Finite-row transmission: the number of rows and the frequencies (Hz), or none.
    pub barrier: Option<BarrierRun>,
}

fn el(m: &bandgap::Elastic) -> Elastic {
    Elastic {
        shear_modulus_pa: m.mu_pa,
        lame_lambda_pa: m.lambda_pa,
        density_kg_m3: m.rho_kg_m3,
        vs_m_s: m.vs(),
        vp_m_s: m.vp(),
    }
}

/// The JSON document and one SVG band diagram per cell.
pub struct BandgapOutput {
    pub json: serde_json::Value,
    pub svgs: Vec<(String, String)>,
    pub summary: String,
}

fn gaps_out(b: &Bands) -> Vec<Gap> {
    b.gaps
        .iter()
        .map(|g| Gap {
            polarisation: b.polarisation.name(),
            lower_hz: g.lower_hz,
            upper_hz: g.upper_hz,
            relative_width: g.relative_width(),
        })
        .collect()
}

/// Runs the band-structure computation(s).
pub fn run(r: &BandgapRun) -> Result<BandgapOutput> {
    let mut cells: Vec<(String, UnitCell)> = Vec::new();
    let mut warnings: Vec<String> = Vec::new();
    let mut length_rule = None;
    let mut reading_used = r.reading.unwrap_or_default();
    match &r.source {
        CellSource::File(p) => {
            let (c, w) = load_cell_file(p, r.reading)?;
            warnings.extend(w);
            cells.push((p.display().to_string(), c));
        }
        CellSource::Site { site, piles } => {
            let s = Site::load(site)?;
            reading_used = r.reading.unwrap_or(s.model()?.piles.material_reading);
            // Wave-speed consistency of every soil layer and pile material (the model's check,
            // naming the reading used); the site's other pile/soil warnings as they are.
            let checks = site_material_checks(s.model()?, reading_used)?;
            warnings.extend(checks.iter().map(ToString::to_string));
            for w in &s.warnings {
                let covered = checks.iter().any(|c| c.key == w.path);
                let speed = w.path.ends_with("wave_velocity_m_s");
                if (w.path.starts_with("model.piles") || w.path.starts_with("model.soil"))
                    && !covered
                    && !speed
                {
                    warnings.push(w.to_string());
                }
            }
            for &k in piles {
                cells.push((k.name().to_string(), site_cell(s.model()?, k, r.reading)?));
            }
            let li = matrix_layer(s.model()?);
            let vs1 =
                s.model()?.soil.layers.first().map(|l| l.material().vs_m_s()).unwrap_or(f64::NAN);
            let [lo, hi] = s.model()?.piles.target_band_gap_hz;
            let fc = 0.5 * (lo + hi);
            let pl = pile_length(vs1, fc, s.model()?.tunnel.invert_depth_m());
            let needed = pl.required_m;
            length_rule = Some(PileLengthRule {
                rule: "longer than 1.6·λ_sv of soil layer 1 at the gap centre, and below the \
                       tunnel invert (§4.2)",
                layer1_vs_m_s: vs1,
                gap_centre_hz: fc,
                one_point_six_lambda_m: pl.one_point_six_lambda_m,
                tunnel_invert_depth_m: pl.tunnel_invert_depth_m,
                required_length_m: needed,
                governs: pl.governs,
                configured_length_m: s.model()?.piles.length_m,
                satisfied: s.model()?.piles.length_m >= needed,
                matrix_layer: s.model()?.soil.layers.get(li).map(|l| l.name.clone()),
            });
        }
    }
    let mut out_cells = Vec::new();
    let mut svgs = Vec::new();
    let mut summary = String::new();
    for (name, cell) in &cells {
        let bs = bandgap::band_structure(cell, &r.polarisations, &r.options)?;
        let mut bands = Vec::new();
        let first = bs.out_of_plane.as_ref().or(bs.in_plane.as_ref());
        if let Some(f) = first {
            for (i, kp) in f.k_points.iter().enumerate() {
                bands.push(KPoint {
                    k_rad_m: kp.k,
                    path_s: kp.path_s.is_finite().then_some(kp.path_s),
                    label: kp.label,
                    out_of_plane_hz: bs.out_of_plane.as_ref().map(|b| b.frequencies_hz[i].clone()),
                    in_plane_hz: bs.in_plane.as_ref().map(|b| b.frequencies_hz[i].clone()),
                });
            }
        }
        let mut gaps = Vec::new();
        let mut off_path = false;
        let mut dofs = Vec::new();
        for b in [&bs.out_of_plane, &bs.in_plane].into_iter().flatten() {
            gaps.extend(gaps_out(b));
            off_path |= b.gaps != b.path_gaps;
            dofs.push((b.polarisation.name(), b.n_dofs));
        }
        let complete: Vec<Gap> = bs
            .complete_gaps
            .iter()
            .map(|g| Gap {
                polarisation: "complete",
                lower_hz: g.lower_hz,
                upper_hz: g.upper_hz,
                relative_width: g.relative_width(),
            })
            .collect();
        let lumped = match (cell.rings.as_slice(), cell.matrix) {
            ([core, sleeve], soil) => match (core.fill, sleeve.fill) {
                (Fill::Solid(c), Fill::Solid(s)) if s.mu_pa < 0.1 * c.mu_pa => {
                    let lg = lumped_gap(
                        cell.lattice_constant_m,
                        core.outer_radius_m,
                        sleeve.outer_radius_m,
                        s.mu_pa,
                        c.rho_kg_m3,
                        s.rho_kg_m3,
                        soil.rho_kg_m3,
                    );
                    Some(LumpedGap {
                        lower_hz: lg.lower_hz,
                        lower_with_sleeve_hz: lg.lower_with_sleeve_hz,
                        upper_hz: lg.upper_hz,
                        upper_with_sleeve_hz: lg.upper_with_sleeve_hz,
                        sleeve_stiffness_n_m2: lg.stiffness_n_m2,
                        core_mass_kg_m: lg.core_mass_kg_m,
                    })
                }
                _ => None,
            },
            _ => None,
        };
        summary.push_str(&format!("{name}: {} nodes, {} elements\n", bs.n_nodes, bs.n_elements));
        for g in &gaps {
            summary.push_str(&format!(
                "  {:13} gap {:8.3} – {:8.3} Hz\n",
                g.polarisation, g.lower_hz, g.upper_hz
            ));
        }
        if gaps.is_empty() {
            summary.push_str("  no gap below the highest computed band\n");
        }
        for g in &complete {
            summary.push_str(&format!(
                "  complete      gap {:8.3} – {:8.3} Hz\n",
                g.lower_hz, g.upper_hz
            ));
        }
        svgs.push((name.clone(), diagram(name, &bs, diagram_f_max(&bs))?));
        let insertion_loss = match &r.barrier {
            Some(b) => {
                let gap_list: Vec<(f64, f64)> = bs
                    .out_of_plane
                    .iter()
                    .flat_map(|o| o.gaps.iter().map(|g| (g.lower_hz, g.upper_hz)))
                    .collect();
                let (il, svg) = insertion_loss(name, cell, &r.polarisations, b, &gap_list)?;
                for s in &il {
                    let (i, pk) = s.insertion_loss_db.iter().enumerate().fold(
                        (0, f64::NEG_INFINITY),
                        |m, (i, v)| if *v > m.1 { (i, *v) } else { m },
                    );
                    summary.push_str(&format!(
                        "  {} rows, {:18} IL max {:6.1} dB at {:.2} Hz\n",
                        s.rows,
                        s.wave,
                        pk,
                        s.frequency_hz.get(i).copied().unwrap_or(f64::NAN)
                    ));
                }
                svgs.push((format!("{name}-il"), svg));
                Some(il)
            }
            None => None,
        };
        out_cells.push(Cell {
            name: name.clone(),
            lattice_constant_m: cell.lattice_constant_m,
            rings: cell
                .rings
                .iter()
                .map(|rg| Ring {
                    name: rg.name,
                    outer_radius_m: rg.outer_radius_m,
                    material: match rg.fill {
                        Fill::Solid(m) => Some(el(&m)),
                        Fill::Void => None,
                    },
                })
                .collect(),
            matrix: el(&cell.matrix),
            mesh_nodes: bs.n_nodes,
            mesh_elements: bs.n_elements,
            dofs,
            bands,
            gaps,
            complete_gaps: complete,
            off_path_extrema: off_path,
            lumped_out_of_plane: lumped,
            insertion_loss,
        });
    }
    if let Some(l) = &length_rule {
        summary.push_str(&format!(
            "pile length rule: 1.6·λ_sv = {:.1} m, tunnel invert {:.1} m → ≥ {:.1} m ({} \
             governs); configured {} m\n",
            l.one_point_six_lambda_m,
            l.tunnel_invert_depth_m,
            l.required_length_m,
            l.governs,
            serde_json::Value::from(l.configured_length_m)
        ));
    }
    for w in &warnings {
        summary.push_str(&format!("warning: {w}\n"));
    }
    // All gaps flattened (the documented `gaps[]`), then the per-cell detail.
    let gaps = out_cells
        .iter()
        .flat_map(|c| {
            c.gaps.iter().map(move |g| CellGap {
                cell: c.name.clone(),
                polarisation: g.polarisation,
                lower_hz: g.lower_hz,
                upper_hz: g.upper_hz,
            })
        })
        .collect();
    let insertion_loss = out_cells
        .iter()
        .flat_map(|c| {
            c.insertion_loss.iter().flatten().map(move |s| CellInsertionLoss {
                cell: c.name.clone(),
                wave: s.wave,
                rows: s.rows,
                frequency_hz: s.frequency_hz.clone(),
                insertion_loss_db: s.insertion_loss_db.clone(),
            })
        })
        .collect();
    let doc = BandgapDoc {
        schema: "metrovib.bandgap/1",
        material_reading: match reading_used {
            MaterialReading::ENu => "e_nu",
            MaterialReading::Velocities => "velocities",
        },
        mesh: CellMesh {
            n_theta: r.options.mesh.n_theta,
            radial_size_m: r.options.mesh.radial_size_m,
        },
        n_path: r.options.n_path,
        n_scan: r.options.n_scan,
        n_bands: r.options.n_bands,
        bands: out_cells.first().map(|c| c.bands.clone()),
        gaps,
        cells: out_cells,
        pile_length: length_rule,
        insertion_loss,
        warnings,
    };
    // Through a Value: keys sorted, as in every document.
    let json = serde_json::to_value(&doc)?;
    Ok(BandgapOutput { json, svgs, summary })
}
