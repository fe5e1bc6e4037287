//! `metrovib mesh`: builds the site's 2.5D ground mesh (`model::ground`) for an f_max, prints
//! its node/element/DOF counts and draws it as a self-contained SVG (materials coloured, PML
//! elements shaded, curved Q8 edges drawn through their mid-side nodes).

use crate::config::Site;
use crate::model::ground::{build_mesh, GroundOptions, Mesh, Section};
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::PathBuf;

/// What to mesh.
#[derive(Debug, Clone)]
pub struct MeshRun {
    /// Site directory or file.
    pub site: PathBuf,
    /// Highest resolved frequency, Hz.
    pub f_max_hz: f64,
    /// Forced uniform element size, m.
    pub element_size_m: Option<f64>,
}

/// The summary text and the SVG.
#[derive(Debug, Clone)]
pub struct MeshOutput {
    pub summary: String,
    pub svg: String,
}

/// Builds the mesh and renders it.
pub fn run(r: &MeshRun) -> Result<MeshOutput> {
    let site = Site::load(&r.site)?;
    let opts = GroundOptions {
        element_size_m: r.element_size_m,
        ..GroundOptions::for_site(site.model()?, r.f_max_hz)
    };
    let section = Section::from_site(site.model()?, opts.fill_depth_m).context("ground section")?;
    let mesh = build_mesh(&section, &opts).context("ground mesh")?;
    let n_pml = mesh.elements.iter().filter(|e| e.pml).count();
    let mut summary = String::new();
    let _ = writeln!(
        summary,
        "{}: 2.5D ground mesh for f_max = {} Hz\n  nodes {}  elements {} (Q8; {} in the PML)  DOFs {} (3 per node)\n  \
         element size {:.3} m in layer 1, {:.3} m below; physical box x ∈ [{}, {}] m, z ∈ [0, {}] m; PML {:.2} m sides, {:.2} m bottom",
        site.id,
        r.f_max_hz,
        mesh.nodes.len(),
        mesh.elements.len(),
        n_pml,
        mesh.n_dofs(),
        mesh.h_fine_m,
        mesh.h_coarse_m,
        mesh.domain.x_min_m,
        mesh.domain.x_max_m,
        mesh.domain.z_max_m,
        mesh.domain.pml_m[1],
        mesh.domain.pml_m[3],
    );
    for (i, name) in mesh.material_names.iter().enumerate() {
        let n = mesh.elements.iter().filter(|e| e.material == i).count();
        let _ = writeln!(summary, "  material {i}: {name}: {n} elements");
    }
    Ok(MeshOutput { summary, svg: svg(&mesh) })
}

const COLOURS: [&str; 6] = ["#e6c88f", "#b9925a", "#8c6d46", "#6b5233", "#9aa0a6", "#5f6368"];

fn colour(mesh: &Mesh, material: usize) -> &'static str {
    let n_soil = mesh.media.len() - 2;
    if material == n_soil {
        COLOURS[4]
    } else if material == n_soil + 1 {
        COLOURS[5]
    } else {
        COLOURS[material.min(3)]
    }
}

/// The mesh as SVG, 10 px per metre (z downward as on screen).
pub fn svg(mesh: &Mesh) -> String {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in &mesh.nodes {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    let s = 10.0;
    let (w, h) = ((hi[0] - lo[0]) * s + 20.0, (hi[1] - lo[1]) * s + 20.0);
    let mut out = String::new();
    let _ = writeln!(
        out,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {w:.0} {h:.0}\">"
    );
    let tx = |p: [f64; 2]| ((p[0] - lo[0]) * s + 10.0, (p[1] - lo[1]) * s + 10.0);
    for e in &mesh.elements {
        let mut d = String::new();
        let (x0, z0) = tx(mesh.nodes[e.nodes[0]]);
        let _ = write!(d, "M{x0:.2},{z0:.2}");
        for k in 0..4 {
            // Quadratic Bézier through the mid-side node: control = 2·mid − (a + b)/2.
            let (a, m, b) = (
                mesh.nodes[e.nodes[k]],
                mesh.nodes[e.nodes[4 + k]],
                mesh.nodes[e.nodes[(k + 1) % 4]],
            );
            let c = [2.0 * m[0] - 0.5 * (a[0] + b[0]), 2.0 * m[1] - 0.5 * (a[1] + b[1])];
            let ((cx, cz), (bx, bz)) = (tx(c), tx(b));
            let _ = write!(d, " Q{cx:.2},{cz:.2} {bx:.2},{bz:.2}");
        }
        let opacity = if e.pml { 0.45 } else { 1.0 };
        let _ = writeln!(
            out,
            "<path d=\"{d} Z\" fill=\"{}\" fill-opacity=\"{opacity}\" stroke=\"#333\" stroke-width=\"0.3\"/>",
            colour(mesh, e.material)
        );
    }
    let dm = mesh.domain;
    let (x0, z0) = tx([dm.x_min_m, dm.z_min_m]);
    let (x1, z1) = tx([dm.x_max_m, dm.z_max_m]);
    let _ = writeln!(
        out,
        "<rect x=\"{x0:.2}\" y=\"{z0:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"none\" stroke=\"#c00\" stroke-width=\"1\" stroke-dasharray=\"6 3\"/>",
        x1 - x0,
        z1 - z0
    );
    let _ = writeln!(
        out,
        "<text x=\"12\" y=\"{:.0}\" font-family=\"sans-serif\" font-size=\"14\">2.5D Q8 mesh, f_max {} Hz: {} nodes, {} elements; PML shaded outside the dashed box</text>",
        h - 4.0,
        mesh.f_max_hz,
        mesh.nodes.len(),
        mesh.elements.len()
    );
    out.push_str("</svg>\n");
    out
}
