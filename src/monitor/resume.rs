//! Where a restarted daemon resumes, per sensor: what the previous run stored (the end of its
//! last committed interval, the end of its latest stored event) and where analysis restarts
//! (an interval boundary a detector warm-up before a pass-by that was being tracked when it
//! stopped). Blocks before the restart point are skipped; blocks between the restart and the
//! resume point are re-analysed so that the pass-by is found whole, but what was stored
//! already is filtered out of their output. Pure: the points come from the store as data.
//!
//! # Restart and re-analysis
//!
//! A restarted daemon restores the alert state and skips data before the restart point: no
//! duplicate alerts. The restart point is the resume point, except when a pass-by was being
//! tracked at the last committed interval's end: then it is the latest interval boundary at
//! least a detector warm-up (5 τ = 5 s) plus the pre-roll before that pass-by's trigger (plus the
//! longest event window when continuous calibration needs the background stretch before the
//! event). The blocks between the two points are analysed again, so that the pass-by is found
//! whole, but what the previous run stored is not stored or alerted again (intervals ending at
//! or before the resume point, those blocks' health findings, events triggering before the end of
//! the last stored event; `metrovib_blocks_reanalysed_total` counts them, the start-up log line
//! `state restored` names the rewound sensors).
//!
//! Test `serve_crash::kill_9_during_a_pass_by_then_restart_finds_it_whole`: killed at 5× pacing
//! 1 s of data after the trigger of a pass-by (2 s intervals), the restart stores the same two
//! events as an uninterrupted run (trigger and start within 20 ms, end within 0.25 s, same class,
//! maximum level within 0.1 dB), the same interval count and the same alert sequence; with the
//! restart point forced to the resume point the first pass-by is lost (one event instead of two).
//! This holds for replays; a live source cannot send the past again, so a live pass-by cut by a
//! crash stays cut (its raw data is in the rolling live recording).

use super::sensor_analysis::BlockOutput;
use crate::units::TimestampNs;
use std::collections::BTreeMap;

/// What a restarted daemon knows of the previous run, per sensor (read from the store).
#[derive(Debug, Clone, Default)]
pub struct ResumePoints {
    /// End of the last committed interval, ns.
    pub resume: BTreeMap<String, i64>,
    /// Where analysis restarts, ns (≤ the resume point; absent: the resume point).
    pub restart: BTreeMap<String, i64>,
    /// End of the latest stored event, ns.
    pub event_ends: BTreeMap<String, i64>,
}

impl ResumePoints {
    /// The sensors whose replay re-analyses a stretch before its resume point (a pass-by was
    /// being tracked when the previous run stopped), with the stretch, s.
    pub fn rewound(&self) -> Vec<(&str, f64)> {
        self.restart
            .iter()
            .filter_map(|(s, t)| {
                let r = self.resume.get(s)?;
                (t < r).then(|| (s.as_str(), (r - t) as f64 / 1e9))
            })
            .collect()
    }

    /// Whether a block starting at `t0` was analysed before and is not needed again.
    pub fn skip(&self, sensor: &str, t0: TimestampNs) -> bool {
        let r = self.restart.get(sensor).or(self.resume.get(sensor));
        r.is_some_and(|r| t0.0 < *r)
    }

    /// Whether a block starting at `t0` is re-analysed (after the restart point, before the
    /// resume point): its outputs are filtered by [`ResumePoints::filter`].
    pub fn reanalysing(&self, sensor: &str, t0: TimestampNs) -> bool {
        self.resume.get(sensor).is_some_and(|r| t0.0 < *r) && !self.skip(sensor, t0)
    }

    /// Drops from `out` what the previous run already stored.
    pub fn filter(&self, sensor: &str, t0: TimestampNs, out: &mut BlockOutput) {
        if self.reanalysing(sensor, t0) {
            out.health.clear();
        }
        if let Some(r) = self.resume.get(sensor) {
            out.intervals.retain(|iv| iv.end.0 > *r);
        }
        if let Some(e) = self.event_ends.get(sensor) {
            out.events.retain(|ev| ev.trigger.0 >= *e);
        }
    }
}
