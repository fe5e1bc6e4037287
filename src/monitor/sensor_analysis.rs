//! The daemon's per-sensor analysis: blocks in, interval values, pass-by events and per-block
//! health findings out. Synchronous and clock-free (time is the blocks' data time), so it runs
//! the same under a paused test runtime, a replay and a live source.
//!
//! It reuses the foundation's pieces rather than re-implementing them: block quality through
//! `source::quality::check_series` (gaps, overlaps, time jumps, NaN/Inf, the `FLAG_*` bits),
//! interval analysis through `dsp::interval::IntervalAnalyzer` with the site's settings
//! (`app::convert`; the batch `analyze_axis` numbers, with the hybrid's filter-bank bands
//! streamed so they stay continuous and resolved across intervals), the
//! streaming `detect::Detector`, and the replay's event analysis (`app::replay::event_doc`, the
//! paper's one-window method) with its criteria assessment. Invariant 4 holds: a block with an
//! issue of its own is never analysed; a break in continuity (gap, overlap, jump, rate change)
//! ends the segment, so the detector and the interval accumulator restart on the next block.
//!
//! Intervals close at the first block boundary at or after `interval_s` of clean samples, so an
//! interval is a whole number of blocks and its end is where a resumed replay restarts.

use super::clean_segments::AxisSegment;
use super::event_analysis::event_analysis;
use super::settings::{analysis_config, detector_config, profile_criteria};
use crate::alert::HealthCondition;
use crate::config::{Axis as SiteAxis, Site};
use crate::criteria::{self, Assessment, Criterion, Measured};
use crate::detect::{Detection, Detector, DetectorConfig};
use crate::doc::EventDoc;
use crate::dsp::interval::{IntervalAnalyzer, IntervalOptions, IntervalResult};
use crate::dsp::{self, AnalysisConfig, BandSpectrum};
use crate::sample::{Axis, SampleBlock};
use crate::source::quality::{check_series, IssueKind};
use crate::units::TimestampNs;
use std::collections::VecDeque;

/// One interval value of one sensor.
#[derive(Debug, Clone)]
pub struct IntervalValue {
    pub sensor: String,
    pub start: TimestampNs,
    pub end: TimestampNs,
    /// Unweighted RMS acceleration, m/s², and peak |a − mean|, m/s².
    pub rms: f64,
    pub peak: f64,
    /// Maximum 1 s VLz, dB re 1e-6 m/s².
    pub vlz_db: Option<f64>,
    pub spectrum: BandSpectrum,
    /// One per criterion of the sensor, in the profile's order.
    pub assessments: Vec<Assessment>,
    /// Where a restarted replay must begin re-analysing so that nothing pending at `end` is
    /// cut: `end` itself when no pass-by is being tracked, else the latest interval boundary
    /// of this segment at least a detector warm-up (plus, with calibration on, a background
    /// stretch) before the pending event's window. Always ≤ `end` and an interval boundary, so
    /// the re-analysed intervals fall on the same grid.
    pub restart_from: TimestampNs,
}

/// One detected and analysed pass-by.
#[derive(Debug, Clone)]
pub struct EventValue {
    pub sensor: String,
    pub doc: EventDoc,
    pub start: TimestampNs,
    pub end: TimestampNs,
    pub trigger: TimestampNs,
    /// The raw blocks overlapping the event window (for the event recording).
    pub blocks: Vec<SampleBlock>,
    /// The event's band spectrum (for the event recording's derived topics).
    pub spectrum: Option<BandSpectrum>,
    /// The event window's bands for continuous calibration, read as the batch `calibrate`
    /// reads them (`monitor::calibration_passages::event_bands`: nominal Hz, level dB re 1 µm/s²,
    /// resolved). Only when calibration is on.
    pub calibration_bands: Option<Vec<(f64, f64, bool)>>,
    /// The same reading of the equally long stretch just before the event window (the
    /// background the calibration subtracts, as the batch ingest does). None when calibration
    /// is off or the segment does not reach that far back.
    pub background_bands: Option<Vec<(f64, f64)>>,
}

