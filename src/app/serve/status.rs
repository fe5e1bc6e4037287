//! The daemon's live state shared between the pipeline (writer) and the HTTP handlers, the
//! watchdog and the shutdown logic (readers): counters, per-sensor latest values, active alerts,
//! lag and progress. One `std::sync::Mutex`, held only for short copies (never across `.await`).

use crate::alert::Notification;
use crate::doc::figures::Curve;
use crate::monitor::rows::{BandValue, MarginValue};
use crate::sink::dispatch::SinkStats;
use crate::sink::sqlite::writer::WriterStats;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

/// Pipeline counters (monotonic over the process life).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Counters {
    pub blocks: u64,
    pub samples: u64,
    /// Blocks excluded from analysis (own issue: NaN, clipping, clock, self-test).
    pub blocks_excluded: u64,
    /// Blocks skipped because a previous run already committed them (resume after restart).
    pub blocks_resumed_skip: u64,
    /// Blocks analysed again after a restart (between a sensor's restart and resume points),
    /// so that a pass-by tracked at the crash is found whole; what they yield that the previous
    /// run stored is dropped.
    pub blocks_reanalysed: u64,
    /// Samples dropped before analysis (live ring buffers), as reported by the sources.
    pub dropped: u64,
    /// Gaps, overlaps, time jumps and rate changes.
    pub gaps: u64,
    pub malformed: u64,
    pub intervals: u64,
    pub events: u64,
    pub notifications: u64,
    pub analysis_errors: u64,
    pub event_recordings: u64,
    pub event_recording_errors: u64,
}

/// What the API and the page show per sensor.
#[derive(Debug, Clone, Default, Serialize)]
pub struct SensorStatus {
    pub sensor: String,
    pub topic: String,
    pub online: Option<bool>,
    pub blocks: u64,
    pub samples: u64,
    pub gaps: u64,
    pub last_block_ns: Option<i64>,
    pub last_interval_end_ns: Option<i64>,
    pub rms: Option<f64>,
    pub peak: Option<f64>,
    pub vlz_db: Option<f64>,
    pub bands: Vec<BandValue>,
    pub margins: Vec<MarginValue>,
    pub events: u64,
    /// Criterion curves for the spectrum plot (not in the JSON).
    #[serde(skip)]
    pub curves: Vec<Curve>,
}

/// The mutable part.
#[derive(Debug, Default)]
pub struct Status {
    pub counters: Counters,
    pub sensors: BTreeMap<String, SensorStatus>,
    pub active_alerts: Vec<Notification>,
    /// Current and maximum observed pipeline lag, s.
    pub lag_s: f64,
    pub max_lag_s: f64,
    /// When the pipeline last made progress (a processed item or a periodic check).
    pub last_progress: Option<Instant>,
    /// Items waiting in the source channel at the last look.
    pub queue_len: usize,
    pub sources_up: bool,
    pub sources_done: bool,
    pub disk_free_bytes: Option<u64>,
    pub reloads: u64,
}

/// Shared between tasks.
pub struct DaemonStatus {
    status: Mutex<Status>,
    pub sinks: Mutex<Vec<Arc<SinkStats>>>,
    pub writer: Arc<WriterStats>,
    pub db_path: PathBuf,
    pub site_id: String,
    pub started: Instant,
    /// Counters of the live zenoh source (refreshed by its forwarder), if one runs.
    pub live: Mutex<Option<crate::source::zenoh::LiveStats>>,
    /// The continuous-calibration worker's status, if calibration runs.
    pub calibration: Mutex<Option<Arc<Mutex<super::calibration::CalibrationStatus>>>>,
}

impl DaemonStatus {
    pub fn new(db_path: PathBuf, site_id: String, writer: Arc<WriterStats>) -> DaemonStatus {
        DaemonStatus {
            status: Mutex::new(Status::default()),
            sinks: Mutex::new(Vec::new()),
            writer,
            db_path,
            site_id,
            started: Instant::now(),
            live: Mutex::new(None),
            calibration: Mutex::new(None),
        }
    }

    /// Locks the status (a poisoned lock still yields the data: the status is plain counters).
    pub fn lock(&self) -> MutexGuard<'_, Status> {
        self.status.lock().unwrap_or_else(|p| p.into_inner())
    }

    pub fn sink_stats(&self) -> Vec<Arc<SinkStats>> {
        self.sinks.lock().map(|s| s.clone()).unwrap_or_default()
    }
}
