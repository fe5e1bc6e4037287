//! The simulator's writing loop: one continuous recording per receiver, written 1 s block by
//! 1 s block, with each passage computed (through a [`PassageModel`]) only when its record
//! first overlaps the block being written and dropped once past, so memory stays at a few
//! records whatever the number of passages. Per block and receiver axis: the ambient stream
//! plus the overlapping passage records (resampled to the sensor rate by spectral zero-padding
//! with the exact sub-sample placement, ends tapered), quantised to the ADC step. The train
//! log messages go out with the block that contains their pass time.
//!
//! Nothing here reads the clock for anything written: the file is a pure function of the
//! inputs (the progress line's timing goes to stderr only).

use super::truth::{
    PassageTruth, ReceiverTruth, TrainMessage, TRAINS_JSON_SCHEMA, TRAINS_SCHEMA_NAME,
};
use crate::model::sim::ambient::{AmbientSpec, AmbientStream, AmbientTables};
use crate::model::sim::mix::{add_overlap, placement, quantise};
use crate::model::sim::resample::{resample_periodic, taper_ends};
use crate::model::sim::timetable::PlannedPassage;
use crate::sample::SampleBlock;
use crate::source::mcap_write::{RecordingWriter, SensorChannel, SensorConstants};
use crate::units::TimestampNs;
use anyhow::{anyhow, Context, Result};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

/// One receiver's response to one passage, over one model record.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceiverRecord {
    /// Time step, s.
    pub dt_s: f64,
    /// Vertical acceleration (up +), m/s².
    pub z_m_s2: Vec<f64>,
    /// Lateral acceleration (towards the receivers +), m/s².
    pub x_m_s2: Vec<f64>,
}

/// What computes the passages: the full chain in `metrovib simulate`, anything band-limited
/// and periodic over its record in tests.
pub trait PassageModel {
    /// Length of one record, s (the period of the model's time histories).
    fn record_s(&self) -> f64;
    /// When the train midpoint passes y = 0, from the start of the record, s.
    fn pass_time_in_record_s(&self, speed_m_s: f64) -> f64;
    /// The records of `p` at the model receivers `receivers` (in that order).
    fn simulate(&self, p: &PlannedPassage, receivers: &[usize]) -> Result<Vec<ReceiverRecord>>;
}

/// A receiver to write.
#[derive(Debug, Clone)]
pub struct ReceiverPlan {
    pub truth: ReceiverTruth,
    /// Index into the model's receivers.
    pub model_index: usize,
    pub constants: SensorConstants,
}

impl ReceiverPlan {
    fn has(&self, axis: &str) -> bool {
        self.truth.axes.iter().any(|a| a == axis)
    }
}

/// The recording's time frame and processing settings.
#[derive(Debug, Clone)]
pub struct Frame {
    pub site: String,
    pub t0: TimestampNs,
    /// Recording length, s (a whole number of 1 s blocks is written: the last one may be
    /// shorter).
    pub duration_s: f64,
    pub ambient: Option<AmbientSpec>,
    pub seed: u64,
    pub quantum_m_s2: Option<f64>,
    pub taper_s: f64,
    pub progress: bool,
}

/// What was written.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineStats {
    pub blocks: u64,
    pub samples_per_receiver: Vec<u64>,
    pub passages: usize,
}

struct Live {
    /// Per receiver: start sample, z, x.
    recs: Vec<(i64, Vec<f64>, Vec<f64>)>,
    end_s: f64,
}

/// Trains channel topic.
pub fn trains_topic(site: &str) -> String {
    format!("/vib/{site}/trains")
}