/// A per-block health finding.
#[derive(Debug, Clone, PartialEq)]
pub struct HealthFinding {
    pub sensor: String,
    pub condition: HealthCondition,
    pub active: bool,
    pub at: TimestampNs,
    /// Samples concerned (missing, non-finite, flagged).
    pub count: u64,
    pub detail: String,
}

/// What one block produced.
#[derive(Debug, Clone, Default)]
pub struct BlockOutput {
    pub health: Vec<HealthFinding>,
    pub intervals: Vec<IntervalValue>,
    pub events: Vec<EventValue>,
    /// Errors of the analysis itself (logged; the pipeline continues).
    pub errors: Vec<String>,
    /// Whether the block was analysed (clean) or excluded.
    pub analysed: bool,
}

struct Segment {
    t0: TimestampNs,
    fs: f64,
    first_sample_index: u64,
    detector: Detector,
    /// Recent samples; `ring[0]` is segment-relative sample `ring_start`.
    ring: VecDeque<f32>,
    ring_start: u64,
    /// Recent raw blocks (same span as `ring`).
    blocks: VecDeque<SampleBlock>,
    /// Start of the open interval (the first block pushed into it).
    interval_t0: Option<TimestampNs>,
    /// The segment's interval boundaries (its start, then every interval end), oldest first;
    /// the candidates for [`IntervalValue::restart_from`]. Bounded by the sample ring's span.
    boundaries: VecDeque<TimestampNs>,
}

/// The analysis state of one sensor.
pub struct SensorAnalyzer {
    /// The sensor id used in outputs (the configured id, else the recording's).
    pub sensor: String,
    axis: Option<Axis>,
    profile_axes: Vec<SiteAxis>,
    scale: f64,
    crit: Vec<(Criterion, f64)>,
    acfg: AnalysisConfig,
    acfg_event: AnalysisConfig,
    /// Also compute [`EventValue::calibration_bands`] and `background_bands` (continuous
    /// calibration is on); set it with [`SensorAnalyzer::enable_calibration_spectra`], which
    /// lengthens the sample ring so a background stretch as long as the longest event fits.
    calibration_spectra: bool,
    dcfg: DetectorConfig,
    interval_s: f64,
    /// Span of the sample ring, s (the event window plus margins; twice the window with
    /// calibration on).
    ring_s: f64,
    /// Span of the raw-block ring, s (the event recording's: window plus margins).
    blocks_s: f64,
    prev: Option<SampleBlock>,
    seg: Option<Segment>,
    /// The interval analyser, built for the rate of the first segment and rebuilt only when the
    /// rate changes; restarted at every new segment.
    interval: Option<IntervalAnalyzer>,
}

/// The restart point for an interval of `seg` ending at `end` (see
/// [`IntervalValue::restart_from`]); `calibration`: events carry a background stretch.
fn restart_point(
    d: &DetectorConfig,
    calibration: bool,
    seg: &Segment,
    end: TimestampNs,
) -> TimestampNs {
    let Some(trigger) = seg.detector.pending_trigger() else { return end };
    let mut lookback_s = d.pre_roll_s + seg.detector.warm_up_samples() as f64 / seg.fs;
    if calibration {
        // the background stretch is as long as the event window, at most this long
        lookback_s += d.pre_roll_s + d.max_duration_s + d.post_roll_s;
    }
    let need = seg.t0.add_seconds(trigger as f64 / seg.fs - lookback_s);
    seg.boundaries
        .iter()
        .rev()
        .find(|b| **b <= need)
        .or(seg.boundaries.front())
        .map_or(end, |b| (*b).min(end))
}

fn pick_axis(profile_axes: &[SiteAxis], present: &[Axis]) -> Option<Axis> {
    let vertical = profile_axes.contains(&SiteAxis::Z) || profile_axes.is_empty();
    if vertical && present.contains(&Axis::Z) {
        return Some(Axis::Z);
    }
    present.first().copied()
}

fn condition_of(kind: IssueKind) -> Option<HealthCondition> {
    Some(match kind {
        IssueKind::Gap | IssueKind::Overlap | IssueKind::TimestampJump | IssueKind::RateChange => {
            HealthCondition::Gap
        }
        IssueKind::NonFinite | IssueKind::BadShape => HealthCondition::NonFinite,
        IssueKind::Clipping => HealthCondition::Clipping,
        IssueKind::ClockUnsynced => HealthCondition::Clock,
        IssueKind::SelftestFail => HealthCondition::Selftest,
        IssueKind::IrregularSampling => return None,
    })
}

