//! Assembly of single time-stamped samples (e.g. one `sensor_msgs/msg/Imu` per sample, or CSV
//! rows) into uniformly sampled [`SampleBlock`]s.
//!
//! This file owns the timing rules for such streams:
//! * **Nominal rate.** Given by the caller, or estimated as 1 / median of the first
//!   [`AssemblerConfig::rate_estimation_samples`] positive intervals; fixed for the whole stream
//!   (every block carries it), so blocks of one stream are comparable.
//! * **Blocks.** A block holds `round(block_duration_s × rate)` samples; sample *i* is taken to be
//!   at `t0 + i / rate` (no resampling). `t0` is the stamp of the block's first sample.
//! * **Gaps.** An interval longer than `gap_factor × T` (default 1.5 T) closes the block; the
//!   next block's `first_sample_index` skips `round(dt / T) − 1` samples, so the gap is visible
//!   to [`crate::source::quality`].
//! * **Overlaps.** An interval ≤ 0 (a repeated or backwards stamp) closes the block too; the next
//!   block's index steps back accordingly (`first_sample_index` ≤ previous end: an overlap).
//! * **Irregular sampling.** A block gets [`FLAG_IRREGULAR_SAMPLING`] when the standard
//!   deviation of its intervals exceeds `jitter_threshold_frac × T` (default 10 % of the nominal
//!   interval) or when any of its intervals is shorter than `(2 − gap_factor) × T` (0.5 T).
//!
//! Whole-stream timing statistics ([`TimingStats`]) are kept for reports.

use crate::sample::{SampleBlock, FLAG_IRREGULAR_SAMPLING};
use crate::units::TimestampNs;
use serde::Serialize;

/// Assembly parameters; see the file documentation for the rules.
#[derive(Debug, Clone, PartialEq)]
pub struct AssemblerConfig {
    /// Block length in seconds (default 1 s).
    pub block_duration_s: f64,
    /// Nominal rate; `None` = estimate from the median interval.
    pub nominal_rate_hz: Option<f64>,
    /// Irregular when std(intervals) > this × nominal interval (default 0.10).
    pub jitter_threshold_frac: f64,
    /// Gap when an interval > this × nominal interval (default 1.5).
    pub gap_factor: f64,
    /// Number of leading samples used to estimate the rate (default 64).
    pub rate_estimation_samples: usize,
    /// Which axes (x, y, z) carry data; absent axes give empty vectors.
    pub axes: [bool; 3],
}

impl Default for AssemblerConfig {
    fn default() -> Self {
        AssemblerConfig {
            block_duration_s: 1.0,
            nominal_rate_hz: None,
            jitter_threshold_frac: 0.10,
            gap_factor: 1.5,
            rate_estimation_samples: 64,
            axes: [true; 3],
        }
    }
}

/// Timing of a whole stream.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct TimingStats {
    /// The rate every block carries, Hz (0 if it could not be determined).
    pub nominal_rate_hz: f64,
    /// Median of the intervals used for the estimate, s.
    pub median_interval_s: f64,
    /// Mean of all regular (non-gap, positive) intervals, s.
    pub mean_interval_s: f64,
    /// Standard deviation of those intervals, s (the jitter).
    pub jitter_std_s: f64,
    /// Largest |interval − nominal interval| among them, s.
    pub max_abs_deviation_s: f64,
    /// Samples seen.
    pub samples: u64,
    /// Intervals counted in mean/std (gaps and overlaps excluded).
    pub regular_intervals: u64,
    /// Intervals > gap_factor × T.
    pub gaps: u64,
    /// Intervals ≤ 0.
    pub overlaps: u64,
    /// Blocks flagged irregular.
    pub irregular_blocks: u64,
    /// Blocks emitted.
    pub blocks: u64,
    /// Samples that could not be assembled (fewer than 2 samples: no rate).
    pub unassembled_samples: u64,
    /// First and last stamp seen.
    pub first_stamp: Option<TimestampNs>,
    pub last_stamp: Option<TimestampNs>,
}

impl TimingStats {
    /// Seconds from the first to the last stamp.
    pub fn duration_s(&self) -> f64 {
        match (self.first_stamp, self.last_stamp) {
            (Some(a), Some(b)) => b.seconds_since(a),
            _ => 0.0,
        }
    }
}

struct Pending {
    t0: TimestampNs,
    first_index: u64,
    xyz: [Vec<f32>; 3],
    n: usize,
    sum: f64,
    sumsq: f64,
    short: bool,
}

