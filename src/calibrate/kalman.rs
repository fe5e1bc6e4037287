//! The recursive estimator: an extended Kalman filter on θ with a random-walk state, one
//! update per measured passage (ground-and-piles §5.5).
//!
//! * Predict: P ← P + Q, Q diagonal per passage: `q_roughness_db2` for irregularity parameters
//!   (weeks: grinding, wear), `q_soil` for the soil loss factor and `q_damping` for the track
//!   damping (seasonal; ln units²).
//! * Update: innovation ν = y − h(θ⁻) (event-window levels), S = H·P·Hᵀ + R with
//!   R = D + σ_o²·11ᵀ (the per-passage offset integrated out), K = P·Hᵀ·S⁻¹, θ⁺ = θ⁻ + K·ν
//!   (projected into the bounds), Joseph form P⁺ = (I − KH)P(I − KH)ᵀ + KRKᵀ.
//! * Gating: the passage is rejected, with its reason, when the Mahalanobis distance
//!   d² = νᵀS⁻¹ν exceeds the χ²_m quantile at `gate_probability` (Wilson–Hilferty
//!   approximation), or when its posterior offset |ô_p| exceeds `max_offset_sigma`·σ_o (a
//!   different, e.g. heavier, train: a level shift the nuisance prior does not cover).
//! * Change handling: a step in roughness would otherwise be rejected forever. After
//!   `change_after` consecutive rejections the irregularity variances are raised to (at least)
//!   their prior variances and the passage is gated again: if it passes now, a track change
//!   is assumed and it is accepted (`change_assumed`); a sensor fault or another train, which
//!   no irregularity change explains, stays rejected (reason says so).

use super::forward::{ForwardModel, PassageObs};
use super::normal::{passage_covariance, NoiseModel, Normal};
use super::params::ParamKind;
use super::symmetric::chol_solve;
use super::CalibError;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Settings of the filter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KalmanOptions {
    /// Random-walk variance per passage of each irregularity parameter, dB².
    pub q_roughness_db2: f64,
    /// Random-walk variance per passage of ln η.
    pub q_soil: f64,
    /// Random-walk variance per passage of ln(damping).
    pub q_damping: f64,
    /// Probability of the χ² gate (0.9999: one good passage in 10 000 is rejected).
    pub gate_probability: f64,
    /// Offset gate, in units of σ_o.
    pub max_offset_sigma: f64,
    /// Consecutive rejections after which a genuine change is assumed.
    pub change_after: u32,
}

impl Default for KalmanOptions {
    fn default() -> Self {
        KalmanOptions {
            q_roughness_db2: 0.01,
            q_soil: 1e-6,
            q_damping: 1e-5,
            gate_probability: 0.9999,
            max_offset_sigma: 4.0,
            change_after: 3,
        }
    }
}

/// The outcome of one update.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum UpdateOutcome {
    Accepted {
        d2: f64,
        limit: f64,
        /// RMS of the innovation after the offset, dB (the misfit drift detection watches).
        misfit_db: f64,
        offset_db: f64,
        /// True when this update followed `change_after` rejections (covariance raised).
        change_assumed: bool,
    },
    Rejected {
        d2: f64,
        limit: f64,
        offset_db: f64,
        /// As for `Accepted` (drift detection watches rejected passages too).
        misfit_db: f64,
        reason: String,
    },
}

/// The filter state.
#[derive(Debug, Clone, PartialEq)]
pub struct Kalman {
    /// State, internal coordinates.
    pub state: Vec<f64>,
    /// Covariance of the state, n×n.
    pub covariance: DMatrix<f64>,
    pub opts: KalmanOptions,
    pub consecutive_rejections: u32,
    pub accepted: u64,
    pub rejected: u64,
}

/// Upper χ²_m quantile at probability `prob` (Wilson–Hilferty; within ≈ 1 % for m ≥ 3).
pub fn chi2_quantile(m: usize, prob: f64) -> f64 {
    let z = normal_quantile(prob);
    let m = m.max(1) as f64;
    let a = 2.0 / (9.0 * m);
    m * (1.0 - a + z * a.sqrt()).powi(3)
}

