//! The MCAP replay source: files (or a directory's `*.mcap`, in name order) read block by block
//! and sent as [`LiveEvent::Block`]s, exactly what a live source sends, so that replay and live
//! share one pipeline. Pacing follows log time ([`Pacer`]: real time × speed, or as fast as the
//! pipeline takes them). With `at_end = "loop"` the recording starts again with its times and
//! sample indices shifted to continue the previous pass (no false gap, no stale data time).
//! Reader errors (truncation, undecodable messages) are sent as [`LiveEvent::Malformed`].
//! A file's train log (its `/trains` topic, `source::trains`) is sent as [`LiveEvent::Train`]s
//! when the file is opened, before its blocks: it is the operator's timetable record, which a
//! live site has at the time of the passage; on a loop its times are shifted like the blocks'.
//!
//! Channel policy: the source → pipeline channel holds [`SOURCE_QUEUE`] items and a replay
//! **blocks** when it is full (nothing is dropped; the replay simply slows down).

use super::config::AtEnd;
use super::pacing::Pacer;
use super::settings::{Pacing, ReplaySource};
use crate::source::live::LiveEvent;
use crate::source::mcap_read::BlockStream;
use crate::units::TimestampNs;
use anyhow::{Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use tokio::sync::mpsc;
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

/// Capacity of the source → pipeline channel (replay: the sender waits when full).
pub const SOURCE_QUEUE: usize = 256;

/// One item on the source → pipeline channel: the event and when the source released it (for
/// the lag measurement).
#[derive(Debug, Clone)]
pub struct SourceItem {
    pub event: LiveEvent,
    pub sent: Instant,
}

/// What a replay did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReplayStats {
    pub files: usize,
    pub blocks: u64,
    pub passes: u64,
    pub errors: u64,
    /// Train log entries sent.
    pub trains: u64,
}

/// The recordings a replay path names: the file, or the directory's `*.mcap` sorted by name.
pub fn replay_files(path: &Path) -> Result<Vec<PathBuf>> {
    if path.is_dir() {
        let mut v: Vec<PathBuf> = std::fs::read_dir(path)
            .with_context(|| format!("listing replay directory {}", path.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
            .collect();
        v.sort();
        if v.is_empty() {
            anyhow::bail!("replay directory {} holds no .mcap file", path.display());
        }
        Ok(v)
    } else if path.is_file() {
        Ok(vec![path.to_path_buf()])
    } else {
        anyhow::bail!("replay source {} does not exist", path.display())
    }
}

/// Runs one replay source until it ends (`at_end = "stop"`) or `cancel` fires.
pub async fn run_replay(
    cfg: ReplaySource,
    tx: mpsc::Sender<SourceItem>,
    cancel: CancellationToken,
) -> Result<ReplayStats> {
    let files = replay_files(&cfg.path)?;
    let speed = match cfg.pacing {
        Pacing::Fast => None,
        Pacing::Realtime { speed } => Some(speed),
    };
    let mut pacer = Pacer::new(speed);
    let mut stats = ReplayStats { files: files.len(), ..ReplayStats::default() };
    let mut t_offset: i64 = 0;
    let mut idx_offset: BTreeMap<String, u64> = BTreeMap::new();
    loop {
        let mut first_t: Option<i64> = None;
        let mut last_end: Option<i64> = None;
        let mut idx_span: BTreeMap<String, (u64, u64)> = BTreeMap::new();
        for file in &files {
            let mut stream = match BlockStream::open(file) {
                Ok(s) => s,
                Err(e) => {
                    stats.errors += 1;
                    let ev = LiveEvent::Malformed {
                        key: file.display().to_string(),
                        reason: e.to_string(),
                        at: TimestampNs(t_offset),
                    };
                    if send(&tx, ev, &cancel).await.is_err() {
                        return Ok(stats);
                    }
                    continue;
                }
            };
            let (log, problems) = crate::source::trains::read_trains(file);
            for reason in problems {
                stats.errors += 1;
                let ev = LiveEvent::Malformed {
                    key: file.display().to_string(),
                    reason,
                    at: TimestampNs(t_offset),
                };
                if send(&tx, ev, &cancel).await.is_err() {
                    return Ok(stats);
                }
            }
            for mut t in log {
                t.time_ns += t_offset;
                stats.trains += 1;
                if send(&tx, LiveEvent::Train(t), &cancel).await.is_err() {
                    return Ok(stats);
                }
            }
            while let Some(item) = stream.next() {
                // the file pages already decoded leave the resident set (a replay of a long
                // file would otherwise end with the whole file resident)
                stream.release_read_pages();
                let ev = match item {
                    Ok(mut b) => {
                        let span = idx_span
                            .entry(b.sensor_id.clone())
                            .or_insert((b.first_sample_index, b.first_sample_index));
                        span.1 = span.1.max(b.first_sample_index + b.len() as u64);
                        first_t = Some(first_t.map_or(b.t0.0, |f| f.min(b.t0.0)));
                        let end = b.t0.add_seconds(b.duration_s()).0;
                        last_end = Some(last_end.map_or(end, |l| l.max(end)));
                        b.t0 = TimestampNs(b.t0.0 + t_offset);
                        b.first_sample_index += idx_offset.get(&b.sensor_id).copied().unwrap_or(0);
                        if let Some(due) = pacer.due(b.t0, Instant::now()) {
                            tokio::select! {
                                _ = tokio::time::sleep_until(due) => {}
                                _ = cancel.cancelled() => return Ok(stats),
                            }
                        }
                        stats.blocks += 1;
                        LiveEvent::Block(b)
                    }
                    Err(e) => {
                        stats.errors += 1;
                        LiveEvent::Malformed {
                            key: file.display().to_string(),
                            reason: e.to_string(),
                            at: TimestampNs(last_end.unwrap_or(0) + t_offset),
                        }
                    }
                };
                if send(&tx, ev, &cancel).await.is_err() {
                    return Ok(stats);
                }
            }
        }
        stats.passes += 1;
        if cfg.at_end != AtEnd::Loop || stats.blocks == 0 {
            return Ok(stats);
        }
        if let (Some(f), Some(l)) = (first_t, last_end) {
            t_offset += l - f;
        }
        for (s, (lo, hi)) in idx_span {
            *idx_offset.entry(s).or_insert(0) += hi - lo;
        }
    }
}

/// Sends one event; `Err` when cancelled or the pipeline is gone.
async fn send(
    tx: &mpsc::Sender<SourceItem>,
    event: LiveEvent,
    cancel: &CancellationToken,
) -> Result<(), ()> {
    let item = SourceItem { event, sent: Instant::now() };
    tokio::select! {
        r = tx.send(item) => r.map_err(|_| ()),
        _ = cancel.cancelled() => Err(()),
    }
}