/// Turns a stream of samples of one sensor into blocks; see the file documentation.
pub struct BlockAssembler {
    cfg: AssemblerConfig,
    sensor_id: String,
    channel: String,
    warmup: Vec<(TimestampNs, [f64; 3])>,
    rate: Option<f64>,
    cur: Option<Pending>,
    next_index: u64,
    last_t: Option<TimestampNs>,
    welford_n: u64,
    welford_mean: f64,
    welford_m2: f64,
    stats: TimingStats,
}

fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 { v[m] } else { 0.5 * (v[m - 1] + v[m]) })
}

impl BlockAssembler {
    pub fn new(sensor_id: &str, channel: &str, cfg: AssemblerConfig) -> BlockAssembler {
        let rate = cfg.nominal_rate_hz.filter(|r| r.is_finite() && *r > 0.0);
        let mut stats = TimingStats::default();
        if let Some(r) = rate {
            stats.nominal_rate_hz = r;
            stats.median_interval_s = 1.0 / r;
        }
        BlockAssembler {
            cfg,
            sensor_id: sensor_id.to_string(),
            channel: channel.to_string(),
            warmup: Vec::new(),
            rate,
            cur: None,
            next_index: 0,
            last_t: None,
            welford_n: 0,
            welford_mean: 0.0,
            welford_m2: 0.0,
            stats,
        }
    }

    /// The timing statistics so far.
    pub fn stats(&self) -> TimingStats {
        let mut s = self.stats.clone();
        s.regular_intervals = self.welford_n;
        s.mean_interval_s = self.welford_mean;
        s.jitter_std_s = if self.welford_n > 1 {
            (self.welford_m2 / (self.welford_n - 1) as f64).sqrt()
        } else {
            0.0
        };
        s
    }

    /// Adds one sample; returns the blocks it completed (usually none).
    pub fn push(&mut self, t: TimestampNs, accel: [f64; 3]) -> Vec<SampleBlock> {
        self.stats.samples += 1;
        self.stats.first_stamp.get_or_insert(t);
        self.stats.last_stamp = Some(t);
        let mut out = Vec::new();
        if self.rate.is_none() {
            self.warmup.push((t, accel));
            if self.warmup.len() >= self.cfg.rate_estimation_samples.max(2) {
                self.estimate_rate();
                self.drain_warmup(&mut out);
            }
            return out;
        }
        self.accept(t, accel, &mut out);
        out
    }

    /// Flushes the last partial block.
    pub fn finish(&mut self) -> Vec<SampleBlock> {
        let mut out = Vec::new();
        if self.rate.is_none() {
            self.estimate_rate();
            if self.rate.is_none() {
                self.stats.unassembled_samples += self.warmup.len() as u64;
                self.warmup.clear();
                return out;
            }
            self.drain_warmup(&mut out);
        }
        if let Some(b) = self.close() {
            out.push(b);
        }
        out
    }

    fn estimate_rate(&mut self) {
        let mut iv: Vec<f64> = self
            .warmup
            .windows(2)
            .map(|w| w[1].0.seconds_since(w[0].0))
            .filter(|d| *d > 0.0)
            .collect();
        if let Some(m) = median(&mut iv) {
            self.rate = Some(1.0 / m);
            self.stats.nominal_rate_hz = 1.0 / m;
            self.stats.median_interval_s = m;
        }
    }

    fn drain_warmup(&mut self, out: &mut Vec<SampleBlock>) {
        let w = std::mem::take(&mut self.warmup);
        for (t, a) in w {
            self.accept(t, a, out);
        }
    }

    fn block_len(&self, rate: f64) -> usize {
        ((self.cfg.block_duration_s * rate).round() as usize).max(1)
    }

    fn accept(&mut self, t: TimestampNs, a: [f64; 3], out: &mut Vec<SampleBlock>) {
        let Some(rate) = self.rate else { return };
        let period = 1.0 / rate;
        if let Some(last) = self.last_t {
            let dt = t.seconds_since(last);
            if dt > self.cfg.gap_factor * period {
                self.stats.gaps += 1;
                if let Some(b) = self.close() {
                    out.push(b);
                }
                let missing = ((dt / period).round() as u64).saturating_sub(1);
                self.next_index += missing;
            } else if dt <= 0.0 {
                self.stats.overlaps += 1;
                if let Some(b) = self.close() {
                    out.push(b);
                }
                let back = 1 + (-dt / period).round() as u64;
                self.next_index = self.next_index.saturating_sub(back);
            } else {
                self.welford_n += 1;
                let d = dt - self.welford_mean;
                self.welford_mean += d / self.welford_n as f64;
                self.welford_m2 += d * (dt - self.welford_mean);
                let dev = (dt - period).abs();
                if dev > self.stats.max_abs_deviation_s {
                    self.stats.max_abs_deviation_s = dev;
                }
                if let Some(c) = self.cur.as_mut() {
                    c.sum += dt;
                    c.sumsq += dt * dt;
                    if dt < (2.0 - self.cfg.gap_factor) * period {
                        c.short = true;
                    }
                }
            }
        }
        self.last_t = Some(t);
        let axes = self.cfg.axes;
        let cur = self.cur.get_or_insert_with(|| Pending {
            t0: t,
            first_index: self.next_index,
            xyz: [Vec::new(), Vec::new(), Vec::new()],
            n: 0,
            sum: 0.0,
            sumsq: 0.0,
            short: false,
        });
        for k in 0..3 {
            if axes[k] {
                cur.xyz[k].push(a[k] as f32);
            }
        }
        cur.n += 1;
        self.next_index += 1;
        if cur.n >= self.block_len(rate) {
            if let Some(b) = self.close() {
                out.push(b);
            }
        }
    }

