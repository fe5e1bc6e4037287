//! The alert dispatcher: one thread per sink, fed from the durable SQLite outbox.
//!
//! Notifications are committed to the outbox (one row per notification × sink) in the same
//! transaction as the alert state that produced them (`sqlite::Store::commit`). Each sink thread
//! reads its own rows in `seq` order through a read-only connection and delivers them one by
//! one; a delivered row is reported through `on_delivered` (the daemon forwards it to the
//! single writer, which deletes it). Nothing is lost: a sink that is down keeps its rows, a
//! `kill -9` keeps them, and a restart delivers them (at least once; `seq` lets a sink drop
//! duplicates). A failing sink never stalls the pipeline, because the pipeline only writes the
//! outbox; the per-sink "queue" is the doorbell (a bounded channel of capacity 1: a full bell
//! is already rung) plus the outbox rows, read [`DispatchOptions::batch`] at a time.
//!
//! [`SinkError::Transient`] is retried with exponential backoff (from `backoff_initial`,
//! doubling up to `backoff_max`) on the same notification, preserving order;
//! [`SinkError::Permanent`] is logged, counted as a failure and dropped from that sink's outbox.
//! On shutdown each thread keeps delivering until its outbox is empty or the deadline passes,
//! then flushes its sink.

use super::sqlite::{open_reader, query};
use super::{AlertSink, SinkError};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Dispatcher settings.
#[derive(Debug, Clone)]
pub struct DispatchOptions {
    /// The database holding the outbox.
    pub db: PathBuf,
    pub backoff_initial: Duration,
    pub backoff_max: Duration,
    /// How often a thread looks at the outbox without a doorbell.
    pub poll: Duration,
    /// Rows read per outbox query.
    pub batch: u32,
}

impl DispatchOptions {
    pub fn new(db: PathBuf) -> DispatchOptions {
        DispatchOptions {
            db,
            backoff_initial: Duration::from_millis(200),
            backoff_max: Duration::from_secs(30),
            poll: Duration::from_secs(1),
            batch: 64,
        }
    }
}

/// Per-sink counters (for `/metrics`).
#[derive(Debug, Default)]
pub struct SinkStats {
    pub name: String,
    /// Rows waiting in this sink's outbox (as of the last look).
    pub queued: AtomicU64,
    pub delivered: AtomicU64,
    pub retries: AtomicU64,
    /// Permanent failures (dropped) plus outbox read errors.
    pub failures: AtomicU64,
}

/// Callback for a delivered notification: (sink name, seq).
pub type OnDelivered = Arc<dyn Fn(&str, u64) + Send + Sync>;

/// The running dispatcher.
pub struct Dispatcher {
    threads: Vec<JoinHandle<()>>,
    bells: Vec<SyncSender<()>>,
    stats: Vec<Arc<SinkStats>>,
    stop: Arc<AtomicBool>,
    deadline: Arc<Mutex<Option<Instant>>>,
}

impl Dispatcher {
    /// Starts one thread per sink.
    pub fn start(
        sinks: Vec<Box<dyn AlertSink>>,
        opts: DispatchOptions,
        on_delivered: OnDelivered,
    ) -> std::io::Result<Dispatcher> {
        let stop = Arc::new(AtomicBool::new(false));
        let deadline = Arc::new(Mutex::new(None));
        let mut d = Dispatcher { threads: vec![], bells: vec![], stats: vec![], stop, deadline };
        for sink in sinks {
            let (tx, rx) = sync_channel(1);
            let stats =
                Arc::new(SinkStats { name: sink.name().to_string(), ..SinkStats::default() });
            let w = Worker {
                sink,
                rx,
                stats: stats.clone(),
                opts: opts.clone(),
                stop: d.stop.clone(),
                deadline: d.deadline.clone(),
                on_delivered: on_delivered.clone(),
                last_seq: 0,
            };
            let h = std::thread::Builder::new()
                .name(format!("sink-{}", stats.name))
                .spawn(move || w.run())?;
            d.threads.push(h);
            d.bells.push(tx);
            d.stats.push(stats);
        }
        Ok(d)
    }

    /// Rings every sink's doorbell (new rows in the outbox).
    pub fn notify(&self) {
        for b in &self.bells {
            match b.try_send(()) {
                Ok(()) | Err(TrySendError::Full(())) | Err(TrySendError::Disconnected(())) => {}
            }
        }
    }

