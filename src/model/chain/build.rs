//! Builds a [`TransferTable`]: per 1/3-octave band one ground model on the band's own mesh,
//! `n_omega` solve frequencies, and per frequency a k_y grid from the rules of
//! [`super::grid`] with adaptive bisection where the response peaks. The (ω, k_y) pairs of a
//! band and level are solved together (rayon over pairs inside the ground model), in chunks so
//! that the caller's progress callback is called regularly. Unit vertical loads at every load
//! point (direct solves: 8 right-hand sides against 3 × receivers by reciprocity, which the
//! builder uses instead when that is fewer). Pure: no IO, no clock.

use super::grid::{band_solve_freqs_hz, KyGrid, SiteScales};
use super::table::{
    fnv128_hex, hash_input, load_points, BandBlock, FrequencyBlock, LoadPoint, TableSpec,
    TransferTable,
};
use super::ChainError;
use crate::dsp::octave::Band;
use crate::model::ground::{Direction, GroundModel, Load, Receiver};
use crate::model::site::ModelSite;
use crate::model::C64;
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// Progress of a build, reported after every chunk of solves.
#[derive(Debug, Clone, PartialEq)]
pub struct BuildProgress {
    /// Band being solved (0-based) and the number of bands.
    pub band_index: usize,
    pub n_bands: usize,
    pub nominal_hz: f64,
    /// DOFs of the band's mesh.
    pub n_dofs: usize,
    /// Refinement level (0 = coarse grid, 1 = Δk, 2.. = bisections).
    pub level: usize,
    /// Pairs solved so far in the whole build.
    pub pairs_done: usize,
}

/// Samples of one frequency: k_y (as ordered bits; k ≥ 0) → G values (load-major).
type Samples = BTreeMap<u64, Vec<[C64; 3]>>;

struct Solver<'a> {
    model: &'a GroundModel,
    loads: Vec<Load>,
    receivers: Vec<Receiver>,
    reciprocal: bool,
}

impl Solver<'_> {
    fn solve(&self, pairs: &[(f64, f64)]) -> Result<Vec<Vec<[C64; 3]>>, ChainError> {
        let t = if self.reciprocal {
            self.model.solve_grid_reciprocal(pairs, &self.loads, &self.receivers)?
        } else {
            self.model.solve_grid(pairs, &self.loads, &self.receivers)?
        };
        Ok(t.into_iter().map(|t| t.u).collect())
    }
}

/// Pairs per progress report (a multiple of the 2-core pool).
const CHUNK: usize = 4;

/// Builds the table for `site` with `spec`; `progress` is called after every chunk.
pub fn build_table(
    site: &ModelSite,
    spec: &TableSpec,
    progress: &(dyn Fn(&BuildProgress) + Sync),
) -> Result<TransferTable, ChainError> {
    spec.validate()?;
    let loads = load_points(site, spec)?;
    let hash = fnv128_hex(&hash_input(site, spec, &loads));
    let (n_lo, n_hi) = spec.band_numbers()?;
    let receivers: Vec<Receiver> =
        spec.receivers_x_m.iter().map(|&x| Receiver { x_m: x, z_m: 0.0 }).collect();
    let ground_loads: Vec<Load> =
        loads.iter().map(|l| Load { x_m: l.x_m, z_m: l.z_m, direction: Direction::Z }).collect();
    let n_bands = (n_hi - n_lo + 1) as usize;
    let mut bands = Vec::with_capacity(n_bands);
    let mut tube_x_m = Vec::new();
    let mut pairs_done = 0usize;
    for (bi, n) in (n_lo..=n_hi).enumerate() {
        let band = Band::new(n);
        let opts = spec.band_options(site, n);
        let model = GroundModel::new(site, &opts)?;
        tube_x_m = model.section.tubes.iter().map(|t| t.x_m).collect();
        let scales = SiteScales::new(&model.section, &loads, &spec.receivers_x_m)?;
        let solver = Solver {
            model: &model,
            loads: ground_loads.clone(),
            receivers: receivers.clone(),
            reciprocal: 3 * receivers.len() < ground_loads.len(),
        };
        let omegas: Vec<f64> = band_solve_freqs_hz(band.lower_hz, band.upper_hz, spec.n_omega)
            .iter()
            .map(|f| 2.0 * PI * f)
            .collect();
        let grids: Vec<KyGrid> = omegas.iter().map(|&w| spec.rules.ky_grid(&scales, w)).collect();
        let report = |level: usize, done: usize| {
            progress(&BuildProgress {
                band_index: bi,
                n_bands,
                nominal_hz: band.nominal_hz,
                n_dofs: model.n_dofs(),
                level,
                pairs_done: done,
            })
        };
        let mut solve = |level: usize, todo: &[(usize, f64)]| {
            let mut out = Vec::with_capacity(todo.len());
            for chunk in todo.chunks(CHUNK) {
                let pairs: Vec<(f64, f64)> = chunk.iter().map(|&(fi, k)| (omegas[fi], k)).collect();
                out.extend(solver.solve(&pairs)?);
                pairs_done += chunk.len();
                report(level, pairs_done);
            }
            Ok(out)
        };
        let sampled =
            adaptive_samples(&grids, spec.rules.refine_tol, spec.rules.refine_levels, &mut solve)?;
        let freqs = omegas
            .iter()
            .zip(&grids)
            .zip(sampled)
            .map(|((&omega, g), (k_y, g_values))| FrequencyBlock {
                omega,
                k_max: g.k_max,
                k_y,
                g: g_values,
            })
            .collect();
        bands.push(BandBlock {
            band_n: n,
            mesh_f_max_hz: opts.f_max_hz,
            n_dofs: model.n_dofs(),
            freqs,
        });
    }
    let table = TransferTable { spec: spec.clone(), tube_x_m, loads, bands, hash };
    table.check()?;
    Ok(table)
}