    fn close(&mut self) -> Option<SampleBlock> {
        let c = self.cur.take()?;
        let rate = self.rate?;
        let period = 1.0 / rate;
        let mut flags = 0;
        let m = c.n.saturating_sub(1);
        if m >= 2 {
            let mean = c.sum / m as f64;
            let var = ((c.sumsq - m as f64 * mean * mean) / (m - 1) as f64).max(0.0);
            if var.sqrt() > self.cfg.jitter_threshold_frac * period {
                flags |= FLAG_IRREGULAR_SAMPLING;
            }
        }
        if c.short {
            flags |= FLAG_IRREGULAR_SAMPLING;
        }
        if flags & FLAG_IRREGULAR_SAMPLING != 0 {
            self.stats.irregular_blocks += 1;
        }
        self.stats.blocks += 1;
        let [x, y, z] = c.xyz;
        Some(SampleBlock {
            sensor_id: self.sensor_id.clone(),
            channel: self.channel.clone(),
            t0: c.t0,
            sample_rate_hz: rate,
            first_sample_index: c.first_index,
            x,
            y,
            z,
            flags,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(stamps_ms: &[f64], cfg: AssemblerConfig) -> (Vec<SampleBlock>, TimingStats) {
        let mut a = BlockAssembler::new("s", "c", cfg);
        let mut out = Vec::new();
        for (i, &ms) in stamps_ms.iter().enumerate() {
            out.extend(a.push(TimestampNs((ms * 1e6) as i64), [i as f64, 0.0, 9.8]));
        }
        out.extend(a.finish());
        (out, a.stats())
    }

    #[test]
    fn regular_stream_gives_contiguous_blocks() {
        let t: Vec<f64> = (0..250).map(|i| i as f64 * 10.0).collect();
        let (b, s) = run(&t, AssemblerConfig::default());
        assert!((s.nominal_rate_hz - 100.0).abs() < 1e-9);
        assert_eq!(b.len(), 3);
        assert_eq!(b[0].len(), 100);
        assert_eq!(b[1].first_sample_index, 100);
        assert_eq!(b[2].len(), 50);
        assert!(b.iter().all(|b| b.flags == 0));
        assert_eq!(s.gaps, 0);
    }

    #[test]
    fn gap_skips_indices_and_jitter_sets_flag() {
        let mut t: Vec<f64> = (0..50).map(|i| i as f64 * 10.0).collect();
        t.extend((55..100).map(|i| i as f64 * 10.0)); // 5 samples missing
        let (b, s) = run(&t, AssemblerConfig::default());
        assert_eq!(s.gaps, 1);
        assert_eq!(b[1].first_sample_index, 55);
        let jit: Vec<f64> =
            (0..100).map(|i| i as f64 * 10.0 + if i % 2 == 0 { 2.0 } else { -2.0 }).collect();
        let cfg = AssemblerConfig { nominal_rate_hz: Some(100.0), ..Default::default() };
        let (b, s) = run(&jit, cfg);
        assert!(b[0].flags & FLAG_IRREGULAR_SAMPLING != 0);
        assert_eq!(s.irregular_blocks, 1);
        assert!(s.jitter_std_s > 0.003, "{s:?}");
    }

    #[test]
    fn repeated_stamp_is_an_overlap() {
        let mut t: Vec<f64> = (0..70).map(|i| i as f64 * 10.0).collect();
        t.push(690.0);
        t.push(700.0);
        let (b, s) = run(&t, AssemblerConfig::default());
        assert_eq!(s.overlaps, 1);
        assert_eq!(b[1].first_sample_index, 69);
    }
}