/// Standard normal quantile (Acklam's rational approximation, |error| < 1.2e-9 in 0.02–0.98
/// after refinement is not needed at this use).
#[allow(clippy::excessive_precision)] // the published coefficients, verbatim
fn normal_quantile(p: f64) -> f64 {
    let p = p.clamp(1e-12, 1.0 - 1e-12);
    let a = [
        -39.696830286653757,
        220.94609842452050,
        -275.92851044696869,
        138.35775186726900,
        -30.664798066147160,
        2.5066282774592392,
    ];
    let b = [
        -54.476098798224058,
        161.58583685804089,
        -155.69897985988661,
        66.801311887719720,
        -13.280681552885721,
    ];
    let c = [
        -7.7848940024302926e-3,
        -0.32239645804113648,
        -2.4007582771618381,
        -2.5497325393437338,
        4.3746641414649902,
        2.9381639826987831,
    ];
    let d = [7.7846957090414622e-3, 0.32246712907003983, 2.4451341373271170, 3.7544086477043100];
    let q = |q: f64| {
        (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5])
            / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    };
    if p < 0.02425 {
        q((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -q((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let x = p - 0.5;
        let r = x * x;
        (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * x
            / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0)
    }
}

impl Kalman {
    /// Starts from the prior (or a snapshot: state and covariance given).
    pub fn new(
        model: &ForwardModel,
        state: Option<(Vec<f64>, DMatrix<f64>)>,
        opts: KalmanOptions,
    ) -> Kalman {
        let (u, p) = state.unwrap_or_else(|| {
            let var = model.params.params.iter().map(|par| par.prior_std * par.prior_std);
            let p =
                DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(model.n_params(), var));
            (model.params.prior_internal(), p)
        });
        Kalman {
            state: u,
            covariance: p,
            opts,
            consecutive_rejections: 0,
            accepted: 0,
            rejected: 0,
        }
    }

    fn q(&self, kind: &ParamKind) -> f64 {
        match kind {
            ParamKind::RoughnessNode { .. }
            | ParamKind::RoughnessLevel
            | ParamKind::RoughnessShortWave { .. } => self.opts.q_roughness_db2,
            ParamKind::SoilLossFactor => self.opts.q_soil,
            ParamKind::FstSpringDamping | ParamKind::FastenerDamping => self.opts.q_damping,
        }
    }

    /// One passage. Errors only on malformed input or a numerically singular S.
    pub fn update(
        &mut self,
        model: &ForwardModel,
        p: &PassageObs,
        noise: &NoiseModel,
    ) -> Result<UpdateOutcome, CalibError> {
        self.update_gated(model, p, noise, 0)
    }

    fn update_gated(
        &mut self,
        model: &ForwardModel,
        p: &PassageObs,
        noise: &NoiseModel,
        depth: u32,
    ) -> Result<UpdateOutcome, CalibError> {
        let n = model.n_params();
        let m = p.obs.len();
        if m == 0 {
            return Ok(UpdateOutcome::Rejected {
                d2: 0.0,
                limit: 0.0,
                offset_db: 0.0,
                misfit_db: 0.0,
                reason: "no usable band levels".into(),
            });
        }
        let mut pp = self.covariance.clone();
        for (k, par) in model.params.params.iter().enumerate() {
            pp[(k, k)] += self.q(&par.kind);
        }
        let mut jac = Vec::new();
        let pred = model.predict(&self.state, p, Some(&mut jac))?;
        let h = DMatrix::from_row_slice(m, n, &jac);
        let nu = nalgebra::DVector::from_iterator(
            m,
            p.obs.iter().zip(&pred).map(|(o, y)| o.level_db - y),
        );
        let loading: Vec<f64> =
            p.obs.iter().zip(&pred).map(|(o, y)| o.offset_loading(*y)).collect();
        let r = passage_covariance(p, noise, &loading);
        let s = &h * &pp * h.transpose() + &r;
        // [S⁻¹ν | S⁻¹H]
        let mut rhs = DMatrix::zeros(m, n + 1);
        rhs.set_column(0, &nu);
        rhs.columns_mut(1, n).copy_from(&h);
        let sol = chol_solve(s.clone(), &rhs).ok_or_else(|| {
            CalibError::Numerical("innovation covariance S is not positive definite".into())
        })?;
        let d2 = nu.dot(&sol.column(0));
        let limit = chi2_quantile(m, self.opts.gate_probability);
        let mut nrm = Normal::new(n);
        let fit = nrm.add(model, &self.state, p, noise, false)?;
        let offset_limit = self.opts.max_offset_sigma * noise.sigma_offset_db;
        let reason = if d2 > limit {
            let mut z: Vec<(f64, usize)> = (0..m).map(|i| (nu[i] / s[(i, i)].sqrt(), i)).collect();
            z.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
            let worst: Vec<String> = z
                .iter()
                .take(3)
                .map(|(zi, i)| {
                    let o = p.obs[*i];
                    format!(
                        "{} {} Hz {:+.1} dB ({zi:+.1}σ)",
                        model
                            .tables
                            .receiver_ids
                            .get(o.receiver)
                            .map(String::as_str)
                            .unwrap_or("?"),
                        model.tables.bands[o.band].nominal_hz,
                        nu[*i]
                    )
                })
                .collect();
            Some(format!(
                "innovation Mahalanobis d² = {d2:.1} > {limit:.1} (χ²_{m} at {}); largest: {}",
                self.opts.gate_probability,
                worst.join(", ")
            ))
        } else if fit.offset_db.abs() > offset_limit {
            Some(format!(
                "passage level offset {:+.1} dB beyond {:.1} dB ({}σ_o): a different train or load",
                fit.offset_db, offset_limit, self.opts.max_offset_sigma
            ))
        } else {
            None
        };
        if let Some(reason) = reason {
            let rejected = |reason| UpdateOutcome::Rejected {
                d2,
                limit,
                offset_db: fit.offset_db,
                misfit_db: fit.rms_db,
                reason,
            };
            if depth > 0 {
                return Ok(rejected(reason));
            }
            self.consecutive_rejections += 1;
            if self.consecutive_rejections < self.opts.change_after.max(1) {
                self.rejected += 1;
                return Ok(rejected(reason));
            }
            // A persistent change? Raise the irregularity variances to their priors and gate
            // again: a roughness step then passes, a sensor fault or another train does not.
            for (k, par) in model.params.params.iter().enumerate() {
                if matches!(
                    par.kind,
                    ParamKind::RoughnessNode { .. }
                        | ParamKind::RoughnessLevel
                        | ParamKind::RoughnessShortWave { .. }
                ) {
                    let v = par.prior_std * par.prior_std;
                    self.covariance[(k, k)] = self.covariance[(k, k)].max(v);
                }
            }
            self.consecutive_rejections = 0;
            return match self.update_gated(model, p, noise, 1)? {
                UpdateOutcome::Accepted { d2, limit, misfit_db, offset_db, .. } => {
                    Ok(UpdateOutcome::Accepted {
                        d2,
                        limit,
                        misfit_db,
                        offset_db,
                        change_assumed: true,
                    })
                }
                UpdateOutcome::Rejected { d2, limit, offset_db, misfit_db, reason: r2 } => {
                    self.rejected += 1;
                    Ok(UpdateOutcome::Rejected { d2, limit, offset_db, misfit_db, reason: format!("{reason}; still rejected with the irregularity covariance raised (no track change): {r2}") })
                }
            };
        }
        self.consecutive_rejections = 0;
        // K = P Hᵀ S⁻¹ = (S⁻¹ H P)ᵀ  (P symmetric)
        let k = (sol.columns(1, n) * &pp).transpose();
        let du = &k * &nu;
        for a in 0..n {
            self.state[a] = model.params.params[a].clamp_internal(self.state[a] + du[a]);
        }
        // Joseph form, symmetrised against rounding
        let ikh = DMatrix::identity(n, n) - &k * &h;
        let newp = &ikh * &pp * ikh.transpose() + &k * &r * k.transpose();
        let newp = (&newp + newp.transpose()) * 0.5;
        self.covariance = newp;
        self.accepted += 1;
        Ok(UpdateOutcome::Accepted {
            d2,
            limit,
            misfit_db: fit.rms_db,
            offset_db: fit.offset_db,
            change_assumed: false,
        })
    }

    /// Posterior std per parameter, internal coordinates.
    pub fn std_internal(&self) -> Vec<f64> {
        self.covariance.diagonal().iter().map(|v| v.max(0.0).sqrt()).collect()
    }
}
