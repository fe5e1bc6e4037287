//! The O-grid block of one tube: soil rings blending the square block boundary (the tensor
//! grid's nodes) into the lining's outer circle along straight rays, the lining rings, and the
//! invert fill as a Coons patch between the inner circle and the flat chord at the support
//! level.
//!
//! Ray angles φ_j are those of the square's perimeter nodes (x = xc + r cos φ, z = zc + r sin φ,
//! z downward, so the invert is at φ = π/2), increasing around the tube; the two rays nearest
//! the chord ends π/2 ∓ θ (cos θ = (R_in − d)/R_in) are moved onto them, so the fill has
//! exactly the requested depth d whatever the resolution.

use super::builder::{count_for, Builder, Circle};
use super::options::GroundOptions;
use super::section::{Section, Tube};
use super::GroundError;
use std::f64::consts::FRAC_PI_2;

/// A tube's square block: centre (x, z), half-side and segments per side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct TubeBlock {
    pub centre: [f64; 2],
    pub half: f64,
    pub n: usize,
    pub tube: Tube,
}

/// The k-th of n uniform points on [a, b] (the same arithmetic as `push_uniform`).
fn uniform(a: f64, b: f64, n: usize, k: usize) -> f64 {
    if k == n {
        b
    } else if k == 0 {
        a
    } else {
        a + (b - a) * k as f64 / n as f64
    }
}