impl SensorAnalyzer {
    /// The analyser for the sensor carried on `topic` (site sensor or default profile).
    pub fn new(site: &Site, topic: &str, fallback_id: &str, interval_s: f64) -> SensorAnalyzer {
        let m = site.sensor_for_topic(topic);
        let sensor = m.sensor.map(|s| s.id.clone()).unwrap_or_else(|| fallback_id.to_string());
        let d = &site.detection;
        SensorAnalyzer {
            sensor,
            axis: None,
            profile_axes: m.profile.axes.clone(),
            scale: m.profile.scale_to_si,
            crit: profile_criteria(m.profile),
            acfg: analysis_config(&site.analysis, None),
            acfg_event: analysis_config(&site.analysis, None),
            calibration_spectra: false,
            dcfg: detector_config(d),
            interval_s,
            ring_s: d.pre_roll_s + d.max_duration_s + d.post_roll_s + 2.0 * interval_s + 5.0,
            blocks_s: d.pre_roll_s + d.max_duration_s + d.post_roll_s + 2.0 * interval_s + 5.0,
            prev: None,
            seg: None,
            interval: None,
        }
    }

    /// Turns on the calibration spectra of events. The sample ring (one axis, f32) doubles to
    /// hold the background stretch before the longest event; the raw-block ring stays as it is.
    pub fn enable_calibration_spectra(&mut self) {
        if !self.calibration_spectra {
            self.calibration_spectra = true;
            self.ring_s = 2.0 * self.blocks_s;
        }
    }

    /// Whether events carry calibration spectra.
    pub fn calibration_spectra(&self) -> bool {
        self.calibration_spectra
    }

    /// The criteria (with warning margins) this sensor is assessed against.
    pub fn criteria(&self) -> &[(Criterion, f64)] {
        &self.crit
    }

    /// Feeds one block.
    pub fn push(&mut self, block: SampleBlock) -> BlockOutput {
        let mut out = BlockOutput::default();
        let pair: Vec<SampleBlock> = self.prev.take().into_iter().chain([block]).collect();
        let rep = check_series(&self.sensor, &pair);
        let idx = pair.len() - 1;
        let mut pair = pair;
        let Some(block) = pair.pop() else { return out };
        let mut own_bad = false;
        let mut breaks = false;
        let mut found: Vec<(HealthCondition, u64, String)> = Vec::new();
        for issue in rep.issues.iter().filter(|i| i.block == idx) {
            let Some(cond) = condition_of(issue.kind) else { continue };
            if cond == HealthCondition::Gap {
                breaks = true;
            } else {
                own_bad = true;
            }
            found.push((cond, issue.count, issue.detail.clone()));
        }
        for cond in HealthCondition::BLOCK {
            let hit: Vec<&(HealthCondition, u64, String)> =
                found.iter().filter(|f| f.0 == cond).collect();
            out.health.push(HealthFinding {
                sensor: self.sensor.clone(),
                condition: cond,
                active: !hit.is_empty(),
                at: block.t0,
                count: hit.iter().map(|h| h.1).sum(),
                detail: hit.iter().map(|h| h.2.as_str()).collect::<Vec<_>>().join("; "),
            });
        }
        if self.axis.is_none() {
            self.axis = pick_axis(&self.profile_axes, &block.present_axes());
        }
        let Some(axis) = self.axis else {
            out.errors.push(format!("sensor {}: no usable axis", self.sensor));
            self.prev = Some(block);
            return out;
        };
        let rate_ok = self.seg.as_ref().is_none_or(|s| s.fs == block.sample_rate_hz);
        if breaks || own_bad || !rate_ok || block.is_empty() || block.axis(axis).is_empty() {
            // Continuity is broken (or the block is unusable): end the segment.
            if let Some(seg) = self.seg.take() {
                self.finish_segment(seg, &mut out);
            }
        }
        if !own_bad && !block.is_empty() && !block.axis(axis).is_empty() {
            self.analyse(axis, &block, &mut out);
            out.analysed = true;
        }
        self.prev = Some(block);
        out
    }

