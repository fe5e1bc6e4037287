//! The batch MAP fit: Levenberg–Marquardt in dB over many passages (ground-and-piles §5.4,
//! §6.2), written on faer.
//!
//! Cost χ²(u) = Σ_p e_pᵀ W_p e_p + Σ_k ((u_k − u0_k)/σ_k)² (priors as pseudo-residuals), e = h − y,
//! W_p the marginalised weights (`normal`). Step: (H + μ·diag(H))·δ = −g with H = JᵀWJ + P⁻¹,
//! g = JᵀWe + P⁻¹(u − u0); Marquardt update of μ on the gain ratio ρ = actual / predicted
//! reduction (ρ > 0 accepts and μ ← μ·max(1/3, 1 − (2ρ − 1)³), else μ ← 2ν·μ); bounds by
//! projection in the internal coordinate (η = exp(p)). Stops on a relative cost change below
//! `tol_cost`, a step below `tol_step`, or `max_iters`.

use super::diagnostics::{diagnose, Diagnostics, DiagnosticsOptions};
use super::forward::{ForwardModel, PassageObs};
use super::normal::{NoiseModel, Normal, PassageFit};
use super::symmetric::chol_solve;
use super::CalibError;
use nalgebra::{DMatrix, DVector};

/// Settings of the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    pub max_iters: usize,
    pub mu0: f64,
    pub tol_cost: f64,
    pub tol_step: f64,
    pub diagnostics: DiagnosticsOptions,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            max_iters: 50,
            mu0: 1e-3,
            tol_cost: 1e-10,
            tol_step: 1e-7,
            diagnostics: DiagnosticsOptions::default(),
        }
    }
}

/// The outcome of a batch fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// Estimate, internal coordinates.
    pub u: Vec<f64>,
    /// Estimate, physical units.
    pub values: Vec<f64>,
    /// Posterior std, physical units (delta method for log parameters).
    pub std: Vec<f64>,
    pub cost: f64,
    pub iterations: usize,
    pub converged: bool,
    /// RMS of y − h − ô over all observations at the prior and at the estimate, dB.
    pub misfit_db_before: f64,
    pub misfit_db_after: f64,
    /// Per-passage posterior offsets ô_p at the estimate, dB.
    pub offsets_db: Vec<f64>,
    /// Per-band RMS residual at the estimate (None: no observation in the band), dB.
    pub band_rms_db: Vec<Option<f64>>,
    pub n_obs: usize,
    pub diagnostics: Diagnostics,
}

fn accumulate(
    model: &ForwardModel,
    u: &[f64],
    passages: &[PassageObs],
    noise: &NoiseModel,
    jac: bool,
) -> Result<(Normal, Vec<PassageFit>), CalibError> {
    let mut nrm = Normal::new(model.n_params());
    let mut fits = Vec::with_capacity(passages.len());
    for p in passages {
        fits.push(nrm.add(model, u, p, noise, jac)?);
    }
    Ok((nrm, fits))
}

fn prior_cost(model: &ForwardModel, u: &[f64], u0: &[f64]) -> f64 {
    model
        .params
        .params
        .iter()
        .zip(u.iter().zip(u0))
        .map(|(p, (a, b))| ((a - b) / p.prior_std).powi(2))
        .sum()
}

