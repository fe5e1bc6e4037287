//! The SQLite history and the durable alert outbox (rusqlite, bundled SQLite).
//!
//! One database file per daemon (`<state_dir>/metrovib.sqlite`), WAL journal with
//! `synchronous=NORMAL`: a commit is durable against a process crash (`kill -9`) at once and
//! against power loss at the next checkpoint. Exactly one thread writes ([`writer`]): every
//! analysis batch (the interval values, events, health findings and alert notifications of one
//! step, the serialised alert-engine state and the per-sensor resume points) is one
//! transaction, so a crash loses at most the batch being built (the current interval) and never
//! leaves alerts without the engine state that produced them (no duplicates on restart).
//!
//! Tables: `schema_version`, `intervals`, `events`, `alerts` (the alert history, one row per
//! notification, `seq` unique), `health`, `alert_state` (one row, JSON), `outbox` (one row per
//! notification × sink, deleted when that sink delivered it), `progress` (resume point per
//! sensor: the end of its last committed interval), `restart` (where a restarted replay
//! re-analyses from: earlier than the resume point while a pass-by was being tracked; a
//! database without it restarts at the resume point). Retention deletes rows older than a
//! configured age (data time). Read-side queries for the HTTP API and the dispatcher live in
//! [`query`]; they open their own connections (WAL readers never block the writer).
//!
//! # Storage and delivery
//!
//! One SQLite file (`state/metrovib.sqlite`, WAL, `synchronous=NORMAL`, one writer thread) holds
//! `intervals`, `events` (with the event's MCAP file name and its full `metrovib.replay/1` event
//! document), `alerts` (the history), `health`, `alert_state` (the engine state, JSON), `outbox`,
//! `progress` (resume point per sensor: the end of its last committed interval) and `restart`
//! (where a restarted replay re-analyses from), with retention by age. Each analysis batch —
//! rows, notifications (into the history and into the outbox once per sink), the engine state and
//! the resume points — is one transaction, committed at once when it holds notifications and
//! within 250 ms otherwise. One SQLite commit per analysis round, and outbox deletions coalesced
//! into one transaction (per-row deletes queued the next commit behind them: p99 alert latency
//! 101 ms with them, 36.6 ms without).
//!
//! Each sink has its own thread reading its outbox rows in order; transient failures retry with
//! exponential backoff (0.2 s … 30 s), a delivered row is deleted, so a sink that is down, or a
//! `kill -9`, loses nothing (at least once; dedupe by `seq`).

pub mod query;
pub mod writer;

use crate::alert::Notification;
pub use crate::monitor::rows::{EventRow, HealthRow, IntervalRow};
use rusqlite::{params, Connection, OpenFlags};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The schema version this code writes.
pub const SCHEMA_VERSION: i64 = 1;

/// The database file name inside the state directory.
pub const DB_FILE: &str = "metrovib.sqlite";

