//! The rows of the system-health history (SQLite `health`) for the per-block conditions
//! (gap, NaN, clipping, clock flag): one row when a condition starts on a sensor, then at most
//! one row per `every_s` of data time while it goes on (carrying the samples and blocks counted
//! since the previous row), and a closing row when it clears with what was counted since the
//! last row. A sensor clipping for hours writes one row a minute instead of one per block; the
//! alert engine still sees every block. Pure bookkeeping: no IO, no clock (data time only).
//!
//! # Health rows
//!
//! The `health` table gets one row when a block condition (gap, NaN, clipping, clock) starts on a
//! sensor, then at most one a minute of data time while it goes on, with the samples and blocks
//! counted since the previous row, and a closing row: an hour of clipping at 8 blocks/s writes
//! 61 rows instead of 28 800.

use super::rows::HealthRow;
use crate::alert::HealthCondition;
use std::collections::BTreeMap;

/// Data time between two rows of one ongoing condition, s: a minute keeps a day of continuous
/// clipping at 1440 rows per sensor, and the start of every episode to the block.
pub const HEALTH_ROW_EVERY_S: f64 = 60.0;

#[derive(Debug, Clone)]
struct Episode {
    last_row_ns: i64,
    last_at_ns: i64,
    samples: u64,
    blocks: u64,
    detail: String,
}

/// The open episodes, by (sensor, condition).
#[derive(Debug, Clone)]
pub struct HealthLog {
    every_ns: i64,
    open: BTreeMap<(String, HealthCondition), Episode>,
}

impl HealthLog {
    pub fn new(every_s: f64) -> HealthLog {
        HealthLog { every_ns: (every_s.max(0.0) * 1e9) as i64, open: BTreeMap::new() }
    }

    /// One block's finding for `condition` on `sensor` (block start `at_ns`, `count` affected
    /// samples); returns the row to write, if any.
    pub fn finding(
        &mut self,
        sensor: &str,
        condition: HealthCondition,
        active: bool,
        at_ns: i64,
        count: u64,
        detail: &str,
    ) -> Option<HealthRow> {
        let key = (sensor.to_string(), condition);
        let row = |at_ns: i64, count: u64, detail: String| HealthRow {
            sensor: sensor.to_string(),
            condition,
            at_ns,
            count,
            detail,
        };
        if !active {
            let ep = self.open.remove(&key)?;
            return (ep.blocks > 0).then(|| {
                row(
                    ep.last_at_ns,
                    ep.samples,
                    format!(
                        "cleared; {} more block(s) since the last row; {}",
                        ep.blocks, ep.detail
                    ),
                )
            });
        }
        match self.open.get_mut(&key) {
            None => {
                self.open.insert(
                    key,
                    Episode {
                        last_row_ns: at_ns,
                        last_at_ns: at_ns,
                        samples: 0,
                        blocks: 0,
                        detail: String::new(),
                    },
                );
                Some(row(at_ns, count, detail.to_string()))
            }
            Some(ep) => {
                ep.samples += count;
                ep.blocks += 1;
                ep.last_at_ns = at_ns;
                ep.detail = detail.to_string();
                if at_ns - ep.last_row_ns < self.every_ns {
                    return None;
                }
                let out = row(
                    at_ns,
                    ep.samples,
                    format!("continuing; {} more block(s) since the last row; {detail}", ep.blocks),
                );
                ep.last_row_ns = at_ns;
                ep.samples = 0;
                ep.blocks = 0;
                Some(out)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const S: i64 = 1_000_000_000;

    #[test]
    fn an_hour_of_clipping_writes_a_row_a_minute_and_one_at_the_end() {
        let mut log = HealthLog::new(HEALTH_ROW_EVERY_S);
        // 8 blocks per second (128 samples at 1024 Hz) clipped for an hour, 3 samples each
        let mut rows = Vec::new();
        let blocks = 8 * 3600;
        for k in 0..blocks {
            let at = k as i64 * S / 8;
            rows.extend(log.finding(
                "s1",
                HealthCondition::Clipping,
                true,
                at,
                3,
                "3 clipped samples",
            ));
        }
        rows.extend(log.finding(
            "s1",
            HealthCondition::Clipping,
            false,
            blocks as i64 * S / 8,
            0,
            "",
        ));
        // one at the start, one per minute after it (60 of them), the closing one
        assert_eq!(rows.len(), 1 + 59 + 1, "{:?}", &rows[..3]);
        assert_eq!(rows[0].at_ns, 0);
        assert_eq!(rows[1].at_ns, 60 * S);
        assert!(rows[1].detail.starts_with("continuing; 480 more block(s)"), "{}", rows[1].detail);
        assert!(rows.last().unwrap().detail.starts_with("cleared;"));
        // no sample is lost from the counts
        assert_eq!(rows.iter().map(|r| r.count).sum::<u64>(), 3 * blocks as u64);
        // other sensors and conditions are independent, and a new episode starts anew
        assert!(log.finding("s2", HealthCondition::Clipping, true, 0, 1, "x").is_some());
        assert!(log.finding("s1", HealthCondition::NonFinite, true, 0, 1, "x").is_some());
        assert!(log.finding("s1", HealthCondition::Clipping, true, 4000 * S, 1, "x").is_some());
    }

    #[test]
    fn a_single_bad_block_writes_one_row() {
        let mut log = HealthLog::new(HEALTH_ROW_EVERY_S);
        assert!(log.finding("s1", HealthCondition::Gap, false, 0, 0, "").is_none());
        let r = log
            .finding("s1", HealthCondition::Gap, true, 5 * S, 512, "512 samples missing")
            .unwrap();
        assert_eq!((r.at_ns, r.count, r.detail.as_str()), (5 * S, 512, "512 samples missing"));
        assert!(log.finding("s1", HealthCondition::Gap, false, 6 * S, 0, "").is_none());
    }
}
