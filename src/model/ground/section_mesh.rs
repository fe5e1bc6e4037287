//! The body-fitted cross-section mesh of 8-node quads (Q8): a graded tensor-product block mesh
//! of the layered ground with PML strips, O-grids around the tubes, and the lining and invert
//! fill inside them.
//!
//! Element size follows the shortest shear wavelength at f_max: quadratic elements need
//! `nodes_per_wavelength` (default 8) nodes per λ_s, i.e. h ≤ 2λ_s/8 = λ_s/4, per layer. The
//! x-spacing of a tensor mesh is shared by all layers of a column, so the slow top layer would
//! force its fine spacing on the whole depth; instead, when the layer below is ≥ 1.5× faster,
//! the top layer uses columns three times finer than the rest and one row of 3:1 transition
//! templates (4 quads: 3 fine edges on top, 1 coarse edge below) sits at the top of layer 2.
//! Rows are graded per layer (h_z ≤ λ_s/4 of that layer). Each tube sits in a square block
//! (half-side R + `ogrid_margin_m`) whose perimeter nodes are the tensor grid's; the O-grid
//! blends the square into the lining's outer circle, the lining has `lining_elements` rings,
//! and the invert fill is a transfinite (Coons) patch bounded by the inner circle and a chord
//! (its flat top, the support level; one inner-ring node on each side is moved onto the chord
//! ends so the fill depth is exact).
//!
//! Material indices: soil layers 0..n, then lining n, then fill n+1.

use super::builder::{count_for, push_uniform, Builder};
use super::ogrid::{add_tube, TubeBlock};
use super::options::{BoundaryKind, GroundOptions};
use super::section::{Medium, Section};
use super::shape::q8_at;
use super::GroundError;

/// One Q8 element: corners counter-clockwise in (ξ, η), then the mid-side nodes of edges
/// 0–1, 1–2, 2–3, 3–0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    /// Node ids.
    pub nodes: [usize; 8],
    /// Material index (into [`Mesh::media`]).
    pub material: usize,
    /// Whether the element lies in the PML.
    pub pml: bool,
}

/// The physical (non-PML) box of the mesh, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DomainBox {
    /// Left edge of the physical domain (PML beyond), m.
    pub x_min_m: f64,
    /// Right edge, m.
    pub x_max_m: f64,
    /// Top (0 with a free surface; the full-space case has a PML above), m.
    pub z_min_m: f64,
    /// Bottom, m.
    pub z_max_m: f64,
    /// PML thickness on the left, right, top (0 if free) and bottom, m.
    pub pml_m: [f64; 4],
}

/// The mesh and what it was made for.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Node positions (x, z), m.
    pub nodes: Vec<[f64; 2]>,
    /// Elements.
    pub elements: Vec<Element>,
    /// Media by material index.
    pub media: Vec<Medium>,
    /// Names by material index.
    pub material_names: Vec<String>,
    /// The physical box and PML thicknesses.
    pub domain: DomainBox,
    /// Element size of the coarse (below layer 1) grid, m.
    pub h_coarse_m: f64,
    /// Element size of the top layer's columns, m.
    pub h_fine_m: f64,
    /// The frequency the mesh resolves, Hz.
    pub f_max_hz: f64,
}

impl Mesh {
    /// Number of displacement DOFs (3 per node).
    pub fn n_dofs(&self) -> usize {
        3 * self.nodes.len()
    }
}

/// Required element size for a medium at f_max, m: h = 2·c_s/(f_max · nodes_per_wavelength).
pub fn required_size_m(m: &Medium, f_max_hz: f64, nodes_per_wavelength: f64) -> f64 {
    2.0 * m.cs_m_s() / (f_max_hz * nodes_per_wavelength)
}

