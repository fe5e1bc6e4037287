//! The `calibration` thread and the pipeline's handle on it ([`Calibrator`]): a bounded queue
//! towards the worker (`try_send`; full: the event is dropped and counted) and a bounded channel
//! of drift statuses back (full: the status is dropped, the next supersedes it).

use super::worker::{lock, CalibrationStatus, Worker};
use crate::calibrate::DriftAlert;
use crate::monitor::calibration_passages::BackgroundMode;
use crate::monitor::passage_assembly::EventMsg;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};

/// Drift statuses the pipeline may leave undrained before the worker drops new ones.
const DRIFT_QUEUE: usize = 64;

enum ToWorker {
    Event(EventMsg),
    Train(crate::source::trains::TrainLog),
    Flush,
}

/// The pipeline's handle on the worker thread.
pub struct Calibrator {
    tx: Option<SyncSender<ToWorker>>,
    drift: Receiver<Vec<DriftAlert>>,
    pub status: Arc<Mutex<CalibrationStatus>>,
    join: Option<std::thread::JoinHandle<()>>,
    margin_db: f64,
    background: BackgroundMode,
}

impl Calibrator {
    /// Starts the worker thread.
    pub fn start(worker: Worker) -> std::io::Result<Calibrator> {
        let (tx, rx) = sync_channel::<ToWorker>(worker.settings.queue.max(1));
        let (dtx, drx) = sync_channel::<Vec<DriftAlert>>(DRIFT_QUEUE);
        let status = worker.status().clone();
        let (w_margin, w_background) = (worker.settings.margin_db, worker.settings.background);
        let join = std::thread::Builder::new().name("calibration".into()).spawn(move || {
            let mut w = worker;
            let send = |d: Vec<DriftAlert>| {
                if !d.is_empty() {
                    match dtx.try_send(d) {
                        Ok(()) => {}
                        // the pipeline is behind; the next status supersedes this one
                        Err(TrySendError::Full(_)) => {
                            tracing::debug!("drift status dropped: the pipeline has not drained")
                        }
                        // the pipeline has dropped its handle: nobody is listening any more
                        Err(TrySendError::Disconnected(_)) => {}
                    }
                }
            };
            while let Ok(msg) = rx.recv() {
                match msg {
                    ToWorker::Event(e) => send(w.on_event(e)),
                    ToWorker::Train(t) => w.on_train(t),
                    ToWorker::Flush => send(w.flush()),
                }
            }
            send(w.flush());
            let misfit = lock(w.status()).misfit_db;
            w.snapshot(misfit);
        })?;
        Ok(Calibrator {
            tx: Some(tx),
            drift: drx,
            status,
            join: Some(join),
            margin_db: w_margin,
            background: w_background,
        })
    }

    /// Offers an event; drops it (counted) when the queue is full.
    pub fn offer(&self, ev: EventMsg) {
        if let Some(tx) = &self.tx {
            if let Err(TrySendError::Full(_)) = tx.try_send(ToWorker::Event(ev)) {
                lock(&self.status).dropped += 1;
            }
        }
    }

    /// Offers a train log entry; dropped (counted with the events) when the queue is full.
    pub fn offer_train(&self, t: crate::source::trains::TrainLog) {
        if let Some(tx) = &self.tx {
            if let Err(TrySendError::Full(_)) = tx.try_send(ToWorker::Train(t)) {
                lock(&self.status).dropped += 1;
            }
        }
    }

    /// The band-selection margin over the background (`subtract` mode), dB.
    pub fn margin_db(&self) -> f64 {
        self.margin_db
    }

    /// How the background enters the calibration.
    pub fn background(&self) -> BackgroundMode {
        self.background
    }

    /// Completes the pending passage (end of a replay).
    pub fn flush(&self) {
        if let Some(tx) = &self.tx {
            if let Err(TrySendError::Full(_)) = tx.try_send(ToWorker::Flush) {
                // The queue's events complete the passage as well, or the shutdown flush does.
                tracing::debug!("calibration flush not queued: the queue is full");
            }
        }
    }

    /// Drift statuses produced since the last call.
    pub fn drain(&self) -> Vec<DriftAlert> {
        let mut out = Vec::new();
        while let Ok(d) = self.drift.try_recv() {
            out.extend(d);
        }
        out
    }

    /// Closes the queue, waits for the worker (final passage and snapshot), returns the drift
    /// statuses still pending.
    pub fn shutdown(&mut self) -> Vec<DriftAlert> {
        self.tx.take();
        if let Some(j) = self.join.take() {
            if j.join().is_err() {
                tracing::error!(
                    "the calibration thread panicked; its last passage and snapshot are lost"
                );
            }
        }
        self.drain()
    }
}
