//! Builds the calibration forward model's tables from the site: the source term T_b
//! (`model::source_term_swept`) on a speed × ln(damping) grid, the site irregularity's band
//! levels on a fine ln(speed) grid, the receiver transfer per tube on a speed grid (supplied by
//! the caller: `model::chain::band_transfer_db` from the transfer cache), the distances r_j and
//! the attenuation constants c and η0. The tables are cached as JSON keyed by the hash of all
//! their inputs.
//!
//! Choices (README "Calibration"): T_b with one excitation line per band (the term is a ratio
//! of force to irregularity level; the README's validation of the fast term used the same
//! lines); damping nodes at c0/2, c0, 2c0 (piecewise linear in ln c; the interpolation error at
//! c0·√2 against a direct evaluation is measured by `tests/it/calibrate_site.rs`); speed nodes at
//! the data's range ±3 % (three nodes, linear in v); the irregularity on 41 nodes in ln v;
//! c = the thickness-weighted harmonic mean Vs and η0 = the thickness-weighted mean 2ζ of the
//! layers from the surface to the tube axis (the straight path a surface receiver sees).
//!
//! The receiver level per unit irregularity is an **ensemble mean**: the transfer column holds
//! Tr_eff(v) = 10·lg⟨10^{(T_b,s + Tr_s)/10}⟩_s − T_b(v, c0) over `ensemble_seeds` realisations
//! s of the random phases, so T_b + L_R + Tr_eff is the expected level at nominal damping,
//! and T_b's damping dependence (one realisation, the site's seed) only enters as a difference.

use crate::calibrate::{BandInfo, GridTable, Tables};
use crate::config::Site;
use crate::dsp::octave::{band_range, bands};
use crate::model::passage::{PassageOptions, TrackVariant};
use crate::model::site::ModelSite;
use crate::model::source_term::irregularity_levels;
use crate::model::source_term_swept::{source_term_swept, SweptOptions};
use anyhow::{anyhow, Context, Result};

/// What the tables are built for.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TableRequest {
    pub variant: String,
    pub band_lo_hz: f64,
    pub band_hi_hz: f64,
    pub speed_min_m_s: f64,
    pub speed_max_m_s: f64,
    pub free_fst: bool,
    pub free_fastener: bool,
    pub receivers_x_m: Vec<f64>,
    pub tube_x_m: Vec<f64>,
    /// Irregularity realisations averaged (in energy) for the receiver level per unit
    /// irregularity ([`DEFAULT_ENSEMBLE_SEEDS`]; 1 = the site's seed alone).
    pub ensemble_seeds: usize,
    /// Excitation lines per 1/3-octave band of the tables' passages. 1 is what every table so far
    /// was built with (and is left out of the cache key, so those tables stay valid); the
    /// simulator's passages can have more, and a table with as many lines averages the source
    /// and transfer over the band the way such data does.
    #[serde(skip_serializing_if = "is_one")]
    pub lines_per_band: usize,
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

/// Realisations of the forward tables' ensemble. One realisation of a passage (random phases
/// per wheel, one line per band) scatters by ±3–5 dB per band around the expectation
/// (measured on the default site, 6.3–50 Hz at 36 m: the 1/3-octave level of a sum of 24
/// random-phase wheel contributions is close to exponentially distributed); a table built on
/// one realisation froze errors of up to 2.6 dB into the calibration. 24 realisations bring
/// the standard error of the mean power to ≈ 0.2 (≈ ±0.9 dB) per band at 24× the cost of one.
pub const DEFAULT_ENSEMBLE_SEEDS: usize = 24;

/// Seed of realisation `k` of the ensemble (k = 0 is the site's seed).
pub fn ensemble_seed(site_seed: u64, k: usize) -> u64 {
    site_seed.wrapping_add(7919 * k as u64)
}

/// Variant by name (`ordinary`, or an FST id of the site).
pub fn variant_of(site: &ModelSite, name: &str) -> Result<TrackVariant> {
    if name == "ordinary" {
        return Ok(TrackVariant::Ordinary);
    }
    let v = site.fst.iter().find(|v| v.id == name).ok_or_else(|| {
        anyhow!(
            "track variant {name:?}: the site has ordinary and {:?}",
            site.fst.iter().map(|v| &v.id).collect::<Vec<_>>()
        )
    })?;
    // TrackVariant::Fst needs a 'static id: the site's ids are few and long-lived
    Ok(TrackVariant::Fst(Box::leak(v.id.clone().into_boxed_str())))
}

