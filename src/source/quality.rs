//! Data-quality checks of one sensor's blocks, before any analysis.
//!
//! This file owns what counts as a data problem and how it is reported: gaps and overlaps of
//! `first_sample_index` between consecutive blocks, a time stamp that disagrees with the index
//! (a clock jump of more than 1.5 sample intervals while the index is contiguous), a change of
//! the sample rate, NaN/Inf samples (count and first sample), and the block flags (clipping,
//! clock not synchronised, self-test failure, irregular sampling). Issues are reported with the
//! time and sample index where they start ([`QualityReport`], serialisable, sorted by sensor id),
//! never silently passed on: [`clean_segments`] tells the analyser which contiguous runs of
//! blocks are free of them, so it analyses only those (or refuses). Granularity is the block: a
//! block with one NaN or one flag is excluded whole.

use crate::sample::{
    SampleBlock, FLAG_CLIPPING, FLAG_CLOCK_UNSYNCED, FLAG_IRREGULAR_SAMPLING, FLAG_SELFTEST_FAIL,
};
use crate::units::TimestampNs;
use serde::Serialize;
use std::ops::Range;

/// Kind of a data-quality issue.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IssueKind {
    /// `count` samples missing before this block.
    Gap,
    /// This block repeats `count` samples of the previous one.
    Overlap,
    /// Contiguous index but the stamp is off by more than 1.5 sample intervals.
    TimestampJump,
    /// The sample rate differs from the previous block's.
    RateChange,
    /// `count` NaN or infinite samples in this block (first at `sample_index`).
    NonFinite,
    Clipping,
    ClockUnsynced,
    SelftestFail,
    IrregularSampling,
    /// The block violates the shape invariants.
    BadShape,
}

/// One issue.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QualityIssue {
    pub kind: IssueKind,
    /// Where it starts: time (ns since the epoch), its UTC rendering and the sample index.
    pub t: TimestampNs,
    pub t_utc: String,
    pub sample_index: u64,
    /// Index of the block in the series.
    pub block: usize,
    /// Samples concerned (missing, overlapping, non-finite, or the block length for flags).
    pub count: u64,
    pub detail: String,
}

/// The quality of one sensor's series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QualityReport {
    pub sensor_id: String,
    pub blocks: usize,
    pub samples: u64,
    pub start: Option<TimestampNs>,
    pub end: Option<TimestampNs>,
    pub non_finite_samples: u64,
    pub issues: Vec<QualityIssue>,
}

impl QualityReport {
    /// No issue at all.
    pub fn is_clean(&self) -> bool {
        self.issues.is_empty()
    }
}

/// A run of consecutive, contiguous blocks without issues.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CleanSegment {
    /// Indices into the block slice.
    pub blocks: Range<usize>,
    /// Sample indices covered (end exclusive).
    pub first_sample_index: u64,
    pub end_sample_index: u64,
    pub t0: TimestampNs,
    pub sample_rate_hz: f64,
}

impl CleanSegment {
    pub fn samples(&self) -> u64 {
        self.end_sample_index - self.first_sample_index
    }
}

fn flag_issues(b: &SampleBlock) -> Vec<(IssueKind, &'static str)> {
    let mut v = vec![];
    for (bit, kind, what) in [
        (FLAG_CLIPPING, IssueKind::Clipping, "sensor/DAQ reported clipping"),
        (FLAG_CLOCK_UNSYNCED, IssueKind::ClockUnsynced, "acquisition clock not synchronised"),
        (FLAG_SELFTEST_FAIL, IssueKind::SelftestFail, "sensor self-test failed"),
        (FLAG_IRREGULAR_SAMPLING, IssueKind::IrregularSampling, "irregular sampling (jitter)"),
    ] {
        if b.flags & bit != 0 {
            v.push((kind, what));
        }
    }
    v
}