    /// A doorbell closure for the SQLite writer.
    pub fn doorbell(&self) -> Box<dyn Fn() + Send> {
        let bells = self.bells.clone();
        Box::new(move || {
            for b in &bells {
                let _ = b.try_send(());
            }
        })
    }

    pub fn stats(&self) -> Vec<Arc<SinkStats>> {
        self.stats.clone()
    }

    /// Stops: each thread delivers what is pending until `grace` has passed, flushes, ends.
    pub fn shutdown(self, grace: Duration) {
        if let Ok(mut d) = self.deadline.lock() {
            *d = Some(Instant::now() + grace);
        }
        self.stop.store(true, Ordering::SeqCst);
        self.notify();
        for t in self.threads {
            let _ = t.join();
        }
    }
}

struct Worker {
    sink: Box<dyn AlertSink>,
    rx: Receiver<()>,
    stats: Arc<SinkStats>,
    opts: DispatchOptions,
    stop: Arc<AtomicBool>,
    deadline: Arc<Mutex<Option<Instant>>>,
    on_delivered: OnDelivered,
    last_seq: u64,
}

impl Worker {
    fn past_deadline(&self) -> bool {
        self.stop.load(Ordering::SeqCst)
            && self.deadline.lock().ok().and_then(|d| *d).is_some_and(|d| Instant::now() >= d)
    }

    fn run(mut self) {
        let name = self.stats.name.clone();
        let mut conn = None;
        loop {
            if conn.is_none() {
                conn = open_reader(&self.opts.db)
                    .map_err(
                        |e| tracing::debug!(sink = %name, error = %e, "outbox not readable yet"),
                    )
                    .ok();
            }
            let mut drained = true;
            if let Some(c) = &conn {
                let _ = query::outbox_len(c, &self.opts.db, &name)
                    .map(|n| self.stats.queued.store(n, Ordering::Relaxed));
                match query::pending(c, &self.opts.db, &name, self.last_seq, self.opts.batch) {
                    Ok(rows) => {
                        drained = (rows.len() as u32) < self.opts.batch;
                        for n in rows {
                            if !self.deliver(&n) {
                                drained = false;
                                break;
                            }
                        }
                    }
                    Err(e) => {
                        self.stats.failures.fetch_add(1, Ordering::Relaxed);
                        tracing::error!(sink = %name, error = %e, "reading the outbox failed");
                    }
                }
            }
            if self.stop.load(Ordering::SeqCst) && (drained || self.past_deadline()) {
                break;
            }
            if !drained {
                continue;
            }
            match self.rx.recv_timeout(self.opts.poll) {
                Ok(()) | Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => {
                    if self.stop.load(Ordering::SeqCst) {
                        break;
                    }
                    std::thread::sleep(self.opts.poll);
                }
            }
        }
        if let Err(e) = self.sink.flush() {
            tracing::warn!(sink = %name, error = %e, "flush on shutdown failed");
        }
    }

    /// Delivers one notification with retries; false if it gave up because of the deadline.
    fn deliver(&mut self, n: &crate::alert::Notification) -> bool {
        let mut backoff = self.opts.backoff_initial;
        loop {
            match self.sink.deliver(n) {
                Ok(()) => {
                    self.stats.delivered.fetch_add(1, Ordering::Relaxed);
                    self.done(n.seq);
                    return true;
                }
                Err(SinkError::Permanent { sink, reason }) => {
                    self.stats.failures.fetch_add(1, Ordering::Relaxed);
                    tracing::error!(sink, reason, seq = n.seq, key = %n.key,
                        "notification can never be delivered; dropped");
                    self.done(n.seq);
                    return true;
                }
                Err(SinkError::Transient { sink, reason }) => {
                    self.stats.retries.fetch_add(1, Ordering::Relaxed);
                    tracing::warn!(
                        sink,
                        reason,
                        seq = n.seq,
                        retry_in_ms = backoff.as_millis() as u64,
                        "delivery failed; retrying"
                    );
                    let until = Instant::now() + backoff;
                    while Instant::now() < until {
                        if self.past_deadline() {
                            return false;
                        }
                        std::thread::sleep(Duration::from_millis(20).min(backoff));
                    }
                    backoff = (backoff * 2).min(self.opts.backoff_max);
                }
            }
        }
    }

    fn done(&mut self, seq: u64) {
        self.last_seq = self.last_seq.max(seq);
        (self.on_delivered)(&self.stats.name, seq);
    }
}