/// c (m/s) and η0 over the layers from the surface to `depth_m`.
pub fn path_constants(site: &ModelSite, depth_m: f64) -> (f64, f64) {
    let (mut z, mut slow, mut eta, mut tot) = (0.0, 0.0, 0.0, 0.0);
    for l in &site.soil.layers {
        let h = (depth_m - z).min(l.thickness_m).max(0.0);
        if h > 0.0 {
            slow += h / l.material().vs_m_s();
            eta += h * 2.0 * l.damping_ratio;
            tot += h;
        }
        z += l.thickness_m;
    }
    if tot <= 0.0 {
        let l = &site.soil.layers[0];
        return (l.material().vs_m_s(), 2.0 * l.damping_ratio);
    }
    (tot / slow, eta / tot)
}

fn node_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect()
}

/// The speed nodes of the tables.
pub fn speed_nodes(req: &TableRequest) -> Vec<f64> {
    node_grid(req.speed_min_m_s * 0.97, req.speed_max_m_s * 1.03, 3)
}

/// Tr \[receiver\]\[band\] of a passage in a tube.
pub type TransferFn<'a> = dyn FnMut(usize, &PassageOptions) -> Result<Vec<Vec<f64>>> + 'a;

/// Builds the tables; `transfer(tube, opts)` returns Tr \[receiver\]\[band\] for a passage.
pub fn build(
    site: &Site,
    req: &TableRequest,
    transfer: &mut TransferFn<'_>,
    progress: bool,
) -> Result<Tables> {
    let ms = site.model()?;
    let variant = variant_of(ms, &req.variant)?;
    let (lo, hi) = band_range(req.band_lo_hz, req.band_hi_hz)
        .ok_or_else(|| anyhow!("bands {}–{} Hz are not nominal", req.band_lo_hz, req.band_hi_hz))?;
    let bl: Vec<BandInfo> = bands(lo, hi)
        .iter()
        .map(|b| BandInfo { nominal_hz: b.nominal_hz, center_hz: b.center_hz })
        .collect();
    let nb = bl.len();
    let opts = |v: f64| PassageOptions {
        speed_m_s: Some(v),
        band_lo_hz: req.band_lo_hz,
        band_hi_hz: req.band_hi_hz,
        lines_per_band: req.lines_per_band.max(1),
        include_static_loads: false,
        ..PassageOptions::default()
    };
    let fst0 = match variant {
        TrackVariant::Fst(id) => {
            ms.fst_variant(id).map(|v| v.isolator_damping_n_s_m).unwrap_or(0.0)
        }
        TrackVariant::Ordinary => ms.fst.first().map(|v| v.isolator_damping_n_s_m).unwrap_or(0.0),
    };
    let cr0 = ms.track.fastener_damping_n_s_m;
    let axis = |free: bool, c0: f64| {
        if free && c0 > 0.0 {
            vec![(c0 / 2.0).ln(), c0.ln(), (2.0 * c0).ln()]
        } else {
            vec![c0.max(1e-9).ln()]
        }
    };
    let lf = axis(req.free_fst && matches!(variant, TrackVariant::Fst(_)), fst0);
    let lr = axis(req.free_fastener, cr0);
    let speeds = speed_nodes(req);
    let mut src = Vec::with_capacity(speeds.len() * lf.len() * lr.len() * nb);
    let total = speeds.len() * lf.len() * lr.len();
    let mut done = 0;
    for &v in &speeds {
        for &a in &lf {
            for &b in &lr {
                let mut s = ms.clone();
                if let TrackVariant::Fst(id) = variant {
                    if let Some(f) = s.fst.iter_mut().find(|f| f.id == id) {
                        f.isolator_damping_n_s_m = a.exp();
                    }
                }
                s.track.fastener_damping_n_s_m = b.exp();
                let t = source_term_swept(&s, variant, &opts(v), &SweptOptions::default())
                    .with_context(|| format!("source term at {v:.2} m/s"))?;
                if t.transfer_db.len() != nb {
                    return Err(anyhow!("source term: {} bands for {nb}", t.transfer_db.len()));
                }
                src.extend_from_slice(&t.transfer_db);
                done += 1;
                if progress {
                    eprintln!("calibrate: source term {done}/{total} ({v:.2} m/s)");
                }
            }
        }
    }
    let source = GridTable::new(vec![speeds.clone(), lf, lr], nb, src)?;
    let lv = node_grid(speeds[0].ln(), speeds[speeds.len() - 1].ln(), 41);
    let mut base = Vec::with_capacity(lv.len() * nb);
    for &l in &lv {
        let irr =
            irregularity_levels(ms, &opts(l.exp())).context("site irregularity band levels")?;
        base.extend(irr.iter().map(|(_, x)| *x));
    }
    let base_roughness = GridTable::new(vec![lv], nb, base)?;
    let tv = vec![speeds[0], speeds[speeds.len() - 1]];
    let nr = req.receivers_x_m.len();
    let n_seeds = req.ensemble_seeds.max(1);
    // per speed node: T_b at nominal damping (the site's seed) and Σ_s 10^{R_s/10} per tube
    let mut tables = vec![Vec::new(); req.tube_x_m.len()];
    for &v in &tv {
        let t0 = source_term_swept(ms, variant, &opts(v), &SweptOptions::default())
            .with_context(|| format!("source term at {v:.2} m/s"))?;
        let mut power = vec![vec![0.0; nr * nb]; req.tube_x_m.len()];
        for k in 0..n_seeds {
            let seed = ensemble_seed(ms.irregularity.seed, k);
            let o = PassageOptions { seed: Some(seed), ..opts(v) };
            let ts = source_term_swept(ms, variant, &o, &SweptOptions::default())
                .with_context(|| format!("source term at {v:.2} m/s, seed {seed}"))?;
            for (tube, acc) in power.iter_mut().enumerate() {
                if progress {
                    eprintln!(
                        "calibrate: transfer tube {tube} at {v:.2} m/s, realisation {}/{n_seeds}",
                        k + 1
                    );
                }
                let t =
                    transfer(tube, &PassageOptions { include_static_loads: true, ..o.clone() })?;
                if t.len() != nr || t.iter().any(|r| r.len() != nb) {
                    return Err(anyhow!(
                        "transfer for tube {tube}: shape does not match {nr} receivers × {nb} bands"
                    ));
                }
                for (j, row) in t.iter().enumerate() {
                    for (b, tr) in row.iter().enumerate() {
                        acc[j * nb + b] += 10f64.powf((ts.transfer_db[b] + tr) / 10.0);
                    }
                }
            }
        }
        for (tube, acc) in power.iter().enumerate() {
            for (i, p) in acc.iter().enumerate() {
                let mean_db = 10.0 * (p / n_seeds as f64).max(1e-300).log10();
                tables[tube].push(mean_db - t0.transfer_db[i % nb]);
            }
        }
    }
    let tables = tables
        .into_iter()
        .map(|vals| GridTable::new(vec![tv.clone()], nr * nb, vals))
        .collect::<Result<Vec<_>, _>>()?;
    let depth = ms.tunnel.axis_depth_m();
    let (c, eta0) = path_constants(ms, depth);
    Ok(Tables {
        receiver_ids: req.receivers_x_m.iter().map(|x| format!("x={x}m")).collect(),
        receivers_x_m: req.receivers_x_m.clone(),
        distance_m: req
            .tube_x_m
            .iter()
            .map(|t| {
                req.receivers_x_m.iter().map(|x| ((x - t).powi(2) + depth * depth).sqrt()).collect()
            })
            .collect(),
        bands: bl,
        c_m_s: c,
        eta0,
        source,
        fst_damping0: fst0,
        fastener_damping0: cr0,
        base_roughness,
        transfer: tables,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn req(lines_per_band: usize) -> TableRequest {
        TableRequest {
            variant: "ordinary".into(),
            band_lo_hz: 1.0,
            band_hi_hz: 50.0,
            speed_min_m_s: 14.0,
            speed_max_m_s: 16.0,
            free_fst: false,
            free_fastener: false,
            receivers_x_m: vec![36.0],
            tube_x_m: vec![0.0],
            ensemble_seeds: DEFAULT_ENSEMBLE_SEEDS,
            lines_per_band,
        }
    }

    #[test]
    fn one_line_per_band_keeps_the_cache_key_of_older_tables() {
        // the key is the request's JSON: the field must be absent at 1, present otherwise
        let one = serde_json::to_string(&req(1)).unwrap_or_default();
        assert!(!one.contains("lines_per_band"), "{one}");
        assert!(one.ends_with("\"ensemble_seeds\":24}"), "{one}");
        let three = serde_json::to_string(&req(3)).unwrap_or_default();
        assert!(three.contains("\"lines_per_band\":3"), "{three}");
    }
}