    /// Ends the stream (shutdown or end of a replay): a running event is reported truncated.
    /// The partial interval is dropped (it is shorter than `interval_s`).
    pub fn finish(&mut self) -> BlockOutput {
        let mut out = BlockOutput::default();
        if let Some(seg) = self.seg.take() {
            self.finish_segment(seg, &mut out);
        }
        out
    }

    fn finish_segment(&self, mut seg: Segment, out: &mut BlockOutput) {
        let found = seg.detector.finish();
        self.events_from(&mut seg, found, out);
    }

    fn analyse(&mut self, axis: Axis, block: &SampleBlock, out: &mut BlockOutput) {
        let fs = block.sample_rate_hz;
        let scale = self.scale;
        let x: Vec<f32> = block
            .axis(axis)
            .iter()
            .map(|v| if scale == 1.0 { *v } else { (f64::from(*v) * scale) as f32 })
            .collect();
        let dcfg = self.dcfg.clone();
        if self.seg.is_none() {
            if let Err(e) = self.start_interval_analyzer(fs) {
                out.errors
                    .push(format!("sensor {}: interval analysis unavailable: {e}", self.sensor));
            }
        }
        let seg = self.seg.get_or_insert_with(|| Segment {
            t0: block.t0,
            fs,
            first_sample_index: block.first_sample_index,
            detector: Detector::new(dcfg, fs),
            ring: VecDeque::new(),
            ring_start: 0,
            blocks: VecDeque::new(),
            interval_t0: None,
            boundaries: VecDeque::from([block.t0]),
        });
        seg.ring.extend(x.iter().copied());
        seg.blocks.push_back(block.clone());
        let max_ring = (self.ring_s * fs) as usize;
        let excess = seg.ring.len().saturating_sub(max_ring);
        seg.ring.drain(..excess);
        seg.ring_start += excess as u64;
        let blocks_keep = (self.blocks_s * fs) as u64;
        let blocks_from = (seg.ring_start + seg.ring.len() as u64).saturating_sub(blocks_keep);
        let ring_t0 = seg.t0.add_seconds(blocks_from as f64 / fs);
        while seg.blocks.len() > 1 && seg.blocks.get(1).is_some_and(|b| b.t0 <= ring_t0) {
            seg.blocks.pop_front();
        }
        let found = seg.detector.push(&x);
        let start = *seg.interval_t0.get_or_insert(block.t0);
        let mut seg = match self.seg.take() {
            Some(s) => s,
            None => return,
        };
        self.events_from(&mut seg, found, out);
        let Some(ia) = self.interval.as_mut() else {
            self.seg = Some(seg);
            return;
        };
        // the block was checked finite (a block with NaN/Inf is never analysed)
        if let Err(e) = ia.push(&x) {
            out.errors.push(format!("sensor {}: {e}", self.sensor));
        }
        let need = (self.interval_s * fs).round().max(2.0) as usize;
        if ia.buffered() >= need {
            seg.interval_t0 = None;
            let end = block.t0.add_seconds(block.duration_s());
            let restart_from = restart_point(&self.dcfg, self.calibration_spectra, &seg, end);
            seg.boundaries.push_back(end);
            let keep = (self.ring_s / self.interval_s).ceil() as usize + 2;
            while seg.boundaries.len() > keep {
                seg.boundaries.pop_front();
            }
            match ia.close().map(|a| self.interval_value(a, start, end, restart_from)) {
                Ok(v) => out.intervals.push(v),
                Err(e) => out.errors.push(format!(
                    "sensor {}: interval at {} not analysed: {e}",
                    self.sensor,
                    start.to_utc_string()
                )),
            }
        }
        self.seg = Some(seg);
    }

