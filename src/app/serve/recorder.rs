//! The event-recording stage: one thread between the pipeline and the SQLite writer that writes
//! the MCAP event recordings of a batch, then forwards the batch to the writer.
//!
//! Why a stage and not a call in the pipeline: writing an event file (zstd, one file per pass-by
//! and sensor) took ≈ 9 % of the CPU of an accelerated replay, all of it on the pipeline's
//! thread between two analysis rounds, while the analysis threads waited. Here it runs beside
//! the next round.
//!
//! Ordering, which is what keeps a crash harmless: every command the pipeline sends to the
//! writer passes through this stage in order, and a batch is forwarded only after its event
//! files are renamed into place. So a committed event row never names a file that was not
//! written (as before, a crash can leave a finished file whose row was not committed; the
//! restart re-analyses that pass-by and writes the same file name again). A file that fails
//! is logged and counted, and its row gets no file name.
//!
//! Channel policy: [`RECORDER_QUEUE`] commands; when it is full the pipeline waits (a replay
//! slows down; live sources drop oldest upstream and count it), exactly like the writer's own
//! channel behind it.
//!
//! # Event recordings
//!
//! Event recordings (`state/events/<sensor>-<ns>.mcap`, written as `.part` and renamed when
//! finished) hold the raw AccelBlocks from pre- to post-roll plus JSON-schema topics `…/bands`,
//! `…/stats` and `/vib/<site>/alerts` for Foxglove. They are written by their own thread, the
//! event-recording stage, which sits between the pipeline and the SQLite writer: every command
//! for the writer passes through it in order, and a batch is forwarded only after its event files
//! are renamed into place, so a committed event row never names a file that does not exist (a
//! file that fails is logged, counted in `metrovib_event_recording_errors_total`, and its row
//! gets no file name). Its channel holds 16 commands; when it is full the pipeline waits, like
//! the writer's own channel (test
//! `serve_recorder::a_batch_is_forwarded_after_its_files_and_a_failed_file_loses_its_name`).
//!
//! The files are zstd level 1, not 3: one writer (and one fresh zstd context, 3.66 MB at level 3,
//! 1.37 MB at level 1) per file and sensor; the 480 files of the one-hour replay are 0.4 % larger
//! than at level 3. Writing the files beside the next round took the one-hour replay from
//! 6.4–8.3 s to 5.6–7.3 s wall on a contended host (4 runs each, alternating).

use super::status::DaemonStatus;
use crate::sink::mcap_events::{self, EventRecording};
use crate::sink::sqlite::writer::WriterCmd;
use std::path::PathBuf;
use std::sync::Arc;
use std::thread::JoinHandle;
use tokio::sync::mpsc;

/// Capacity of the stage's channel, commands (a command is one batch or one retention run).
pub const RECORDER_QUEUE: usize = 16;

/// An event file to write, and the row of the batch's `events` that names it.
#[derive(Debug)]
pub struct PendingFile {
    pub dir: PathBuf,
    /// Index into the forwarded batch's `events`.
    pub row: usize,
    pub file: EventRecording,
}

/// What the pipeline sends: files to write first, then the writer command to forward.
#[derive(Debug)]
pub struct StageCmd {
    pub files: Vec<PendingFile>,
    pub then: WriterCmd,
}

/// The running stage.
#[derive(Debug)]
pub struct Recorder {
    tx: Option<mpsc::Sender<StageCmd>>,
    thread: Option<JoinHandle<()>>,
}

/// Why a command was not taken: the stage (or the writer behind it) is gone.
#[derive(Debug, thiserror::Error)]
#[error("the event-recording stage has stopped")]
pub struct StageGone;

impl Recorder {
    /// Starts the stage thread; it forwards to `writer` and counts into `shared`.
    pub fn spawn(
        writer: mpsc::Sender<WriterCmd>,
        shared: Arc<DaemonStatus>,
    ) -> std::io::Result<Self> {
        let (tx, mut rx) = mpsc::channel::<StageCmd>(RECORDER_QUEUE);
        let thread =
            std::thread::Builder::new().name("event-recorder".into()).spawn(move || {
                while let Some(cmd) = rx.blocking_recv() {
                    let mut then = cmd.then;
                    for f in cmd.files {
                        let ok = write(&f, &shared);
                        if let (false, WriterCmd::Batch(b)) = (ok, &mut then) {
                            if let Some(row) = b.events.get_mut(f.row) {
                                row.mcap_file = None;
                            }
                        }
                    }
                    if writer.blocking_send(then).is_err() {
                        tracing::error!("sqlite writer is gone; batch lost");
                    }
                }
            })?;
        Ok(Recorder { tx: Some(tx), thread: Some(thread) })
    }

    /// Queues a command (waits while the channel is full).
    pub async fn send(&self, cmd: StageCmd) -> Result<(), StageGone> {
        match &self.tx {
            Some(tx) => tx.send(cmd).await.map_err(|_| StageGone),
            None => Err(StageGone),
        }
    }

    /// Closes the channel and waits until everything queued is written and forwarded.
    pub async fn finish(&mut self) {
        self.tx = None;
        if let Some(t) = self.thread.take() {
            match tokio::task::spawn_blocking(move || t.join()).await {
                Ok(Ok(())) => {}
                _ => tracing::error!("event-recording stage ended abnormally"),
            }
        }
    }
}

fn write(f: &PendingFile, shared: &DaemonStatus) -> bool {
    match mcap_events::write_event(&f.dir, &f.file) {
        Ok(_) => {
            shared.lock().counters.event_recordings += 1;
            true
        }
        Err(e) => {
            shared.lock().counters.event_recording_errors += 1;
            tracing::error!(sensor = %f.file.sensor, error = %e, "event recording failed");
            false
        }
    }
}