/// Builds the mesh of `section` for `opts`.
pub fn build_mesh(section: &Section, opts: &GroundOptions) -> Result<Mesh, GroundError> {
    section.validate()?;
    opts.validate()?;
    let n_layers = section.layers.len();
    let depth = opts.depth_m;
    let interfaces: Vec<f64> =
        section.interfaces_m().into_iter().filter(|&z| z > 0.0 && z < depth).collect();
    let n_used = interfaces.len() + 1; // layers that reach into the physical domain
    let hreq: Vec<f64> = section.layers[..n_used]
        .iter()
        .map(|l| required_size_m(&l.medium, opts.f_max_hz, opts.nodes_per_wavelength))
        .collect();
    let min_req = hreq.iter().cloned().fold(f64::INFINITY, f64::min);
    // Column spacing: coarse below the top layer, fine (coarse/3) in the top layer.
    let (h_c, h_f, transition, hz) = match opts.element_size_m {
        Some(h) => {
            for (i, &r) in hreq.iter().enumerate() {
                if h > r * (1.0 + 1e-9) {
                    return Err(GroundError::MeshTooCoarse {
                        h_m: h,
                        required_m: r,
                        medium: format!("layer {} ({})", i + 1, section.layers[i].name),
                        f_max_hz: opts.f_max_hz,
                        nodes_per_wavelength: opts.nodes_per_wavelength,
                    });
                }
            }
            (h, h, false, vec![h; n_used])
        }
        None => {
            let below = hreq[1..].iter().cloned().fold(f64::INFINITY, f64::min);
            let z1 = interfaces.first().copied().unwrap_or(depth);
            let row_fits =
                interfaces.get(1).copied().unwrap_or(depth) - z1 > 2.0 * below.min(3.0 * hreq[0]);
            if opts.transition && n_used >= 2 && below > 1.5 * hreq[0] && row_fits {
                let hc = below.min(3.0 * hreq[0]);
                (hc, hc / 3.0, true, hreq.clone())
            } else {
                (min_req, min_req, false, hreq.iter().map(|&r| r.max(min_req)).collect())
            }
        }
    };
    let n_pml = match opts.boundary {
        BoundaryKind::Pml(p) => p.layers,
        BoundaryKind::LiuViscousSpring { .. } => 0,
    };
    let top_pml = !opts.free_surface;

    // Tubes: one common square half-side (all tubes share depth and radius).
    let blocks = tube_blocks(section, opts, &interfaces, if transition { h_c } else { 0.0 }, h_c)?;
    // x-lines (coarse).
    let mut xb: Vec<(f64, f64, usize)> = Vec::new(); // intervals (a, b, count)
    let pml_x = n_pml as f64 * h_c;
    if n_pml > 0 {
        xb.push((opts.x_min_m - pml_x, opts.x_min_m, n_pml));
    }
    let mut x = opts.x_min_m;
    for b in &blocks {
        let (l, r) = (b.centre[0] - b.half, b.centre[0] + b.half);
        if l > x + 1e-9 {
            xb.push((x, l, count_for(l - x, h_c)));
        }
        xb.push((l, r, b.n));
        x = r;
    }
    if opts.x_max_m > x + 1e-9 {
        xb.push((x, opts.x_max_m, count_for(opts.x_max_m - x, h_c)));
    }
    if n_pml > 0 {
        xb.push((opts.x_max_m, opts.x_max_m + pml_x, n_pml));
    }
    let mut xc = vec![xb[0].0];
    for &(a, b, n) in &xb {
        push_uniform(&mut xc, a, b, n);
    }
    let xf: Vec<f64> = if transition {
        let mut v = vec![xc[0]];
        for w in xc.windows(2) {
            push_uniform(&mut v, w[0], w[1], 3);
        }
        v
    } else {
        xc.clone()
    };

    // z-lines: top zone (layer 1, fine columns), transition row, coarse zone.
    let hz_of = |z: f64| hz[section.layer_at(z).min(n_used - 1)];
    let z_top = if top_pml { -(n_pml as f64) * hz[0] } else { 0.0 };
    let mut zbreaks: Vec<f64> = vec![0.0, depth];
    zbreaks.extend(interfaces.iter().copied());
    for b in &blocks {
        zbreaks.push(b.centre[1] - b.half);
        zbreaks.push(b.centre[1] + b.half);
    }
    zbreaks.sort_by(f64::total_cmp);
    zbreaks.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let mut zl = vec![z_top];
    if top_pml {
        push_uniform(&mut zl, z_top, 0.0, n_pml);
    }
    let z1 = interfaces.first().copied().unwrap_or(depth);
    let mut fine_rows_end = 0; // index in zl of the last fine-zone line
    for w in zbreaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let in_block = blocks.iter().any(|k| (k.centre[1] - k.half - a).abs() < 1e-9);
        if transition && (a - z1).abs() < 1e-9 {
            fine_rows_end = zl.len() - 1;
            push_uniform(&mut zl, a, a + h_c, 1);
            push_uniform(&mut zl, a + h_c, b, count_for(b - a - h_c, hz_of(0.5 * (a + b))));
            continue;
        }
        let n = match blocks.first() {
            Some(k) if in_block => k.n,
            _ => count_for(b - a, hz_of(0.5 * (a + b))),
        };
        push_uniform(&mut zl, a, b, n);
    }
    let pml_z = n_pml as f64 * hz[n_used - 1];
    if n_pml > 0 {
        push_uniform(&mut zl, depth, depth + pml_z, n_pml);
    }

    let mut bld = Builder::default();
    let soil = |z: f64| section.layer_at(z.max(0.0)).min(n_used - 1);
    let (fine_end, coarse_start) =
        if transition { (fine_rows_end, fine_rows_end + 1) } else { (0, 0) };
    // Top zone: fine columns.
    if transition {
        for j in 0..fine_end {
            for i in 0..xf.len() - 1 {
                let c = [
                    [xf[i], zl[j]],
                    [xf[i + 1], zl[j]],
                    [xf[i + 1], zl[j + 1]],
                    [xf[i], zl[j + 1]],
                ];
                let ids = c.map(|p| bld.node(p));
                bld.quad(ids, soil(0.5 * (zl[j] + zl[j + 1])));
            }
        }
        // Transition row: 3 fine edges on top, one coarse edge below.
        let (z0, z2) = (zl[fine_end], zl[coarse_start]);
        let zm = 0.5 * (z0 + z2);
        let mat = soil(zm);
        for i in 0..xc.len() - 1 {
            let (a, b) = (xf[3 * i], xf[3 * i + 3]);
            let (f1, f2) = (xf[3 * i + 1], xf[3 * i + 2]);
            let n = |bld: &mut Builder, x: f64, z: f64| bld.node([x, z]);
            let (ta, t1, t2, tb) =
                (n(&mut bld, a, z0), n(&mut bld, f1, z0), n(&mut bld, f2, z0), n(&mut bld, b, z0));
            let (m1, m2) = (n(&mut bld, f1, zm), n(&mut bld, f2, zm));
            let (ba, bb) = (n(&mut bld, a, z2), n(&mut bld, b, z2));
            bld.quad([ba, m1, t1, ta], mat);
            bld.quad([m1, m2, t2, t1], mat);
            bld.quad([m2, bb, tb, t2], mat);
            bld.quad([ba, bb, m2, m1], mat);
        }
    }
    // Coarse zone (everything when there is no transition), minus the tube squares.
    for j in coarse_start..zl.len() - 1 {
        for i in 0..xc.len() - 1 {
            let (cx, cz) = (0.5 * (xc[i] + xc[i + 1]), 0.5 * (zl[j] + zl[j + 1]));
            if blocks
                .iter()
                .any(|b| (cx - b.centre[0]).abs() < b.half && (cz - b.centre[1]).abs() < b.half)
            {
                continue;
            }
            let c =
                [[xc[i], zl[j]], [xc[i + 1], zl[j]], [xc[i + 1], zl[j + 1]], [xc[i], zl[j + 1]]];
            let ids = c.map(|p| bld.node(p));
            bld.quad(ids, soil(cz));
        }
    }
    for (t, b) in blocks.iter().enumerate() {
        add_tube(&mut bld, section, t, b, soil(b.centre[1]), n_layers, opts)?;
    }

    let (nodes, mut elements) = bld.into_q8();
    let domain = DomainBox {
        x_min_m: opts.x_min_m,
        x_max_m: opts.x_max_m,
        z_min_m: 0.0,
        z_max_m: depth,
        pml_m: [
            if n_pml > 0 { pml_x } else { 0.0 },
            if n_pml > 0 { pml_x } else { 0.0 },
            if top_pml { -z_top } else { 0.0 },
            if n_pml > 0 { pml_z } else { 0.0 },
        ],
    };
    for (k, e) in elements.iter_mut().enumerate() {
        let x: [[f64; 2]; 8] = e.nodes.map(|i| nodes[i]);
        let (cx, cz) = (
            x[..4].iter().map(|p| p[0]).sum::<f64>() / 4.0,
            x[..4].iter().map(|p| p[1]).sum::<f64>() / 4.0,
        );
        e.pml = cx < domain.x_min_m
            || cx > domain.x_max_m
            || cz > domain.z_max_m
            || cz < domain.z_min_m;
        for &(xi, eta) in &[
            (-1.0, -1.0),
            (1.0, -1.0),
            (1.0, 1.0),
            (-1.0, 1.0),
            (0.0, 0.0),
            (0.77, -0.77),
            (-0.77, 0.77),
        ] {
            if q8_at(&x, xi, eta).det <= 0.0 {
                return Err(GroundError::InvertedElement { element: k, x_m: cx, z_m: cz });
            }
        }
    }
    let mut media: Vec<Medium> = section.layers.iter().map(|l| l.medium).collect();
    let mut names: Vec<String> = section.layers.iter().map(|l| l.name.clone()).collect();
    media.push(section.lining);
    names.push("lining".into());
    media.push(section.fill);
    names.push("track bed (invert fill)".into());
    Ok(Mesh {
        nodes,
        elements,
        media,
        material_names: names,
        domain,
        h_coarse_m: h_c,
        h_fine_m: h_f,
        f_max_hz: opts.f_max_hz,
    })
}

