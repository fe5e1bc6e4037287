//! The daemon's passage assembly for continuous calibration: analysed events of different
//! sensors whose windows overlap form one passage; a passage is complete when an event starts
//! after the last end of the pending ones (or at flush). Each complete passage becomes the
//! estimator's `PassageObs`, its speed and tube taken from the operator's train log when an
//! entry matches (`source::trains::match_passage`), else the site's speed and tube 0. Pure:
//! events and train log entries come in as data.

use super::calibration_passages::{
    observations, select_bands, BackgroundMode, BandReading, TRAIN_MATCH_S,
};
use crate::calibrate::{BandInfo, PassageObs, SpeedSource};
use crate::source::trains::{match_passage, TrainLog};
use crate::units::TimestampNs;

/// Train log entries the worker keeps (the oldest go first): hours of a busy timetable.
pub const TRAIN_LOG_KEEP: usize = 4096;

/// One analysed event, as the worker needs it.
#[derive(Debug, Clone)]
pub struct EventMsg {
    pub sensor: String,
    pub start_ns: i64,
    pub end_ns: i64,
    /// The calibration reading of each band of the event (`monitor::calibration_passages::select_bands`).
    pub bands: Vec<BandReading>,
}

/// The events of the passage being assembled, and the train log they are matched against.
#[derive(Debug, Clone, Default)]
pub struct PassageAssembler {
    pending: Vec<EventMsg>,
    /// The operator's train log, in arrival order (bounded by [`TRAIN_LOG_KEEP`]).
    trains: Vec<TrainLog>,
}

impl PassageAssembler {
    /// One train log entry (kept for matching the passages to come; the oldest go first).
    pub fn on_train(&mut self, t: TrainLog) {
        if self.trains.len() >= TRAIN_LOG_KEEP {
            self.trains.remove(0);
        }
        self.trains.push(t);
    }

    /// One event. When it starts after the end of every pending event, the pending events are a
    /// complete passage: they are returned, and the new event starts the next one.
    pub fn on_event(&mut self, ev: EventMsg) -> Option<Vec<EventMsg>> {
        let end = self.pending.iter().map(|e| e.end_ns).max();
        let done = match end {
            Some(end) if ev.start_ns > end => Some(std::mem::take(&mut self.pending)),
            _ => None,
        };
        self.pending.push(ev);
        done
    }

    /// The pending events, as they are (end of stream or shutdown).
    pub fn take(&mut self) -> Vec<EventMsg> {
        std::mem::take(&mut self.pending)
    }

    /// The train log kept.
    pub fn trains(&self) -> &[TrainLog] {
        &self.trains
    }
}

/// What a passage is assembled against.
#[derive(Debug, Clone, Copy)]
pub struct PassageContext<'a> {
    /// The forward model's bands.
    pub bands: &'a [BandInfo],
    /// Sensor id → receiver index of the forward model.
    pub receiver_of: &'a [(String, usize)],
    /// The forward model's record length, s (band levels are record mean squares over it).
    pub record_s: f64,
    /// The site's train speed, m/s (when no train log entry matches).
    pub site_speed_m_s: f64,
}

/// The passage the `events` form (None without events). One event per receiver (the first);
/// each receiver's levels are corrected from its own event duration to the passage's mean.
pub fn passage_of(
    events: &[EventMsg],
    trains: &[TrainLog],
    ctx: &PassageContext<'_>,
) -> Option<PassageObs> {
    let start = events.iter().map(|e| e.start_ns).min()?;
    let mut obs = Vec::new();
    let mut used: Vec<(usize, f64)> = Vec::new();
    for e in events {
        let Some(&(_, r)) = ctx.receiver_of.iter().find(|(s, _)| *s == e.sensor) else {
            continue;
        };
        if used.iter().any(|(u, _)| *u == r) {
            continue;
        }
        used.push((r, (e.end_ns - e.start_ns) as f64 / 1e9));
    }
    let t_event = used.iter().map(|(_, d)| d).sum::<f64>() / used.len().max(1) as f64;
    let ct = |d: f64| 10.0 * (ctx.record_s / d.max(1e-3)).log10();
    for (r, d) in &used {
        let Some(e) =
            events.iter().find(|e| ctx.receiver_of.iter().any(|(s, x)| *s == e.sensor && x == r))
        else {
            continue;
        };
        obs.extend(observations(&e.bands, ctx.bands, *r, ct(*d) - ct(t_event)));
    }
    let end = events.iter().map(|e| e.end_ns).max().unwrap_or(start);
    let (speed_m_s, speed_source, tube) = match match_passage(trains, start, end, TRAIN_MATCH_S) {
        Some(t) => (t.speed_m_s, SpeedSource::TrainsTopic, t.tube),
        None => (ctx.site_speed_m_s, SpeedSource::Site, 0),
    };
    Some(PassageObs {
        id: TimestampNs(start).to_utc_string(),
        time_ns: start,
        speed_m_s,
        speed_source,
        tube,
        event_correction_db: ct(t_event),
        obs,
    })
}

/// The event as the worker needs it: its calibration bands, selected and background-corrected
/// as in the batch ingest.
pub fn event_msg(
    sensor: &str,
    start: TimestampNs,
    end: TimestampNs,
    bands: &[(f64, f64, bool)],
    background: Option<&[(f64, f64)]>,
    margin_db: f64,
    mode: BackgroundMode,
) -> EventMsg {
    EventMsg {
        sensor: sensor.to_string(),
        start_ns: start.0,
        end_ns: end.0,
        bands: select_bands(bands, background, margin_db, mode),
    }
}