/// Adds the tube's O-grid, lining and fill quads. `soil` is the material of the surrounding
/// layer, `n_layers` the number of soil layers (lining = n_layers, fill = n_layers + 1).
pub(super) fn add_tube(
    bld: &mut Builder,
    _section: &Section,
    index: usize,
    b: &TubeBlock,
    soil: usize,
    n_layers: usize,
    opts: &GroundOptions,
) -> Result<(), GroundError> {
    let (xc, zc, n) = (b.centre[0], b.centre[1], b.n);
    let (l, r, t, bo) = (xc - b.half, xc + b.half, zc - b.half, zc + b.half);
    let xs = |k: usize| uniform(l, r, n, k);
    let zs = |k: usize| uniform(t, bo, n, k);
    // Perimeter with φ increasing from −π/4: right side down, bottom leftwards, left side up,
    // top rightwards.
    let mut perim: Vec<[f64; 2]> = Vec::with_capacity(4 * n);
    perim.extend((0..n).map(|k| [r, zs(k)]));
    perim.extend((0..n).map(|k| [xs(n - k), bo]));
    perim.extend((0..n).map(|k| [l, zs(n - k)]));
    perim.extend((0..n).map(|k| [xs(k), t]));
    let m = perim.len();
    let mut phi: Vec<f64> = Vec::with_capacity(m);
    for p in &perim {
        let mut a = (p[1] - zc).atan2(p[0] - xc);
        if let Some(&prev) = phi.last() {
            while a <= prev {
                a += 2.0 * std::f64::consts::PI;
            }
        } else if a > 0.0 {
            a -= 2.0 * std::f64::consts::PI;
        }
        phi.push(a);
    }
    let tube = b.tube;
    let r_in = tube.inner_radius_m();
    let theta = ((r_in - tube.fill_depth_m) / r_in).clamp(-1.0, 1.0).acos();
    let nearest = |target: f64, phi: &[f64]| {
        (0..phi.len())
            .min_by(|&i, &j| (phi[i] - target).abs().total_cmp(&(phi[j] - target).abs()))
            .unwrap_or(0)
    };
    let jl = nearest(FRAC_PI_2 - theta, &phi);
    let jr = nearest(FRAC_PI_2 + theta, &phi);
    phi[jl] = FRAC_PI_2 - theta;
    phi[jr] = FRAC_PI_2 + theta;

    // Soil rings: t = 0 on the outer circle, t = 1 on the square.
    let hs = 2.0 * b.half / n as f64;
    let ro = tube.outer_radius_m;
    let ms = count_for(std::f64::consts::SQRT_2 * b.half - ro, hs).max(2);
    let outer = Circle { tube: index, centre: b.centre, radius: ro };
    let mut prev: Vec<usize> = phi.iter().map(|&a| bld.circle_node(outer, a)).collect();
    for k in 1..=ms {
        let tt = k as f64 / ms as f64;
        let ring: Vec<usize> = (0..m)
            .map(|j| {
                if k == ms {
                    bld.node(perim[j])
                } else {
                    let c = [xc + ro * phi[j].cos(), zc + ro * phi[j].sin()];
                    bld.node([
                        (1.0 - tt) * c[0] + tt * perim[j][0],
                        (1.0 - tt) * c[1] + tt * perim[j][1],
                    ])
                }
            })
            .collect();
        for j in 0..m {
            let j1 = (j + 1) % m;
            bld.quad([prev[j], prev[j1], ring[j1], ring[j]], soil);
        }
        prev = ring;
    }
    // Lining rings, outer to inner.
    let ml = opts.lining_elements.max(1);
    let mut outer_ring: Vec<usize> = phi.iter().map(|&a| bld.circle_node(outer, a)).collect();
    for i in 1..=ml {
        let rad = ro - tube.lining_m * i as f64 / ml as f64;
        let c = Circle { tube: index, centre: b.centre, radius: rad };
        let ring: Vec<usize> = phi.iter().map(|&a| bld.circle_node(c, a)).collect();
        for j in 0..m {
            let j1 = (j + 1) % m;
            bld.quad([outer_ring[j], outer_ring[j1], ring[j1], ring[j]], n_layers);
        }
        outer_ring = ring;
    }
    // Invert fill: Coons patch. Bottom = inner arc jl+s..jr−s, sides = the arc pieces up to the
    // chord ends, top = the chord.
    let inner = outer_ring;
    let kk = jr.saturating_sub(jl);
    if kk < 4 {
        return Err(GroundError::Geometry(format!(
            "tube {}: the invert fill ({} m deep) spans only {kk} element edges of the inner \
             circle; refine the mesh (element_size_m) or deepen the fill",
            index + 1,
            tube.fill_depth_m
        )));
    }
    let s = ((kk as f64 * 0.2).round() as usize).clamp(1, (kk - 2) / 2);
    let nb = kk - 2 * s;
    let pos = |bld: &Builder, id: usize| bld.nodes[id];
    let (cl, cr) = (pos(bld, inner[jl]), pos(bld, inner[jr]));
    let bnd = |bld: &Builder, i: usize| pos(bld, inner[jl + s + i]);
    let top = |i: usize| {
        let u = i as f64 / nb as f64;
        [(1.0 - u) * cl[0] + u * cr[0], (1.0 - u) * cl[1] + u * cr[1]]
    };
    let mut grid = vec![vec![0usize; s + 1]; nb + 1];
    for (i, col) in grid.iter_mut().enumerate() {
        for (k, id) in col.iter_mut().enumerate() {
            *id = if k == 0 {
                inner[jl + s + i]
            } else if i == 0 {
                inner[jl + s - k]
            } else if i == nb {
                inner[jr - s + k]
            } else if k == s {
                bld.node(top(i))
            } else {
                let (u, v) = (i as f64 / nb as f64, k as f64 / s as f64);
                let (b0, bn) = (bnd(bld, 0), bnd(bld, nb));
                let (bu, tu) = (bnd(bld, i), top(i));
                let (lv, rv) = (pos(bld, inner[jl + s - k]), pos(bld, inner[jr - s + k]));
                let c = |d: usize| {
                    (1.0 - v) * bu[d] + v * tu[d] + (1.0 - u) * lv[d] + u * rv[d]
                        - ((1.0 - u) * (1.0 - v) * b0[d]
                            + u * (1.0 - v) * bn[d]
                            + (1.0 - u) * v * cl[d]
                            + u * v * cr[d])
                };
                bld.node([c(0), c(1)])
            };
        }
    }
    for i in 0..nb {
        for k in 0..s {
            bld.quad(
                [grid[i][k], grid[i + 1][k], grid[i + 1][k + 1], grid[i][k + 1]],
                n_layers + 1,
            );
        }
    }
    Ok(())
}