/// The square blocks around the tubes: common half-side a = min(R + margin, half the axis
/// spacing, room to the layer interfaces), n = ⌈2a/h⌉ segments per side.
fn tube_blocks(
    section: &Section,
    opts: &GroundOptions,
    interfaces: &[f64],
    transition_row_m: f64,
    h_c: f64,
) -> Result<Vec<TubeBlock>, GroundError> {
    let mut tubes = section.tubes.clone();
    tubes.sort_by(|a, b| a.x_m.total_cmp(&b.x_m));
    let Some(first) = tubes.first() else { return Ok(Vec::new()) };
    if tubes.iter().any(|t| {
        (t.axis_depth_m - first.axis_depth_m).abs() > 1e-9
            || (t.outer_radius_m - first.outer_radius_m).abs() > 1e-9
    }) {
        return Err(GroundError::Geometry("all tubes must share axis depth and radius".into()));
    }
    let (zc, r) = (first.axis_depth_m, first.outer_radius_m);
    let mut a = r + opts.ogrid_margin_m;
    for w in tubes.windows(2) {
        a = a.min(0.5 * (w[1].x_m - w[0].x_m));
    }
    let above = interfaces.iter().cloned().filter(|&z| z < zc).fold(0.0, f64::max);
    let row = if interfaces.first().is_some_and(|&z1| (z1 - above).abs() < 1e-9) {
        transition_row_m
    } else {
        0.0
    };
    let below = interfaces.iter().cloned().filter(|&z| z > zc).fold(opts.depth_m, f64::min);
    a = a.min(zc - above - row).min(below - zc);
    if a < 1.1 * r {
        return Err(GroundError::Geometry(format!(
            "tube at depth {zc} m (radius {r} m) is too close to a neighbour tube, a layer interface \
             or the surface for its O-grid block (half-side {a:.3} m < 1.1 R)"
        )));
    }
    for t in &tubes {
        if t.x_m - a < opts.x_min_m || t.x_m + a > opts.x_max_m || zc + a > opts.depth_m {
            return Err(GroundError::Geometry(format!(
                "tube at x = {} m does not fit inside the physical domain x ∈ [{}, {}] m, z ≤ {} m",
                t.x_m, opts.x_min_m, opts.x_max_m, opts.depth_m
            )));
        }
    }
    let n = count_for(2.0 * a, h_c).max(4);
    Ok(tubes.iter().map(|t| TubeBlock { centre: [t.x_m, zc], half: a, n, tube: *t }).collect())
}