/// Writes the channels, the trains log and every block.
pub fn write_simulation<W: Write + Seek>(
    w: &mut RecordingWriter<W>,
    model: &dyn PassageModel,
    frame: &Frame,
    receivers: &[ReceiverPlan],
    planned: &[PlannedPassage],
    passages: &[PassageTruth],
) -> Result<EngineStats> {
    let mut chans: Vec<SensorChannel> = Vec::new();
    for r in receivers {
        chans.push(w.add_sensor(&frame.site, &r.truth.sensor, &r.constants)?);
    }
    let mut md = BTreeMap::new();
    md.insert("synthetic".to_string(), "true".to_string());
    md.insert(
        "source".to_string(),
        "metrovib simulate (timetable of the simulated passages)".into(),
    );
    let trains = w.add_json_channel_with_metadata(
        &trains_topic(&frame.site),
        TRAINS_SCHEMA_NAME,
        TRAINS_JSON_SCHEMA,
        &md,
    )?;
    // Ambient streams: one table per distinct rate, one stream per receiver axis.
    let mut tables: Vec<(f64, AmbientTables)> = Vec::new();
    let mut streams: Vec<[Option<AmbientStream>; 2]> = Vec::new();
    for (i, r) in receivers.iter().enumerate() {
        let fs = r.truth.sample_rate_hz;
        let pair = match &frame.ambient {
            Some(spec) => {
                if !tables.iter().any(|(f, _)| *f == fs) {
                    tables.push((fs, AmbientTables::new(spec, fs)?));
                }
                let t = tables
                    .iter()
                    .find(|(f, _)| *f == fs)
                    .map(|(_, t)| t)
                    .ok_or_else(|| anyhow!("ambient table for {fs} Hz"))?;
                let id = 4 * i as u64;
                [Some(t.stream(frame.seed, id)), Some(t.stream(frame.seed, id + 1))]
            }
            None => [None, None],
        };
        streams.push(pair);
    }
    let indices: Vec<usize> = receivers.iter().map(|r| r.model_index).collect();
    let record_s = model.record_s();
    let starts_s: Vec<f64> =
        passages.iter().map(|p| p.record_start_ns.seconds_since(frame.t0)).collect();
    let n_blocks = frame.duration_s.ceil().max(1.0) as u64;
    let mut live: Vec<Live> = Vec::new();
    let mut next = 0usize;
    let mut next_train = 0usize;
    let mut samples = vec![0u64; receivers.len()];
    let clock = std::time::Instant::now();
    for b in 0..n_blocks {
        let (b_lo, b_hi) = (b as f64, ((b + 1) as f64).min(frame.duration_s.max(1.0)));
        // Train log lines whose pass time falls in this block.
        while next_train < passages.len()
            && passages[next_train].time_ns.seconds_since(frame.t0) < b_hi
        {
            let p = &passages[next_train];
            let msg = TrainMessage {
                time_ns: p.time_ns.0,
                tube: p.tube,
                direction: p.direction,
                speed_m_s: p.speed_m_s,
                train: p.train.clone(),
                synthetic: true,
            };
            w.write_json(trains, p.time_ns.0.max(0) as u64, &serde_json::to_vec(&msg)?)?;
            next_train += 1;
        }
        // Passages whose record starts before the end of this block (one-sample margin).
        while next < passages.len() && starts_s[next] < b_hi + 1e-3 {
            let recs = model
                .simulate(&planned[next], &indices)
                .with_context(|| format!("passage {}", passages[next].index))?;
            if recs.len() != receivers.len() {
                return Err(anyhow!(
                    "the model returned {} receiver records for {} receivers",
                    recs.len(),
                    receivers.len()
                ));
            }
            let mut placed = Vec::with_capacity(recs.len());
            for (r, rec) in receivers.iter().zip(recs) {
                let fs = r.truth.sample_rate_hz;
                let (start, adv) = placement(starts_s[next], fs);
                let go = |v: &[f64]| -> Result<Vec<f64>> {
                    if v.is_empty() {
                        return Ok(Vec::new());
                    }
                    let mut y = resample_periodic(v, rec.dt_s, fs, adv)?;
                    taper_ends(&mut y, fs, frame.taper_s);
                    Ok(y)
                };
                let z = if r.has("z") { go(&rec.z_m_s2)? } else { Vec::new() };
                let x = if r.has("x") { go(&rec.x_m_s2)? } else { Vec::new() };
                placed.push((start, z, x));
            }
            if frame.progress {
                eprintln!(
                    "  passage {}/{} (tube {}, {:.2} m/s, {:+.2} dB roughness) at {:.1} s  [{:.1} s elapsed]",
                    next + 1,
                    passages.len(),
                    passages[next].tube,
                    passages[next].speed_m_s,
                    passages[next].roughness_offset_db,
                    passages[next].time_ns.seconds_since(frame.t0),
                    clock.elapsed().as_secs_f64()
                );
            }
            live.push(Live { recs: placed, end_s: starts_s[next] + record_s });
            next += 1;
        }
        live.retain(|l| l.end_s > b_lo - 1e-3);
        for (i, r) in receivers.iter().enumerate() {
            let fs = r.truth.sample_rate_hz;
            let n0 = (b_lo * fs).round() as i64;
            let n1 = (b_hi * fs).round() as i64;
            let len = (n1 - n0).max(0) as usize;
            if len == 0 {
                continue;
            }
            let mut axes: [Vec<f32>; 2] = [Vec::new(), Vec::new()];
            for (a, name) in ["z", "x"].iter().enumerate() {
                if !r.has(name) {
                    continue;
                }
                let mut buf = vec![0.0f64; len];
                if let Some(s) = streams[i][a].as_mut() {
                    s.fill(&mut buf);
                }
                for l in &live {
                    let (start, z, x) = &l.recs[i];
                    add_overlap(&mut buf, n0, if a == 0 { z } else { x }, *start);
                }
                axes[a] = buf.iter().map(|&v| quantise(v, frame.quantum_m_s2)).collect();
            }
            let [z, x] = axes;
            let block = SampleBlock {
                sensor_id: String::new(),
                channel: r.truth.topic.clone(),
                t0: frame.t0.add_seconds(n0 as f64 / fs),
                sample_rate_hz: fs,
                first_sample_index: n0 as u64,
                x,
                y: Vec::new(),
                z,
                flags: 0,
            };
            w.write_sample_block(chans[i], &block)?;
            samples[i] += len as u64;
        }
    }
    Ok(EngineStats { blocks: n_blocks, samples_per_receiver: samples, passages: passages.len() })
}