/// Issues of block `i` given the previous block.
fn block_issues(i: usize, prev: Option<&SampleBlock>, b: &SampleBlock) -> Vec<QualityIssue> {
    let mut out = vec![];
    let mk = |kind, t: TimestampNs, idx, count, detail: String| QualityIssue {
        kind,
        t,
        t_utc: t.to_utc_string(),
        sample_index: idx,
        block: i,
        count,
        detail,
    };
    if let Err(e) = b.validate_shape() {
        out.push(mk(
            IssueKind::BadShape,
            b.t0,
            b.first_sample_index,
            b.len() as u64,
            e.to_string(),
        ));
    }
    if let Some(p) = prev {
        let end = p.first_sample_index + p.len() as u64;
        if b.first_sample_index > end {
            let n = b.first_sample_index - end;
            out.push(mk(
                IssueKind::Gap,
                p.t0.add_seconds(p.duration_s()),
                end,
                n,
                format!("{n} samples missing (index {end} to {})", b.first_sample_index),
            ));
        } else if b.first_sample_index < end {
            let n = end - b.first_sample_index;
            out.push(mk(
                IssueKind::Overlap,
                b.t0,
                b.first_sample_index,
                n,
                format!(
                    "{n} samples repeated (block starts at index {}, previous ends at {end})",
                    b.first_sample_index
                ),
            ));
        } else if p.sample_rate_hz > 0.0 {
            let expect = p.t0.add_seconds(p.duration_s());
            let off = b.t0.seconds_since(expect);
            if off.abs() > 1.5 / p.sample_rate_hz {
                out.push(mk(
                    IssueKind::TimestampJump,
                    b.t0,
                    b.first_sample_index,
                    0,
                    format!("stamp is {off:+.6} s off the time implied by the contiguous index"),
                ));
            }
        }
        if p.sample_rate_hz != b.sample_rate_hz {
            out.push(mk(
                IssueKind::RateChange,
                b.t0,
                b.first_sample_index,
                0,
                format!("rate changes from {} Hz to {} Hz", p.sample_rate_hz, b.sample_rate_hz),
            ));
        }
    }
    let mut bad = 0u64;
    let mut first: Option<usize> = None;
    for a in [&b.x, &b.y, &b.z] {
        for (k, v) in a.iter().enumerate() {
            if !v.is_finite() {
                bad += 1;
                first = Some(first.map_or(k, |f| f.min(k)));
            }
        }
    }
    if let Some(k) = first {
        let t = if b.sample_rate_hz > 0.0 {
            b.t0.add_seconds(k as f64 / b.sample_rate_hz)
        } else {
            b.t0
        };
        out.push(mk(
            IssueKind::NonFinite,
            t,
            b.first_sample_index + k as u64,
            bad,
            format!("{bad} NaN/Inf values, first at sample {k} of the block"),
        ));
    }
    for (kind, what) in flag_issues(b) {
        out.push(mk(kind, b.t0, b.first_sample_index, b.len() as u64, what.to_string()));
    }
    out
}

/// Checks one sensor's blocks (in series order).
pub fn check_series(sensor_id: &str, blocks: &[SampleBlock]) -> QualityReport {
    let mut issues = vec![];
    for (i, b) in blocks.iter().enumerate() {
        issues.extend(block_issues(i, i.checked_sub(1).map(|j| &blocks[j]), b));
    }
    let non_finite =
        issues.iter().filter(|i| i.kind == IssueKind::NonFinite).map(|i| i.count).sum();
    QualityReport {
        sensor_id: sensor_id.to_string(),
        blocks: blocks.len(),
        samples: blocks.iter().map(|b| b.len() as u64).sum(),
        start: blocks.first().map(|b| b.t0),
        end: blocks.last().map(|b| b.t0.add_seconds(b.duration_s())),
        non_finite_samples: non_finite,
        issues,
    }
}

/// Checks every series of a recording; the reports are sorted by sensor id.
pub fn check_recording(rec: &super::mcap_read::Recording) -> Vec<QualityReport> {
    let mut v: Vec<QualityReport> =
        rec.sensors.iter().map(|s| check_series(&s.sensor_id, &s.blocks)).collect();
    v.sort_by(|a, b| a.sensor_id.cmp(&b.sensor_id));
    v
}

