//! From a sensor's decoded blocks to what may be analysed: the clean contiguous runs of one axis
//! (as provided by `source::quality::clean_segments`), and the quality issues in report form.
//!
//! Invariant 4 of the crate lives here for the CLI: only samples inside clean segments reach
//! `dsp`/`detect`; everything else is listed, with the seconds it removes from the analysis.

use crate::doc;
use crate::sample::Axis;
use crate::source::mcap_read::SensorSeries;
use crate::source::quality::{check_series, clean_segments};
use crate::units::TimestampNs;

/// A clean contiguous run of one axis, scaled to m/s².
#[derive(Debug, Clone)]
pub struct AxisSegment {
    /// Time of the first sample.
    pub t0: TimestampNs,
    pub fs: f64,
    pub first_sample_index: u64,
    pub x: Vec<f32>,
}

/// The clean segments of `axis`, each concatenated and multiplied by `scale` (the site's factor
/// to m/s²; 1.0 for recordings already in SI).
pub fn axis_segments(series: &SensorSeries, axis: Axis, scale: f64) -> Vec<AxisSegment> {
    clean_segments(&series.blocks)
        .into_iter()
        .map(|seg| {
            let blocks = &series.blocks[seg.blocks.clone()];
            let mut x = Vec::with_capacity(seg.samples() as usize);
            for b in blocks {
                let a = b.axis(axis);
                if scale == 1.0 {
                    x.extend_from_slice(a);
                } else {
                    x.extend(a.iter().map(|v| (f64::from(*v) * scale) as f32));
                }
            }
            AxisSegment {
                t0: seg.t0,
                fs: seg.sample_rate_hz,
                first_sample_index: seg.first_sample_index,
                x,
            }
        })
        .filter(|s| !s.x.is_empty())
        .collect()
}

/// Quality issues of a series relative to `origin`, and the seconds excluded from analysis
/// (samples of blocks outside every clean segment).
pub fn quality_issues(series: &SensorSeries, origin: TimestampNs) -> (Vec<doc::QualityIssue>, f64) {
    let rep = check_series(&series.sensor_id, &series.blocks);
    let issues = rep
        .issues
        .iter()
        .map(|q| doc::QualityIssue {
            kind: serde_json::to_value(q.kind)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_else(|| format!("{:?}", q.kind)),
            at_s: q.t.seconds_since(origin),
            detail: q.detail.clone(),
        })
        .collect();
    let total: usize = series.blocks.iter().map(|b| b.len()).sum();
    let clean: u64 = clean_segments(&series.blocks).iter().map(|s| s.samples()).sum();
    let fs = series.blocks.first().map(|b| b.sample_rate_hz).unwrap_or(1.0);
    let excluded = (total as f64 - clean as f64).max(0.0) / fs;
    (issues, excluded)
}