/// One frequency's samples: sorted k_y and the sample-major values.
pub type Sampled = (Vec<f64>, Vec<[C64; 3]>);

/// A solver of (frequency index, k_y) points at a refinement level: one value vector
/// (load-major, [x, y, z]) per point.
pub type PointSolver<'a> =
    dyn FnMut(usize, &[(usize, f64)]) -> Result<Vec<Vec<[C64; 3]>>, ChainError> + 'a;

/// The adaptive k_y sampling of several frequencies (module docs of [`super::grid`]): the
/// coarse grid of each, every coarse midpoint, then up to `levels` bisections of the intervals
/// whose midpoint differs from the linear interpolation by more than `tol` × the series' max.
/// Returns per frequency the sorted k_y and the sample-major values.
pub fn adaptive_samples(
    grids: &[KyGrid],
    tol: f64,
    levels: usize,
    solve: &mut PointSolver<'_>,
) -> Result<Vec<Sampled>, ChainError> {
    let mut samples: Vec<Samples> = vec![Samples::new(); grids.len()];
    let mut run = |level: usize, todo: Vec<(usize, f64)>, samples: &mut [Samples]| {
        let todo: Vec<(usize, f64)> =
            todo.into_iter().filter(|(fi, k)| !samples[*fi].contains_key(&k.to_bits())).collect();
        let res = solve(level, &todo)?;
        if res.len() != todo.len() {
            return Err(ChainError::BadTable(format!(
                "solver returned {} results for {} points",
                res.len(),
                todo.len()
            )));
        }
        for (&(fi, k), u) in todo.iter().zip(res) {
            samples[fi].insert(k.to_bits(), u);
        }
        Ok::<(), ChainError>(())
    };
    let node = |g: &KyGrid, j: usize| g.k_max * j as f64 / g.n_coarse as f64;
    let mut todo = Vec::new();
    let mut intervals: Vec<(usize, f64, f64)> = Vec::new();
    for (fi, g) in grids.iter().enumerate() {
        for j in 0..=g.n_coarse {
            todo.push((fi, node(g, j)));
        }
        for j in 0..g.n_coarse {
            intervals.push((fi, node(g, j), node(g, j + 1)));
        }
    }
    run(0, todo, &mut samples)?;
    for level in 1..=1 + levels {
        if intervals.is_empty() {
            break;
        }
        let todo = intervals.iter().map(|&(fi, a, b)| (fi, 0.5 * (a + b))).collect();
        run(level, todo, &mut samples)?;
        if level == 1 + levels {
            break;
        }
        let scale: Vec<Vec<f64>> = samples.iter().map(series_max).collect();
        let mut next = Vec::new();
        for &(fi, a, b) in &intervals {
            let m = 0.5 * (a + b);
            let get = |k: f64| samples[fi].get(&k.to_bits());
            if let (Some(ga), Some(gb), Some(gm)) = (get(a), get(b), get(m)) {
                if midpoint_error(ga, gb, gm, &scale[fi]) > tol {
                    next.push((fi, a, m));
                    next.push((fi, m, b));
                }
            }
        }
        intervals = next;
    }
    Ok(samples
        .into_iter()
        .map(|s| {
            let k: Vec<f64> = s.keys().map(|&b| f64::from_bits(b)).collect();
            (k, s.into_values().flatten().collect())
        })
        .collect())
}

/// Per series (load × receiver × component x, z) the max |G| over the samples.
fn series_max(s: &Samples) -> Vec<f64> {
    let n = s.values().next().map_or(0, |v| v.len());
    let mut m = vec![0.0f64; 2 * n];
    for v in s.values() {
        for (i, g) in v.iter().enumerate() {
            m[2 * i] = m[2 * i].max(g[0].norm());
            m[2 * i + 1] = m[2 * i + 1].max(g[2].norm());
        }
    }
    m
}

/// Largest |G_m − (G_a + G_b)/2| / max|G| over the series (components x and z).
fn midpoint_error(ga: &[[C64; 3]], gb: &[[C64; 3]], gm: &[[C64; 3]], scale: &[f64]) -> f64 {
    let mut e = 0.0f64;
    for i in 0..gm.len() {
        for (c, s) in [(0usize, scale[2 * i]), (2, scale[2 * i + 1])] {
            if s > 0.0 {
                e = e.max((gm[i][c] - 0.5 * (ga[i][c] + gb[i][c])).norm() / s);
            }
        }
    }
    e
}

/// The index of the load point of `tube` (section index) at lateral `offset_m` (within 1 mm).
pub fn load_index(loads: &[LoadPoint], tube: usize, offset_m: f64) -> Option<usize> {
    loads.iter().position(|l| l.tube == tube && (l.offset_m - offset_m).abs() < 1e-3)
}
