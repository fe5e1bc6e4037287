//! Read-side queries of the SQLite history: what the HTTP API shows, the outbox a sink thread
//! delivers from, and what the writer restores on start. Each takes a connection (usually
//! [`super::open_reader`]) and returns plain rows; JSON documents stay JSON.

use super::{sq, StoreError};
use crate::alert::Notification;
use rusqlite::{params, Connection};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// An event as the API lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventListItem {
    pub id: i64,
    pub sensor: String,
    pub start_ns: i64,
    pub end_ns: i64,
    pub trigger_ns: i64,
    pub class: String,
    pub max_level_db: Option<f64>,
    pub worst_status: Option<String>,
    pub worst_margin_db: Option<f64>,
    pub mcap_file: Option<String>,
}

/// An alert history row as the API lists it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AlertListItem {
    pub seq: i64,
    pub key: String,
    pub sensor: String,
    pub criterion: String,
    pub band: Option<String>,
    pub severity: String,
    pub status: String,
    pub value: Option<f64>,
    pub limit: Option<f64>,
    pub unit: Option<String>,
    pub starts_at_ns: i64,
    pub ends_at_ns: Option<i64>,
}

pub(crate) fn engine_state_json(c: &Connection, p: &Path) -> Result<Option<String>, StoreError> {
    let mut st = c
        .prepare("SELECT json FROM alert_state WHERE id = 1")
        .map_err(sq(p, "reading the alert state"))?;
    let mut rows = st.query([]).map_err(sq(p, "reading the alert state"))?;
    match rows.next().map_err(sq(p, "reading the alert state"))? {
        Some(r) => Ok(Some(r.get(0).map_err(sq(p, "reading the alert state"))?)),
        None => Ok(None),
    }
}

pub(crate) fn progress(c: &Connection, p: &Path) -> Result<BTreeMap<String, i64>, StoreError> {
    sensor_times(c, p, "SELECT sensor, t_ns FROM progress")
}

/// A (sensor, time ns) query as a map.
pub(crate) fn sensor_times(
    c: &Connection,
    p: &Path,
    sql: &str,
) -> Result<BTreeMap<String, i64>, StoreError> {
    let what = format!("reading `{sql}`");
    let mut st = c.prepare(sql).map_err(sq(p, &what))?;
    let rows = st
        .query_map([], |r| Ok((r.get::<_, String>(0)?, r.get::<_, i64>(1)?)))
        .map_err(sq(p, &what))?;
    rows.collect::<Result<BTreeMap<_, _>, _>>().map_err(sq(p, &what))
}

/// The most recent events (newest first).
pub fn events(c: &Connection, p: &Path, limit: u32) -> Result<Vec<EventListItem>, StoreError> {
    let mut st = c
        .prepare(
            "SELECT id, sensor, start_ns, end_ns, trigger_ns, class, max_level_db, worst_status,
             worst_margin_db, mcap_file FROM events ORDER BY start_ns DESC, id DESC LIMIT ?1",
        )
        .map_err(sq(p, "listing events"))?;
    let rows = st
        .query_map([limit], |r| {
            Ok(EventListItem {
                id: r.get(0)?,
                sensor: r.get(1)?,
                start_ns: r.get(2)?,
                end_ns: r.get(3)?,
                trigger_ns: r.get(4)?,
                class: r.get(5)?,
                max_level_db: r.get(6)?,
                worst_status: r.get(7)?,
                worst_margin_db: r.get(8)?,
                mcap_file: r.get(9)?,
            })
        })
        .map_err(sq(p, "listing events"))?;
    rows.collect::<Result<Vec<_>, _>>().map_err(sq(p, "listing events"))
}

/// The alert history (newest first).
pub fn alerts(c: &Connection, p: &Path, limit: u32) -> Result<Vec<AlertListItem>, StoreError> {
    let mut st = c
        .prepare(
            "SELECT seq, key, sensor, criterion, band, severity, status, value, limit_value, unit,
             starts_at_ns, ends_at_ns FROM alerts ORDER BY seq DESC LIMIT ?1",
        )
        .map_err(sq(p, "listing alerts"))?;
    let rows = st
        .query_map([limit], |r| {
            Ok(AlertListItem {
                seq: r.get(0)?,
                key: r.get(1)?,
                sensor: r.get(2)?,
                criterion: r.get(3)?,
                band: r.get(4)?,
                severity: r.get(5)?,
                status: r.get(6)?,
                value: r.get(7)?,
                limit: r.get(8)?,
                unit: r.get(9)?,
                starts_at_ns: r.get(10)?,
                ends_at_ns: r.get(11)?,
            })
        })
        .map_err(sq(p, "listing alerts"))?;
    rows.collect::<Result<Vec<_>, _>>().map_err(sq(p, "listing alerts"))
}

/// Notifications waiting for `sink` with `seq > after`, oldest first.
pub fn pending(
    c: &Connection,
    p: &Path,
    sink: &str,
    after: u64,
    limit: u32,
) -> Result<Vec<Notification>, StoreError> {
    let mut st = c
        .prepare_cached(
            "SELECT json FROM outbox WHERE sink = ?1 AND seq > ?2 ORDER BY seq LIMIT ?3",
        )
        .map_err(sq(p, "reading the outbox"))?;
    let rows = st
        .query_map(params![sink, after as i64, limit], |r| r.get::<_, String>(0))
        .map_err(sq(p, "reading the outbox"))?;
    let mut out = Vec::new();
    for js in rows {
        let js = js.map_err(sq(p, "reading the outbox"))?;
        out.push(serde_json::from_str(&js).map_err(|source| StoreError::Json {
            path: p.to_path_buf(),
            what: "decoding an outbox notification".into(),
            source,
        })?);
    }
    Ok(out)
}

/// Number of notifications waiting for `sink`.
pub fn outbox_len(c: &Connection, p: &Path, sink: &str) -> Result<u64, StoreError> {
    c.prepare_cached("SELECT COUNT(*) FROM outbox WHERE sink = ?1")
        .and_then(|mut st| st.query_row([sink], |r| r.get::<_, i64>(0)))
        .map(|n| n.max(0) as u64)
        .map_err(sq(p, "counting the outbox"))
}
