//! The measurement noise model and the Gauss–Newton normal equations over passages, with the
//! per-passage nuisance offset o_p integrated out.
//!
//! Model of a passage's observations: y = h(θ) + o_p·a + e, e ~ N(0, D), D = diag(σ_b²),
//! o_p ~ N(0, σ_o²), a the offset loadings (1 for a background-free level; the train's share
//! of the mean square where the background is in the model, `Obs::offset_loading`, taken at
//! the linearisation point). Integrating o_p out gives the covariance R = D + σ_o²·aaᵀ, whose
//! inverse (Sherman–Morrison) is W = D⁻¹ − D⁻¹aaᵀD⁻¹ / (σ_o⁻² + aᵀD⁻¹a). This is exact for a
//! linear nuisance, costs O(m) per passage instead of one parameter per passage, and the
//! posterior offset is recovered as ô_p = aᵀD⁻¹(y − h) / (σ_o⁻² + aᵀD⁻¹a). The misfit reported
//! is the RMS of y − h − ô_p·a over all observations, dB.

use super::forward::{ForwardModel, PassageObs};
use super::{invalid, CalibError};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Standard deviations of the measurement model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseModel {
    /// Pass-by scatter per band, dB (ground-and-piles §5.4: typically 2–4 dB).
    pub sigma_db: Vec<f64>,
    /// Per-passage offset o_p, dB (axle load, speed effects).
    pub sigma_offset_db: f64,
}

impl NoiseModel {
    pub fn uniform(n_bands: usize, sigma_db: f64, sigma_offset_db: f64) -> NoiseModel {
        NoiseModel { sigma_db: vec![sigma_db; n_bands], sigma_offset_db }
    }
}

/// Residual summary of one passage at the linearisation point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassageFit {
    /// Posterior offset ô_p, dB.
    pub offset_db: f64,
    /// RMS of y − h − ô_p, dB.
    pub rms_db: f64,
    /// Marginalised χ² = (y − h)ᵀ W (y − h).
    pub chi2: f64,
}

/// Accumulated data part of the normal equations: H = Σ JᵀWJ, g = Σ JᵀW(h − y), χ².
#[derive(Debug, Clone, PartialEq)]
pub struct Normal {
    pub n: usize,
    /// H = Σ JᵀWJ, n×n.
    pub h: DMatrix<f64>,
    /// g = Σ JᵀW(h − y).
    pub g: DVector<f64>,
    pub chi2: f64,
    pub n_obs: usize,
    /// Σ (y − h − ô)², dB².
    pub sum_sq: f64,
}

impl Normal {
    pub fn new(n: usize) -> Normal {
        Normal {
            n,
            h: DMatrix::zeros(n, n),
            g: DVector::zeros(n),
            chi2: 0.0,
            n_obs: 0,
            sum_sq: 0.0,
        }
    }

    pub fn rms_db(&self) -> f64 {
        if self.n_obs == 0 {
            0.0
        } else {
            (self.sum_sq / self.n_obs as f64).sqrt()
        }
    }

    /// Adds one passage linearised at `u`; `with_jacobian = false` only evaluates the cost.
    pub fn add(
        &mut self,
        model: &ForwardModel,
        u: &[f64],
        p: &PassageObs,
        noise: &NoiseModel,
        with_jacobian: bool,
    ) -> Result<PassageFit, CalibError> {
        let n = self.n;
        let mut jac = Vec::new();
        let pred = model.predict(u, p, with_jacobian.then_some(&mut jac))?;
        let mut d = Vec::with_capacity(p.obs.len());
        for o in &p.obs {
            let s = *noise
                .sigma_db
                .get(o.band)
                .ok_or_else(|| invalid("noise.sigma_db", format!("no σ for band {}", o.band)))?;
            d.push(1.0 / (s * s));
        }
        let res: Vec<f64> = p.obs.iter().zip(&pred).map(|(o, h)| o.level_db - h).collect();
        let a: Vec<f64> = p.obs.iter().zip(&pred).map(|(o, h)| o.offset_loading(*h)).collect();
        // d_i·a_i: the Sherman–Morrison vector D⁻¹a
        let da: Vec<f64> = d.iter().zip(&a).map(|(di, ai)| di * ai).collect();
        let sd: f64 = da.iter().zip(&a).map(|(x, ai)| x * ai).sum();
        let denom = 1.0 / (noise.sigma_offset_db * noise.sigma_offset_db).max(1e-300) + sd;
        let sdr: f64 = da.iter().zip(&res).map(|(x, r)| x * r).sum();
        let offset = sdr / denom;
        let chi2 = d.iter().zip(&res).map(|(x, r)| x * r * r).sum::<f64>() - sdr * sdr / denom;
        let ss: f64 = res.iter().zip(&a).map(|(r, ai)| (r - ai * offset).powi(2)).sum();
        self.chi2 += chi2;
        self.sum_sq += ss;
        self.n_obs += res.len();
        if with_jacobian {
            // e = h − y = −res; W = D − (Da)(Da)ᵀ/denom (Sherman–Morrison)
            let m = res.len();
            let j = DMatrix::from_row_slice(m, n, &jac);
            let dj = DMatrix::from_fn(m, n, |i, k| d[i] * j[(i, k)]);
            let e = DVector::from_iterator(m, res.iter().map(|r| -r));
            let jda = j.transpose() * DVector::from_vec(da);
            self.h += j.transpose() * &dj - &jda * jda.transpose() / denom;
            self.g += dj.transpose() * e - jda * (-sdr / denom);
        }
        Ok(PassageFit {
            offset_db: offset,
            rms_db: if res.is_empty() { 0.0 } else { (ss / res.len() as f64).sqrt() },
            chi2,
        })
    }
}

/// The full-rank covariance R = D + σ_o²·aaᵀ of one passage's observations (m×m),
/// `loading` = a (one per observation; `Obs::offset_loading` at the predicted levels).
pub fn passage_covariance(p: &PassageObs, noise: &NoiseModel, loading: &[f64]) -> DMatrix<f64> {
    let m = p.obs.len();
    let so2 = noise.sigma_offset_db * noise.sigma_offset_db;
    let a = |i: usize| loading.get(i).copied().unwrap_or(1.0);
    let mut r = DMatrix::from_fn(m, m, |i, j| so2 * a(i) * a(j));
    for (i, o) in p.obs.iter().enumerate() {
        let s = noise.sigma_db.get(o.band).copied().unwrap_or(3.0);
        r[(i, i)] += s * s;
    }
    r
}