    fn events_from(&self, seg: &mut Segment, found: Vec<Detection>, out: &mut BlockOutput) {
        for d in found {
            let fs = seg.fs;
            let lo = d.window_start.max(seg.ring_start);
            let hi = d.window_end.min(seg.ring_start + seg.ring.len() as u64);
            if hi <= lo + 1 {
                continue;
            }
            let shift = |i: u64| i.saturating_sub(seg.ring_start);
            let x: Vec<f32> =
                seg.ring.range(shift(lo) as usize..shift(hi) as usize).copied().collect();
            let axseg = AxisSegment {
                t0: seg.t0.add_seconds(lo as f64 / fs),
                fs,
                first_sample_index: seg.first_sample_index + lo,
                x,
            };
            let local = Detection {
                window_start: 0,
                window_end: hi - lo,
                trigger: d.trigger.saturating_sub(lo),
                release: d.release.saturating_sub(lo),
                ..d.clone()
            };
            let start = axseg.t0;
            let end = seg.t0.add_seconds(hi as f64 / fs);
            match event_analysis(0, &local, &axseg, start, &self.acfg_event, &self.crit) {
                Ok((doc, spectrum)) => {
                    let blocks = seg
                        .blocks
                        .iter()
                        .filter(|b| b.t0.add_seconds(b.duration_s()) > start && b.t0 < end)
                        .cloned()
                        .collect();
                    let spectrum = Some(spectrum);
                    let (calibration_bands, background_bands) = if self.calibration_spectra {
                        let n = axseg.x.len();
                        let read = |x: &[f32]| {
                            crate::monitor::calibration_passages::event_bands(
                                x,
                                fs,
                                &self.acfg_event,
                            )
                        };
                        let bg = (shift(lo) as usize >= n && lo == d.window_start).then(|| {
                            let b = shift(lo) as usize;
                            let x: Vec<f32> = seg.ring.range(b - n..b).copied().collect();
                            read(&x).into_iter().map(|(nom, l, _)| (nom, l)).collect()
                        });
                        (Some(read(&axseg.x)), bg)
                    } else {
                        (None, None)
                    };
                    out.events.push(EventValue {
                        sensor: self.sensor.clone(),
                        doc,
                        start,
                        end,
                        trigger: seg.t0.add_seconds(d.trigger as f64 / fs),
                        blocks,
                        spectrum,
                        calibration_bands,
                        background_bands,
                    });
                }
                Err(e) => out.errors.push(format!(
                    "sensor {}: event at {} not analysed: {e}",
                    self.sensor,
                    start.to_utc_string()
                )),
            }
        }
    }

    /// Builds (or, at the same rate, restarts) the interval analyser for a new segment.
    fn start_interval_analyzer(&mut self, fs: f64) -> Result<(), dsp::DspError> {
        match &mut self.interval {
            Some(ia) if ia.fs() == fs => {
                ia.restart();
                Ok(())
            }
            _ => {
                self.interval = None;
                let needs = |q: criteria::LevelQuantity| {
                    self.crit.iter().any(|(c, _)| {
                        matches!(&c.kind, criteria::CriterionKind::SingleLevel { quantity, .. } if *quantity == q)
                    })
                };
                let opts = IntervalOptions {
                    analysis: self.acfg,
                    jgj_vlmax: needs(criteria::LevelQuantity::JgjVlMax),
                    vdb_max: needs(criteria::LevelQuantity::VdbMax),
                };
                self.interval = Some(IntervalAnalyzer::new(fs, opts)?);
                Ok(())
            }
        }
    }

    fn interval_value(
        &self,
        a: IntervalResult,
        start: TimestampNs,
        end: TimestampNs,
        restart_from: TimestampNs,
    ) -> IntervalValue {
        let measured = Measured {
            spectrum: &a.spectrum,
            vlz_max_db: a.vlz_db,
            vlz_weighting: Some(self.acfg.vlz_weighting.name()),
            jgj_vlmax_db: a.jgj_vlmax_db,
            vdb_max: a.vdb_max,
            z_level_db: None,
        };
        let assessments =
            self.crit.iter().map(|(c, wm)| criteria::assess(c, &measured, *wm)).collect();
        IntervalValue {
            sensor: self.sensor.clone(),
            start,
            end,
            rms: a.stats.rms,
            peak: a.stats.peak,
            vlz_db: a.vlz_db,
            spectrum: a.spectrum,
            assessments,
            restart_from,
        }
    }
}