/// Maximal runs of blocks that have no issue of their own and continue each other exactly
/// (no gap, overlap, time jump or rate change between them). Only these may be analysed.
pub fn clean_segments(blocks: &[SampleBlock]) -> Vec<CleanSegment> {
    let mut out: Vec<CleanSegment> = vec![];
    let mut open: Option<CleanSegment> = None;
    for (i, b) in blocks.iter().enumerate() {
        let prev = i.checked_sub(1).map(|j| &blocks[j]);
        let issues = block_issues(i, prev, b);
        let own_bad = issues.iter().any(|x| {
            !matches!(
                x.kind,
                IssueKind::Gap
                    | IssueKind::Overlap
                    | IssueKind::TimestampJump
                    | IssueKind::RateChange
            )
        });
        let breaks = issues.iter().any(|x| {
            matches!(
                x.kind,
                IssueKind::Gap
                    | IssueKind::Overlap
                    | IssueKind::TimestampJump
                    | IssueKind::RateChange
            )
        });
        if own_bad || b.is_empty() {
            out.extend(open.take());
            continue;
        }
        match open.as_mut() {
            Some(seg) if !breaks && seg.blocks.end == i => {
                seg.blocks.end = i + 1;
                seg.end_sample_index = b.first_sample_index + b.len() as u64;
            }
            _ => {
                out.extend(open.take());
                open = Some(CleanSegment {
                    blocks: i..i + 1,
                    first_sample_index: b.first_sample_index,
                    end_sample_index: b.first_sample_index + b.len() as u64,
                    t0: b.t0,
                    sample_rate_hz: b.sample_rate_hz,
                });
            }
        }
    }
    out.extend(open);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blk(first: u64, n: usize, t0_ms: i64) -> SampleBlock {
        SampleBlock {
            sensor_id: "s".into(),
            channel: "c".into(),
            t0: TimestampNs(t0_ms * 1_000_000),
            sample_rate_hz: 100.0,
            first_sample_index: first,
            x: vec![0.0; n],
            y: vec![],
            z: vec![1.0; n],
            flags: 0,
        }
    }

    #[test]
    fn detects_each_issue_and_segments_around_them() {
        let mut b = vec![
            blk(0, 100, 0),
            blk(100, 100, 1000),
            blk(210, 100, 2100), // gap of 10
            blk(300, 100, 3000), // overlap of 10
            blk(400, 100, 4000),
            blk(500, 100, 5000),
            blk(600, 100, 6500), // time jump
        ];
        b[4].z[7] = f32::NAN;
        b[4].x[9] = f32::INFINITY;
        b[5].flags = FLAG_CLIPPING | FLAG_CLOCK_UNSYNCED;
        let r = check_series("s", &b);
        let kinds: Vec<IssueKind> = r.issues.iter().map(|i| i.kind).collect();
        assert_eq!(
            kinds,
            vec![
                IssueKind::Gap,
                IssueKind::Overlap,
                IssueKind::NonFinite,
                IssueKind::Clipping,
                IssueKind::ClockUnsynced,
                IssueKind::TimestampJump
            ]
        );
        assert_eq!((r.issues[0].count, r.issues[0].sample_index), (10, 200));
        assert_eq!(r.issues[0].t, TimestampNs(2_000_000_000));
        assert_eq!((r.issues[2].count, r.issues[2].sample_index), (2, 407));
        assert_eq!(r.non_finite_samples, 2);
        let segs = clean_segments(&b);
        let ranges: Vec<Range<usize>> = segs.iter().map(|s| s.blocks.clone()).collect();
        assert_eq!(ranges, vec![0..2, 2..3, 3..4, 6..7]);
        assert_eq!(segs[0].samples(), 200);
        assert!(serde_json::to_string(&r).unwrap().contains("\"kind\":\"gap\""));
    }

    #[test]
    fn clean_series_is_one_segment() {
        let b: Vec<SampleBlock> = (0..5).map(|i| blk(i * 100, 100, i as i64 * 1000)).collect();
        assert!(check_series("s", &b).is_clean());
        assert_eq!(clean_segments(&b).len(), 1);
    }
}
