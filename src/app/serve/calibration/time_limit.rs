//! The filter update under a time limit: the update is timed, and one that takes longer than
//! the limit is rolled back (the state before it is restored), so that a pathological passage
//! cannot make the estimator's state depend on the machine's speed.

use crate::calibrate::{CalibError, ForwardModel, Kalman, NoiseModel, PassageObs, UpdateOutcome};
use std::time::{Duration, Instant};

/// How a timed update ended.
#[derive(Debug)]
pub enum Timed {
    /// Within the limit: the filter holds the updated state.
    Done(UpdateOutcome),
    /// Over the limit: the filter holds the state from before the update.
    Overrun,
    /// The update failed: the filter holds the state from before the update.
    Failed(CalibError),
}

/// Updates `kf` with passage `p`; returns how it ended and how long the update took.
pub fn update_within(
    kf: &mut Kalman,
    model: &ForwardModel,
    p: &PassageObs,
    noise: &NoiseModel,
    limit: Duration,
) -> (Timed, Duration) {
    let before = kf.clone();
    let t0 = Instant::now();
    let outcome = kf.update(model, p, noise);
    let took = t0.elapsed();
    let timed = match outcome {
        Ok(o) if took <= limit => return (Timed::Done(o), took),
        Ok(_) => Timed::Overrun,
        Err(e) => Timed::Failed(e),
    };
    *kf = before;
    (timed, took)
}
