//! Drift detection on the recursive estimator's history: the irregularity
//! level in a band rising by more than `rise_db` within `window_s` (the track needs grinding or
//! maintenance), and the model misfit growing by more than `misfit_rise_db` over its baseline
//! (the model no longer represents the site).
//!
//! * Irregularity rise per band = current recovered level − the minimum recovered level of the
//!   same band over the observations within the last `window_s` of data time. The first
//!   `baseline_passages` observations are the filter's warm-up (its state converging from the
//!   prior) and are not used for the irregularity rise.
//! * Misfit rise = mean misfit of the last `recent_passages` accepted passages − the mean of
//!   the first `baseline_passages` (after start or after a snapshot was loaded).
//!
//! Pure: data time comes in with every observation. Each call returns the status of every
//! band and of the misfit (active or not), so the alert engine can raise and clear.

use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Thresholds of the drift detector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriftOptions {
    pub window_s: f64,
    pub rise_db: f64,
    pub misfit_rise_db: f64,
    pub baseline_passages: usize,
    pub recent_passages: usize,
}

impl Default for DriftOptions {
    fn default() -> Self {
        DriftOptions {
            window_s: 7.0 * 86_400.0,
            rise_db: 3.0,
            misfit_rise_db: 2.0,
            baseline_passages: 10,
            recent_passages: 5,
        }
    }
}

/// What drifted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum DriftKind {
    /// The recovered irregularity level in a band (nominal Hz, at the site speed).
    Roughness { band_hz: f64 },
    /// The model misfit.
    Misfit,
}

/// The status of one drift quantity after an observation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriftAlert {
    pub kind: DriftKind,
    /// The rise, dB.
    pub rise_db: f64,
    /// Its threshold, dB.
    pub limit_db: f64,
    pub active: bool,
    pub at_ns: i64,
}

/// The detector's state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriftDetector {
    pub opts: DriftOptions,
    pub bands_hz: Vec<f64>,
    history: VecDeque<(i64, Vec<f64>)>,
    seen: usize,
    baseline: Vec<f64>,
    recent: VecDeque<f64>,
}

impl DriftDetector {
    pub fn new(opts: DriftOptions, bands_hz: Vec<f64>) -> DriftDetector {
        DriftDetector {
            opts,
            bands_hz,
            history: VecDeque::new(),
            seen: 0,
            baseline: Vec::new(),
            recent: VecDeque::new(),
        }
    }

    /// One passage: recovered irregularity per band (dB) and the misfit (dB).
    pub fn observe(&mut self, at_ns: i64, roughness_db: &[f64], misfit_db: f64) -> Vec<DriftAlert> {
        let window_ns = (self.opts.window_s * 1e9) as i64;
        self.seen += 1;
        if self.seen > self.opts.baseline_passages {
            self.history.push_back((at_ns, roughness_db.to_vec()));
        }
        while self.history.front().is_some_and(|(t, _)| *t < at_ns - window_ns) {
            self.history.pop_front();
        }
        let mut out = Vec::with_capacity(self.bands_hz.len() + 1);
        for (b, &hz) in self.bands_hz.iter().enumerate() {
            let now = roughness_db.get(b).copied().unwrap_or(f64::NAN);
            let min = self
                .history
                .iter()
                .filter_map(|(_, v)| v.get(b).copied())
                .fold(f64::INFINITY, f64::min);
            let rise = if now.is_finite() && min.is_finite() { now - min } else { 0.0 };
            out.push(DriftAlert {
                kind: DriftKind::Roughness { band_hz: hz },
                rise_db: rise,
                limit_db: self.opts.rise_db,
                active: rise > self.opts.rise_db,
                at_ns,
            });
        }
        if self.baseline.len() < self.opts.baseline_passages.max(1) {
            self.baseline.push(misfit_db);
        }
        self.recent.push_back(misfit_db);
        while self.recent.len() > self.opts.recent_passages.max(1) {
            self.recent.pop_front();
        }
        let full = self.baseline.len() >= self.opts.baseline_passages.max(1)
            && self.recent.len() >= self.opts.recent_passages.max(1);
        let mean = |v: &mut dyn Iterator<Item = &f64>| {
            let (s, c) = v.fold((0.0, 0usize), |(s, c), x| (s + x, c + 1));
            if c == 0 {
                0.0
            } else {
                s / c as f64
            }
        };
        let rise = if full {
            mean(&mut self.recent.iter()) - mean(&mut self.baseline.iter())
        } else {
            0.0
        };
        out.push(DriftAlert {
            kind: DriftKind::Misfit,
            rise_db: rise,
            limit_db: self.opts.misfit_rise_db,
            active: full && rise > self.opts.misfit_rise_db,
            at_ns,
        });
        out
    }
}