const SCHEMA: &str = "
CREATE TABLE IF NOT EXISTS schema_version (version INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS intervals (
    id INTEGER PRIMARY KEY, sensor TEXT NOT NULL, start_ns INTEGER NOT NULL,
    end_ns INTEGER NOT NULL, rms REAL, peak REAL, vlz_db REAL, worst_margin_db REAL,
    worst_criterion TEXT, bands_json TEXT NOT NULL, UNIQUE (sensor, start_ns));
CREATE INDEX IF NOT EXISTS intervals_end ON intervals (end_ns);
CREATE TABLE IF NOT EXISTS events (
    id INTEGER PRIMARY KEY, sensor TEXT NOT NULL, start_ns INTEGER NOT NULL,
    end_ns INTEGER NOT NULL, trigger_ns INTEGER NOT NULL, class TEXT NOT NULL,
    max_level_db REAL, worst_status TEXT, worst_margin_db REAL, mcap_file TEXT,
    doc_json TEXT NOT NULL, UNIQUE (sensor, trigger_ns));
CREATE INDEX IF NOT EXISTS events_start ON events (start_ns);
CREATE TABLE IF NOT EXISTS alerts (
    seq INTEGER PRIMARY KEY, key TEXT NOT NULL, sensor TEXT NOT NULL, criterion TEXT NOT NULL,
    band TEXT, severity TEXT NOT NULL, status TEXT NOT NULL, value REAL, limit_value REAL,
    unit TEXT, starts_at_ns INTEGER NOT NULL, ends_at_ns INTEGER, json TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS alerts_starts ON alerts (starts_at_ns);
CREATE TABLE IF NOT EXISTS health (
    id INTEGER PRIMARY KEY, sensor TEXT NOT NULL, condition TEXT NOT NULL,
    at_ns INTEGER NOT NULL, count INTEGER NOT NULL, detail TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS health_at ON health (at_ns);
CREATE TABLE IF NOT EXISTS alert_state (id INTEGER PRIMARY KEY CHECK (id = 1), json TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS outbox (
    sink TEXT NOT NULL, seq INTEGER NOT NULL, json TEXT NOT NULL, PRIMARY KEY (sink, seq));
CREATE TABLE IF NOT EXISTS progress (sensor TEXT PRIMARY KEY, t_ns INTEGER NOT NULL);
CREATE TABLE IF NOT EXISTS restart (sensor TEXT PRIMARY KEY, t_ns INTEGER NOT NULL);
";

/// Errors of the store, naming the database file.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("sqlite {}: {what}: {source}", path.display())]
    Sqlite { path: PathBuf, what: String, source: rusqlite::Error },
    #[error("sqlite {}: {what}: {source}", path.display())]
    Json { path: PathBuf, what: String, source: serde_json::Error },
    #[error("sqlite {}: schema version {found} is newer than this metrovib ({SCHEMA_VERSION})", path.display())]
    Version { path: PathBuf, found: i64 },
}

/// Everything one analysis step commits, atomically.
#[derive(Debug, Clone, Default)]
pub struct Batch {
    pub intervals: Vec<IntervalRow>,
    pub events: Vec<EventRow>,
    pub health: Vec<HealthRow>,
    pub notifications: Vec<Notification>,
    /// The alert engine's state after this step (JSON), if it changed.
    pub engine_state_json: Option<String>,
    /// New resume points (sensor, data time ns).
    pub progress: Vec<(String, i64)>,
    /// New restart points (sensor, data time ns), each ≤ the sensor's resume point.
    pub restart: Vec<(String, i64)>,
}

impl Batch {
    pub fn is_empty(&self) -> bool {
        self.intervals.is_empty()
            && self.events.is_empty()
            && self.health.is_empty()
            && self.notifications.is_empty()
            && self.engine_state_json.is_none()
            && self.progress.is_empty()
            && self.restart.is_empty()
    }
}

/// Maximum ages per table, ns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Retention {
    pub intervals_ns: i64,
    pub events_ns: i64,
    pub alerts_ns: i64,
    pub health_ns: i64,
}

/// The writer's connection.
pub struct Store {
    conn: Connection,
    path: PathBuf,
}

fn sq<'a>(path: &'a Path, what: &'a str) -> impl Fn(rusqlite::Error) -> StoreError + 'a {
    move |source| StoreError::Sqlite { path: path.to_path_buf(), what: what.to_string(), source }
}

impl Store {
    /// Opens (creating if needed) the database: WAL, `synchronous=NORMAL`, schema.
    pub fn open(path: &Path) -> Result<Store, StoreError> {
        let conn = Connection::open(path).map_err(sq(path, "opening"))?;
        conn.busy_timeout(Duration::from_secs(5)).map_err(sq(path, "setting busy_timeout"))?;
        conn.pragma_update(None, "journal_mode", "WAL").map_err(sq(path, "enabling WAL"))?;
        conn.pragma_update(None, "synchronous", "NORMAL").map_err(sq(path, "synchronous"))?;
        conn.pragma_update(None, "cache_size", CACHE_KIB).map_err(sq(path, "cache_size"))?;
        conn.execute_batch(SCHEMA).map_err(sq(path, "creating the schema"))?;
        let found: Option<i64> = conn
            .query_row("SELECT MAX(version) FROM schema_version", [], |r| r.get(0))
            .map_err(sq(path, "reading the schema version"))?;
        match found {
            None => {
                conn.execute("INSERT INTO schema_version (version) VALUES (?1)", [SCHEMA_VERSION])
                    .map_err(sq(path, "writing the schema version"))?;
            }
            Some(v) if v > SCHEMA_VERSION => {
                return Err(StoreError::Version { path: path.to_path_buf(), found: v })
            }
            Some(_) => {}
        }
        Ok(Store { conn, path: path.to_path_buf() })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The persisted alert-engine state (JSON), if any.
    pub fn engine_state_json(&self) -> Result<Option<String>, StoreError> {
        query::engine_state_json(&self.conn, &self.path)
    }

    /// Resume points per sensor.
    pub fn progress(&self) -> Result<std::collections::BTreeMap<String, i64>, StoreError> {
        query::progress(&self.conn, &self.path)
    }

    /// Restart points per sensor (see the `restart` table).
    pub fn restart_points(&self) -> Result<std::collections::BTreeMap<String, i64>, StoreError> {
        query::sensor_times(&self.conn, &self.path, "SELECT sensor, t_ns FROM restart")
    }

    /// Per sensor, the end of its latest stored event, ns: a re-analysed pass-by that triggers
    /// before it was already stored.
    pub fn event_ends(&self) -> Result<std::collections::BTreeMap<String, i64>, StoreError> {
        query::sensor_times(
            &self.conn,
            &self.path,
            "SELECT sensor, MAX(end_ns) FROM events GROUP BY sensor",
        )
    }

    /// Commits one batch in one transaction; each notification is queued in the outbox for
    /// every sink in `sinks`.
    pub fn commit(&mut self, b: &Batch, sinks: &[String]) -> Result<(), StoreError> {
        let path = self.path.clone();
        let tx = self.conn.transaction().map_err(sq(&path, "beginning a transaction"))?;
        {
            let mut st = tx
                .prepare_cached(
                    "INSERT OR REPLACE INTO intervals (sensor, start_ns, end_ns, rms, peak, vlz_db,
                     worst_margin_db, worst_criterion, bands_json) VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9)",
                )
                .map_err(sq(&path, "preparing the interval insert"))?;
            for r in &b.intervals {
                st.execute(params![
                    r.sensor,
                    r.start_ns,
                    r.end_ns,
                    r.rms,
                    r.peak,
                    r.vlz_db,
                    r.worst_margin_db,
                    r.worst_criterion,
                    r.bands_json
                ])
                .map_err(sq(&path, "inserting an interval"))?;
            }
            let mut st = tx
                .prepare_cached(
                    "INSERT OR IGNORE INTO events (sensor, start_ns, end_ns, trigger_ns, class,
                     max_level_db, worst_status, worst_margin_db, mcap_file, doc_json)
                     VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10)",
                )
                .map_err(sq(&path, "preparing the event insert"))?;
            for r in &b.events {
                st.execute(params![
                    r.sensor,
                    r.start_ns,
                    r.end_ns,
                    r.trigger_ns,
                    r.class,
                    r.max_level_db,
                    r.worst_status,
                    r.worst_margin_db,
                    r.mcap_file,
                    r.doc_json
                ])
                .map_err(sq(&path, "inserting an event"))?;
            }
            let mut st = tx
                .prepare_cached(
                    "INSERT INTO health (sensor, condition, at_ns, count, detail) VALUES (?1,?2,?3,?4,?5)",
                )
                .map_err(sq(&path, "preparing the health insert"))?;
            for r in &b.health {
                st.execute(params![
                    r.sensor,
                    r.condition.as_str(),
                    r.at_ns,
                    r.count as i64,
                    r.detail
                ])
                .map_err(sq(&path, "inserting a health row"))?;
            }
            let mut al = tx
                .prepare_cached(
                    "INSERT OR IGNORE INTO alerts (seq, key, sensor, criterion, band, severity, status,
                     value, limit_value, unit, starts_at_ns, ends_at_ns, json)
                     VALUES (?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13)",
                )
                .map_err(sq(&path, "preparing the alert insert"))?;
            let mut ob = tx
                .prepare_cached("INSERT OR IGNORE INTO outbox (sink, seq, json) VALUES (?1,?2,?3)")
                .map_err(sq(&path, "preparing the outbox insert"))?;
            for n in &b.notifications {
                let json = serde_json::to_string(n).map_err(|source| StoreError::Json {
                    path: path.clone(),
                    what: format!("serialising notification {}", n.seq),
                    source,
                })?;
                let status = match n.status {
                    crate::alert::AlertStatus::Raised => "raised",
                    crate::alert::AlertStatus::Cleared => "cleared",
                };
                al.execute(params![
                    n.seq as i64,
                    n.key,
                    n.sensor,
                    n.criterion.to_string(),
                    n.band,
                    n.severity.as_str(),
                    status,
                    n.value,
                    n.limit,
                    n.unit,
                    n.starts_at_ns,
                    n.ends_at_ns,
                    json
                ])
                .map_err(sq(&path, "inserting an alert"))?;
                for s in sinks {
                    ob.execute(params![s, n.seq as i64, json])
                        .map_err(sq(&path, "queueing in the outbox"))?;
                }
            }
            if let Some(js) = &b.engine_state_json {
                tx.execute("INSERT OR REPLACE INTO alert_state (id, json) VALUES (1, ?1)", [js])
                    .map_err(sq(&path, "saving the alert state"))?;
            }
            let mut pr = tx
                .prepare_cached("INSERT OR REPLACE INTO progress (sensor, t_ns) VALUES (?1, ?2)")
                .map_err(sq(&path, "preparing the progress update"))?;
            for (s, t) in &b.progress {
                pr.execute(params![s, t]).map_err(sq(&path, "saving progress"))?;
            }
            let mut rs = tx
                .prepare_cached("INSERT OR REPLACE INTO restart (sensor, t_ns) VALUES (?1, ?2)")
                .map_err(sq(&path, "preparing the restart update"))?;
            for (s, t) in &b.restart {
                rs.execute(params![s, t]).map_err(sq(&path, "saving restart points"))?;
            }
        }
        tx.commit().map_err(sq(&path, "committing"))
    }

    /// Removes delivered notifications (sink, seq) from the sinks' outboxes, in one transaction:
    /// the writer coalesces the deliveries that queue up during an alert burst (one commit
    /// instead of one per row).
    pub fn delivered_many(&mut self, rows: &[(String, u64)]) -> Result<(), StoreError> {
        let tx = self.conn.transaction().map_err(sq(&self.path, "deleting from the outbox"))?;
        {
            let mut st = tx
                .prepare_cached("DELETE FROM outbox WHERE sink = ?1 AND seq = ?2")
                .map_err(sq(&self.path, "deleting from the outbox"))?;
            for (sink, seq) in rows {
                st.execute(params![sink, *seq as i64])
                    .map_err(sq(&self.path, "deleting from the outbox"))?;
            }
        }
        tx.commit().map_err(sq(&self.path, "deleting from the outbox"))
    }

    /// Deletes rows older than the retention ages, relative to `now_ns` (data time). Returns the
    /// number of rows deleted.
    pub fn apply_retention(&mut self, now_ns: i64, r: &Retention) -> Result<usize, StoreError> {
        let mut n = 0;
        for (sql, age) in [
            ("DELETE FROM intervals WHERE end_ns < ?1", r.intervals_ns),
            ("DELETE FROM events WHERE end_ns < ?1", r.events_ns),
            ("DELETE FROM alerts WHERE starts_at_ns < ?1 AND status = 'cleared'", r.alerts_ns),
            ("DELETE FROM health WHERE at_ns < ?1", r.health_ns),
        ] {
            n += self
                .conn
                .execute(sql, [now_ns.saturating_sub(age)])
                .map_err(sq(&self.path, "applying retention"))?;
        }
        Ok(n)
    }

    /// Checkpoints the WAL into the database file (on shutdown).
    pub fn checkpoint(&mut self) -> Result<(), StoreError> {
        self.conn
            .execute_batch("PRAGMA wal_checkpoint(TRUNCATE);")
            .map_err(sq(&self.path, "checkpointing the WAL"))
    }
}

/// A read-only connection for queries (HTTP API, dispatcher).
/// Page cache per connection, as SQLite's negative-KiB form (−512 = 512 KiB). The default is
/// 2 MiB per connection; the daemon holds one writer and one reader per sink, and the caches
/// filled as the database grew, which showed as resident-memory growth in long replays.
pub const CACHE_KIB: i64 = -512;

pub fn open_reader(path: &Path) -> Result<Connection, StoreError> {
    let conn = Connection::open_with_flags(
        path,
        OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX,
    )
    .map_err(sq(path, "opening read-only"))?;
    conn.busy_timeout(Duration::from_secs(5)).map_err(sq(path, "setting busy_timeout"))?;
    conn.pragma_update(None, "cache_size", CACHE_KIB).map_err(sq(path, "cache_size"))?;
    Ok(conn)
}
