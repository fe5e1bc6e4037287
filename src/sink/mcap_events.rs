//! MCAP event recordings: one file per pass-by in `<state_dir>/events/`, holding the raw
//! AccelBlocks from pre- to post-trigger (written with `source::mcap_write::RecordingWriter`, so
//! `source::mcap_read` reads them back like any recording) plus derived JSON topics with JSON
//! Schemas that Foxglove can plot:
//! * `/vib/<site>/<sensor>/bands`: the event's 1/3-octave spectrum (`bands[i].nominal_hz`,
//!   `velocity_um_s`, `accel_db`), stamped at the event start;
//! * `/vib/<site>/<sensor>/stats`: RMS, peak, VLz, detector level and worst margin;
//! * `/vib/<site>/alerts`: the notifications this event produced.
//!
//! The file is written to `<name>.mcap.part` and renamed when finished, so a crash leaves no
//! half-written `.mcap` (the `.part` file is still readable up to its last chunk). File names are
//! `<sensor>-<start ns>.mcap` with `/` in sensor ids replaced by `_`.

use crate::alert::Notification;
use crate::sample::SampleBlock;
use crate::source::mcap_write::{RecordingWriter, SensorConstants, WriterOptions};
use crate::source::SourceError;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// One band of the derived spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandLevel {
    pub nominal_hz: f64,
    pub center_hz: f64,
    /// RMS velocity, µm/s.
    pub velocity_um_s: f64,
    /// RMS acceleration level, dB re 1e-6 m/s².
    pub accel_db: f64,
}

/// The summary figures of the event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventStats {
    /// RMS acceleration, m/s².
    pub rms: f64,
    /// Peak |a − mean|, m/s².
    pub peak: f64,
    pub vlz_db: Option<f64>,
    pub max_level_db: f64,
    pub worst_margin_db: Option<f64>,
    pub class: String,
}

/// What goes into one event file (owned: the daemon writes it on its event-recording thread).
#[derive(Debug, Clone)]
pub struct EventRecording {
    /// Site id and sensor name (topic parts).
    pub site: String,
    pub sensor: String,
    pub start_ns: i64,
    pub blocks: Vec<SampleBlock>,
    pub bands: Vec<BandLevel>,
    pub stats: EventStats,
    pub alerts: Vec<Notification>,
}

impl EventRecording {
    /// The file name [`write_event`] gives it.
    pub fn file_name(&self) -> String {
        file_name(&self.sensor, self.start_ns)
    }
}

const BANDS_SCHEMA: &str = r#"{"type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"bands":{"type":"array","items":{"type":"object","properties":{"nominal_hz":{"type":"number"},"center_hz":{"type":"number"},"velocity_um_s":{"type":"number"},"accel_db":{"type":"number"}}}}}}"#;
const STATS_SCHEMA: &str = r#"{"type":"object","properties":{"timestamp":{"type":"object"},"rms":{"type":"number"},"peak":{"type":"number"},"vlz_db":{"type":["number","null"]},"max_level_db":{"type":"number"},"worst_margin_db":{"type":["number","null"]},"class":{"type":"string"}}}"#;
const ALERT_SCHEMA: &str = r#"{"type":"object","properties":{"seq":{"type":"integer"},"key":{"type":"string"},"severity":{"type":"string"},"status":{"type":"string"},"value":{"type":"number"},"limit":{"type":"number"},"summary":{"type":"string"}}}"#;

#[derive(Serialize)]
struct Stamp {
    sec: i64,
    nsec: i64,
}

fn stamp(ns: i64) -> Stamp {
    Stamp { sec: ns.div_euclid(1_000_000_000), nsec: ns.rem_euclid(1_000_000_000) }
}

fn json_err(path: &Path, e: serde_json::Error) -> SourceError {
    SourceError::WriterInput { path: path.display().to_string(), reason: e.to_string() }
}

/// zstd level of event recordings. Level 1, not the default 3: a new writer allocates and clears
/// a fresh zstd context, and there is one file per pass-by and sensor. Measured on the one-hour
/// 16-sensor replay (480 files): the context is 3.66 MB at level 3 and 1.37 MB at level 1
/// (strace), setting it up was ≈ 3 % of the replay's CPU at level 3 (perf), and the 480 files
/// grew by 0.4 % (12.51 → 12.55 MB).
pub const EVENT_ZSTD_LEVEL: u32 = 1;

/// The file name of an event recording.
pub fn file_name(sensor: &str, start_ns: i64) -> String {
    let clean: String = sensor
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' })
        .collect();
    format!("{clean}-{start_ns}.mcap")
}

/// Writes one event recording into `dir`; returns the file name (not the path).
pub fn write_event(dir: &Path, ev: &EventRecording) -> Result<String, SourceError> {
    std::fs::create_dir_all(dir).map_err(|source| SourceError::Io {
        path: dir.to_path_buf(),
        what: "creating the events directory",
        source,
    })?;
    let name = ev.file_name();
    let final_path = dir.join(&name);
    let part: PathBuf = dir.join(format!("{name}.part"));
    let mut w = RecordingWriter::create(
        &part,
        &WriterOptions { level: EVENT_ZSTD_LEVEL, ..WriterOptions::default() },
    )?;
    let sensor_topic_part = ev.sensor.replace('/', "_");
    let ch = w.add_sensor(&ev.site, &sensor_topic_part, &SensorConstants::default())?;
    for b in &ev.blocks {
        w.write_sample_block(ch, b)?;
    }
    let t = ev.start_ns.max(0) as u64;
    let base = format!("/vib/{}/{}", ev.site, sensor_topic_part);
    let bands =
        w.add_json_channel(&format!("{base}/bands"), "metrovib.BandLevels", BANDS_SCHEMA)?;
    let stats =
        w.add_json_channel(&format!("{base}/stats"), "metrovib.EventStats", STATS_SCHEMA)?;
    let alerts =
        w.add_json_channel(&format!("/vib/{}/alerts", ev.site), "metrovib.Alert", ALERT_SCHEMA)?;
    let msg = serde_json::json!({ "timestamp": stamp(ev.start_ns), "bands": ev.bands });
    w.write_json(bands, t, msg.to_string().as_bytes())?;
    let mut s = serde_json::to_value(&ev.stats).map_err(|e| json_err(&part, e))?;
    if let Some(o) = s.as_object_mut() {
        o.insert("timestamp".into(), serde_json::json!(stamp(ev.start_ns)));
    }
    w.write_json(stats, t, s.to_string().as_bytes())?;
    for n in &ev.alerts {
        let js = serde_json::to_vec(n).map_err(|e| json_err(&part, e))?;
        w.write_json(alerts, t, &js)?;
    }
    w.finish()?;
    std::fs::rename(&part, &final_path).map_err(|source| SourceError::Io {
        path: final_path.clone(),
        what: "renaming the finished event recording",
        source,
    })?;
    Ok(name)
}
