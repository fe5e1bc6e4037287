//! The rows the monitoring stores, and how an interval value becomes one: the `intervals`,
//! `events` and `health` rows of the daemon's SQLite history (`sink::sqlite` writes them), and
//! the band values and criterion margins an interval row carries as JSON (also what the status
//! page shows of a sensor's latest interval). Pure: no IO, no clock.

use super::sensor_analysis::{EventValue, IntervalValue};
use crate::alert::HealthCondition;
use crate::units::{Decibel, LevelRef};
use serde::Serialize;

/// One interval value row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IntervalRow {
    pub sensor: String,
    pub start_ns: i64,
    pub end_ns: i64,
    pub rms: f64,
    pub peak: f64,
    pub vlz_db: Option<f64>,
    pub worst_margin_db: Option<f64>,
    pub worst_criterion: Option<String>,
    /// Band levels and margins (JSON array).
    pub bands_json: String,
}

/// One pass-by event row.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventRow {
    pub sensor: String,
    pub start_ns: i64,
    pub end_ns: i64,
    pub trigger_ns: i64,
    pub class: String,
    pub max_level_db: f64,
    pub worst_status: Option<String>,
    pub worst_margin_db: Option<f64>,
    /// The event recording (file name inside `<state_dir>/events`), if written.
    pub mcap_file: Option<String>,
    /// The full `metrovib.replay/1` event document.
    pub doc_json: String,
}

/// One health finding row (a data problem, or a health alert state change).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HealthRow {
    pub sensor: String,
    pub condition: HealthCondition,
    pub at_ns: i64,
    pub count: u64,
    pub detail: String,
}

/// One band of a sensor's latest interval.
#[derive(Debug, Clone, Serialize)]
pub struct BandValue {
    pub nominal_hz: f64,
    pub center_hz: f64,
    pub velocity_rms: f64,
    pub accel_db: f64,
    pub resolved: bool,
}

/// One criterion of a sensor's latest interval.
#[derive(Debug, Clone, Serialize)]
pub struct MarginValue {
    pub criterion: String,
    pub status: String,
    pub worst_margin_db: Option<f64>,
    pub worst_band_hz: Option<f64>,
}

/// What an interval row carries as JSON (`bands_json`).
#[derive(Debug, Clone, Serialize)]
struct IntervalBands<'a> {
    assessments: &'a [MarginValue],
    bands: &'a [BandValue],
}

/// An interval value in storage form: its row, and the band values and criterion margins the
/// row carries as JSON (the status page shows the same).
#[derive(Debug, Clone)]
pub struct StoredInterval {
    pub row: IntervalRow,
    pub bands: Vec<BandValue>,
    pub margins: Vec<MarginValue>,
}

/// The storage form of an interval value. The JSON is written through `serde_json::Value`, so
/// its keys are sorted (the form the `intervals` table has always held).
pub fn interval_row(iv: &IntervalValue) -> Result<StoredInterval, serde_json::Error> {
    let s = &iv.spectrum;
    let bands: Vec<BandValue> = (0..s.bands.len())
        .map(|i| BandValue {
            nominal_hz: s.bands[i].nominal_hz,
            center_hz: s.bands[i].center_hz,
            velocity_rms: s.velocity_rms[i],
            accel_db: Decibel::from_rms(s.accel_rms[i], LevelRef::Accel1um).value,
            resolved: s.resolved[i],
        })
        .collect();
    let margins: Vec<MarginValue> = iv
        .assessments
        .iter()
        .map(|a| MarginValue {
            criterion: a.criterion_id.clone(),
            status: a.status.name().to_string(),
            worst_margin_db: a.worst_margin_db,
            worst_band_hz: a.worst_band_nominal_hz,
        })
        .collect();
    let worst = margins
        .iter()
        .filter_map(|m| m.worst_margin_db.map(|w| (w, m.criterion.clone())))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let bands_json =
        serde_json::to_value(IntervalBands { assessments: &margins, bands: &bands })?.to_string();
    let row = IntervalRow {
        sensor: iv.sensor.clone(),
        start_ns: iv.start.0,
        end_ns: iv.end.0,
        rms: iv.rms,
        peak: iv.peak,
        vlz_db: iv.vlz_db,
        worst_margin_db: worst.as_ref().map(|w| w.0),
        worst_criterion: worst.map(|w| w.1),
        bands_json,
    };
    Ok(StoredInterval { row, bands, margins })
}

/// The worst criterion margin of an event (dB, with that criterion's status), if any was
/// assessed.
pub fn event_worst(ev: &EventValue) -> Option<(f64, String)> {
    ev.doc
        .assessments
        .iter()
        .filter_map(|a| a.worst_margin_db.map(|m| (m, a.status.clone())))
        .min_by(|a, b| a.0.total_cmp(&b.0))
}

/// The storage form of an event, with the name of its event recording if one is written.
pub fn event_row(
    ev: &EventValue,
    mcap_file: Option<String>,
) -> Result<EventRow, serde_json::Error> {
    let worst = event_worst(ev);
    Ok(EventRow {
        sensor: ev.sensor.clone(),
        start_ns: ev.start.0,
        end_ns: ev.end.0,
        trigger_ns: ev.trigger.0,
        class: ev.doc.class.clone(),
        max_level_db: ev.doc.max_level_db,
        worst_status: worst.as_ref().map(|w| w.1.clone()),
        worst_margin_db: worst.map(|w| w.0),
        mcap_file,
        doc_json: serde_json::to_string(&ev.doc)?,
    })
}