/// Fits θ to the passages, starting from `start` (internal; None: the prior means).
pub fn fit_batch(
    model: &ForwardModel,
    passages: &[PassageObs],
    noise: &NoiseModel,
    start: Option<&[f64]>,
    opts: &FitOptions,
) -> Result<FitResult, CalibError> {
    let n = model.n_params();
    let n_obs: usize = passages.iter().map(|p| p.obs.len()).sum();
    if n_obs == 0 {
        return Err(CalibError::NoData(format!(
            "{} passages without usable band levels",
            passages.len()
        )));
    }
    let u0 = model.params.prior_internal();
    let mut u: Vec<f64> = start.map(|s| s.to_vec()).unwrap_or_else(|| u0.clone());
    for (k, p) in model.params.params.iter().enumerate() {
        u[k] = p.clamp_internal(u[k]);
    }
    let prior_var: Vec<f64> =
        model.params.params.iter().map(|p| p.prior_std * p.prior_std).collect();
    let (first, _) = accumulate(model, &u0, passages, noise, false)?;
    let misfit_db_before = first.rms_db();
    let (mut nrm, _) = accumulate(model, &u, passages, noise, true)?;
    let mut cost = nrm.chi2 + prior_cost(model, &u, &u0);
    let mut mu = opts.mu0;
    let mut nu = 2.0;
    let mut converged = false;
    let mut iterations = 0;
    while iterations < opts.max_iters {
        iterations += 1;
        let mut h = nrm.h.clone();
        let mut g = nrm.g.clone();
        for k in 0..n {
            h[(k, k)] += 1.0 / prior_var[k];
            g[k] += (u[k] - u0[k]) / prior_var[k];
        }
        let mut damped = h.clone();
        for k in 0..n {
            damped[(k, k)] += mu * h[(k, k)].max(1e-12);
        }
        let neg_g = DMatrix::from_iterator(n, 1, g.iter().map(|x| -x));
        let Some(delta) = chol_solve(damped, &neg_g) else {
            mu *= 10.0;
            continue;
        };
        let trial: Vec<f64> = model
            .params
            .params
            .iter()
            .enumerate()
            .map(|(k, p)| p.clamp_internal(u[k] + delta[k]))
            .collect();
        let step = DVector::from_iterator(n, trial.iter().zip(&u).map(|(a, b)| a - b));
        let step_norm = step.norm();
        let (tn, _) = accumulate(model, &trial, passages, noise, true)?;
        let tcost = tn.chi2 + prior_cost(model, &trial, &u0);
        // predicted reduction of the quadratic model: −(2gᵀδ + δᵀHδ)
        let pred = -(2.0 * g.dot(&step) + step.dot(&(&h * &step)));
        let rho = if pred > 0.0 { (cost - tcost) / pred } else { -1.0 };
        if rho > 0.0 && tcost <= cost {
            let rel = (cost - tcost) / cost.max(1e-300);
            u = trial;
            nrm = tn;
            cost = tcost;
            mu *= (1.0f64 / 3.0).max(1.0 - (2.0 * rho - 1.0).powi(3));
            nu = 2.0;
            if rel < opts.tol_cost || step_norm < opts.tol_step {
                converged = true;
                break;
            }
        } else {
            if step_norm < opts.tol_step {
                converged = true;
                break;
            }
            mu *= nu;
            nu *= 2.0;
        }
    }
    let (last, fits) = accumulate(model, &u, passages, noise, true)?;
    let diagnostics = diagnose(&model.params, &last.h, &opts.diagnostics)?;
    let values = model.params.physical(&u);
    let std = model
        .params
        .params
        .iter()
        .enumerate()
        .map(|(k, p)| p.physical_std(u[k], diagnostics.std_internal[k]))
        .collect();
    let band_rms_db = band_rms(model, &u, passages, &fits)?;
    Ok(FitResult {
        values,
        std,
        cost,
        iterations,
        converged,
        misfit_db_before,
        misfit_db_after: last.rms_db(),
        offsets_db: fits.iter().map(|f| f.offset_db).collect(),
        band_rms_db,
        n_obs,
        diagnostics,
        u,
    })
}

fn band_rms(
    model: &ForwardModel,
    u: &[f64],
    passages: &[PassageObs],
    fits: &[PassageFit],
) -> Result<Vec<Option<f64>>, CalibError> {
    let nb = model.tables.bands.len();
    let mut ss = vec![0.0; nb];
    let mut cnt = vec![0usize; nb];
    for (p, f) in passages.iter().zip(fits) {
        let pred = model.predict(u, p, None)?;
        for (o, h) in p.obs.iter().zip(pred) {
            let r = o.level_db - h - f.offset_db;
            ss[o.band] += r * r;
            cnt[o.band] += 1;
        }
    }
    Ok(ss.iter().zip(&cnt).map(|(s, &c)| (c > 0).then(|| (s / c as f64).sqrt())).collect())
}

/// The per-band scatter estimated from a fit's residuals (ground-and-piles §5.4: "estimate it
/// from the data"), floored at `floor_db`; bands without data keep `fallback`'s σ.
pub fn estimate_noise(fit: &FitResult, fallback: &NoiseModel, floor_db: f64) -> NoiseModel {
    NoiseModel {
        sigma_db: fit
            .band_rms_db
            .iter()
            .zip(&fallback.sigma_db)
            .map(|(r, f)| r.map(|x| x.max(floor_db)).unwrap_or(*f))
            .collect(),
        sigma_offset_db: fallback.sigma_offset_db,
    }
}
