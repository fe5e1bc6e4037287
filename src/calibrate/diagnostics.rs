//! Posterior covariance, correlations, the condition number of the Fisher information and the
//! identifiability warnings (ground-and-piles §5.3).
//!
//! * Posterior covariance (internal coordinates): C = (JᵀWJ + P⁻¹)⁻¹, P = diag(prior std²), W
//!   the marginalised weights of `normal` (so the per-passage offsets are already integrated
//!   out under their prior).
//! * cond(JᵀWJ) is computed on the data part only, scaled by the prior standard deviations
//!   (F̃ = S·JᵀWJ·S, S = diag(σ_prior)) so parameters in dB and in ln units compare; it is
//!   capped at 1e16 (= singular).
//! * Warnings: cond > `cond_limit` names the parameters of the weakest direction (the
//!   eigenvector of F̃'s smallest eigenvalue, components ≥ 0.25): they are **confounded**, and
//!   the setup is reported as not identifiable; any posterior correlation |ρ| > `corr_limit`
//!   names the pair; a parameter whose posterior std exceeds `uninformed_ratio` × its prior
//!   std is reported as not informed by the data (its estimate is the prior).

use super::params::ParamSet;
use super::symmetric::{sym_eigen, sym_inverse};
use super::CalibError;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Thresholds of the identifiability checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticsOptions {
    pub cond_limit: f64,
    pub corr_limit: f64,
    pub uninformed_ratio: f64,
}

impl Default for DiagnosticsOptions {
    fn default() -> Self {
        DiagnosticsOptions { cond_limit: 1e6, corr_limit: 0.95, uninformed_ratio: 0.7 }
    }
}

/// The diagnostics of a fit (or of a filter state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// Posterior covariance in internal coordinates, n×n (written row-major).
    #[serde(with = "super::row_major")]
    pub covariance: DMatrix<f64>,
    /// Posterior std, internal coordinates.
    pub std_internal: Vec<f64>,
    /// Posterior correlation matrix, n×n (written row-major).
    #[serde(with = "super::row_major")]
    pub correlation: DMatrix<f64>,
    /// cond of the prior-scaled data Fisher information (≤ 1e16).
    pub condition_number: f64,
    /// False when confounded parameters were found (cond or correlation).
    pub identifiable: bool,
    /// Groups of confounded parameters, by name.
    pub confounded: Vec<Vec<String>>,
    /// Parameters the data do not inform.
    pub uninformed: Vec<String>,
    /// Human-readable warnings, in the order found.
    pub warnings: Vec<String>,
}

/// Diagnoses a problem from the data part of the normal matrix `h_data` (n×n).
pub fn diagnose(
    params: &ParamSet,
    h_data: &DMatrix<f64>,
    opts: &DiagnosticsOptions,
) -> Result<Diagnostics, CalibError> {
    let n = params.len();
    let s: Vec<f64> = params.params.iter().map(|p| p.prior_std).collect();
    let mut post = h_data.clone();
    for i in 0..n {
        post[(i, i)] += 1.0 / (s[i] * s[i]);
    }
    let cov = sym_inverse(&post, 1e-300)?;
    let std: Vec<f64> = (0..n).map(|i| cov[(i, i)].max(0.0).sqrt()).collect();
    let corr = DMatrix::from_fn(n, n, |i, j| {
        let d = std[i] * std[j];
        if d > 0.0 {
            cov[(i, j)] / d
        } else {
            0.0
        }
    });
    let prior_std = DMatrix::from_diagonal(&DVector::from_column_slice(&s));
    let scaled = &prior_std * h_data * &prior_std;
    let (vals, vecs) =
        if n > 0 { sym_eigen(&scaled)? } else { (DVector::zeros(0), DMatrix::zeros(0, 0)) };
    let top = vals.iter().next_back().copied().unwrap_or(0.0);
    let low = vals.iter().next().copied().unwrap_or(0.0);
    let condition_number = if top <= 0.0 { 1e16 } else { (top / low.max(top * 1e-16)).min(1e16) };
    let mut warnings = Vec::new();
    let mut confounded = Vec::new();
    let names: Vec<&str> = params.params.iter().map(|p| p.name.as_str()).collect();
    if n > 0 && condition_number > opts.cond_limit {
        let mut comps: Vec<(usize, f64)> =
            (0..n).map(|i| (i, vecs[(i, 0)])).filter(|(_, v)| v.abs() >= 0.25).collect();
        comps.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
        let group: Vec<String> = comps.iter().map(|(i, _)| names[*i].to_string()).collect();
        let combo: Vec<String> =
            comps.iter().map(|(i, v)| format!("{v:+.2}·{}", names[*i])).collect();
        warnings.push(format!(
            "not identifiable: cond(JᵀWJ) = {condition_number:.3e} > {:.0e}; the data do not separate {} (weakest direction {})",
            opts.cond_limit,
            group.join(", "),
            combo.join(" ")
        ));
        confounded.push(group);
    }
    for i in 0..n {
        for j in (i + 1)..n {
            let r = corr[(i, j)];
            if r.abs() > opts.corr_limit {
                warnings.push(format!(
                    "confounded: {} and {} have posterior correlation {r:+.3}",
                    names[i], names[j]
                ));
                let pair = vec![names[i].to_string(), names[j].to_string()];
                if !confounded.iter().any(|g| pair.iter().all(|p| g.contains(p))) {
                    confounded.push(pair);
                }
            }
        }
    }
    let mut uninformed = Vec::new();
    for i in 0..n {
        if std[i] > opts.uninformed_ratio * s[i] {
            uninformed.push(names[i].to_string());
            warnings.push(format!(
                "{}: posterior std {:.3} is {:.0} % of the prior's {:.3}: the data barely inform it (estimate ≈ prior)",
                names[i],
                std[i],
                100.0 * std[i] / s[i],
                s[i]
            ));
        }
    }
    Ok(Diagnostics {
        covariance: cov,
        std_internal: std,
        correlation: corr,
        condition_number,
        identifiable: confounded.is_empty(),
        confounded,
        uninformed,
        warnings,
    })
}
