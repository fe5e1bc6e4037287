//! The single SQLite writer thread. Everything that changes the database goes through its
//! bounded command channel ([`WRITER_QUEUE`] commands; a full channel makes the pipeline wait,
//! which slows a replay and, for live sources, lets their ring buffers drop and count). After
//! each committed batch with notifications it calls `on_commit` (the dispatcher's doorbell).
//! A failed commit (disk full, I/O error) is logged and counted; the thread keeps running.

use super::{Batch, Retention, Store};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use tokio::sync::{mpsc, oneshot};

/// Capacity of the writer's command channel.
pub const WRITER_QUEUE: usize = 64;

/// A command for the writer.
#[derive(Debug)]
pub enum WriterCmd {
    /// Commit one analysis batch.
    Batch(Box<Batch>),
    /// A sink delivered `seq`: remove it from that sink's outbox.
    Delivered { sink: String, seq: u64 },
    /// Delete rows older than the retention ages relative to `now_ns`.
    Retention { now_ns: i64, retention: Retention },
    /// Reply once everything before this command is committed.
    Flush(oneshot::Sender<()>),
}

/// Counters of the writer.
#[derive(Debug, Default)]
pub struct WriterStats {
    pub commits: AtomicU64,
    pub errors: AtomicU64,
    pub retention_deleted: AtomicU64,
}

/// Most outbox deletions committed in one transaction.
pub const DELIVERED_RUN: usize = 1024;

/// Starts the writer thread. It ends when every sender is dropped (after a final WAL checkpoint).
pub fn spawn(
    mut store: Store,
    sinks: Vec<String>,
    mut rx: mpsc::Receiver<WriterCmd>,
    on_commit: Box<dyn Fn() + Send>,
    stats: Arc<WriterStats>,
) -> std::io::Result<JoinHandle<()>> {
    std::thread::Builder::new().name("sqlite-writer".into()).spawn(move || {
        let mut next: Option<WriterCmd> = None;
        while let Some(cmd) = next.take().or_else(|| rx.blocking_recv()) {
            match cmd {
                WriterCmd::Batch(b) => match store.commit(&b, &sinks) {
                    Ok(()) => {
                        stats.commits.fetch_add(1, Ordering::Relaxed);
                        if !b.notifications.is_empty() {
                            on_commit();
                        }
                    }
                    Err(e) => {
                        stats.errors.fetch_add(1, Ordering::Relaxed);
                        tracing::error!(error = %e, "sqlite commit failed; batch lost");
                    }
                },
                WriterCmd::Delivered { sink, seq } => {
                    // Coalesce the deliveries already queued (an alert burst reports hundreds)
                    // into one transaction; the first other command ends the run and is handled
                    // next, in order.
                    let mut rows = vec![(sink, seq)];
                    while rows.len() < DELIVERED_RUN {
                        match rx.try_recv() {
                            Ok(WriterCmd::Delivered { sink, seq }) => rows.push((sink, seq)),
                            Ok(other) => {
                                next = Some(other);
                                break;
                            }
                            Err(_) => break,
                        }
                    }
                    if let Err(e) = store.delivered_many(&rows) {
                        stats.errors.fetch_add(1, Ordering::Relaxed);
                        tracing::error!(error = %e, rows = rows.len(), "outbox delete failed");
                    }
                }
                WriterCmd::Retention { now_ns, retention } => {
                    match store.apply_retention(now_ns, &retention) {
                        Ok(n) => {
                            stats.retention_deleted.fetch_add(n as u64, Ordering::Relaxed);
                        }
                        Err(e) => {
                            stats.errors.fetch_add(1, Ordering::Relaxed);
                            tracing::error!(error = %e, "retention failed");
                        }
                    }
                }
                WriterCmd::Flush(done) => {
                    let _ = done.send(());
                }
            }
        }
        if let Err(e) = store.checkpoint() {
            tracing::warn!(error = %e, "final WAL checkpoint failed");
        }
    })
}
