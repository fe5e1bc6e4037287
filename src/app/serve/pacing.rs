//! Replay pacing: when a block with log time `t` may be released, given a speed factor. Pure
//! (the caller passes the current instant), so it is tested under tokio's paused clock.
//!
//! The first block anchors data time to the current instant; block `t` is due at
//! anchor_instant + (t − anchor_t)/speed. A step back in data time (a new file starting earlier)
//! re-anchors; so does a jump forward of more than [`MAX_WAIT`] × speed (a long pause in the
//! recording is not waited out).

use crate::units::TimestampNs;
use std::time::Duration;
use tokio::time::Instant;

/// Longest wait for one block; a longer gap in the data is skipped by re-anchoring.
pub const MAX_WAIT: Duration = Duration::from_secs(60);

/// The pacer of one replay source.
#[derive(Debug, Clone)]
pub struct Pacer {
    /// `None`: as fast as possible.
    speed: Option<f64>,
    anchor: Option<(TimestampNs, Instant)>,
}

impl Pacer {
    pub fn new(speed: Option<f64>) -> Pacer {
        Pacer { speed: speed.filter(|s| s.is_finite() && *s > 0.0), anchor: None }
    }

    /// When the block stamped `t` is due (`None`: now, no pacing).
    pub fn due(&mut self, t: TimestampNs, now: Instant) -> Option<Instant> {
        let speed = self.speed?;
        let (t0, i0) = *self.anchor.get_or_insert((t, now));
        let ahead_s = t.seconds_since(t0) / speed;
        let at = if ahead_s < 0.0 { None } else { Some(i0 + Duration::from_secs_f64(ahead_s)) };
        match at {
            Some(at) if at <= now + MAX_WAIT => Some(at),
            _ => {
                self.anchor = Some((t, now));
                Some(now)
            }
        }
    }
}
