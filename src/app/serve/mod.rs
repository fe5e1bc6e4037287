//! `metrovib serve`: the monitoring daemon. This file wires the parts together and owns the
//! process life cycle; each part has its own file:
//!
//! * `config`: the TOML schema, validation (`check-config`) and defaults;
//! * `replay_source` + `pacing`: MCAP replay as a stream of `LiveEvent`s;
//! * `live_source`: the zenoh source's forwarder (same events, same channel; presence ids
//!   mapped, optional rolling recording, live counters for `/metrics`);
//! * `analysis` (per sensor) + `observe` + `pipeline` (the task): interval values, pass-by
//!   events, health findings, alerting, storage batches;
//! * `recorder`: the event-recording stage between the pipeline and the SQLite writer;
//! * `status` (shared state), `http`, `metrics`, `page`: the HTTP interface;
//! * `health` (statvfs, RSS), `notify` (sd-notify, watchdog);
//! * `malloc`: glibc malloc settings applied before the runtime starts (flat memory).
//!
//! Tasks and channels (all bounded):
//!
//! ```text
//!  replay/live sources ──SourceItem (256; replay blocks, live drops oldest upstream)──▶ pipeline
//!  pipeline ──StageCmd (16; the pipeline waits)──▶ event-recorder thread (writes the batch's
//!      event MCAP files) ──WriterCmd (64; the stage waits)──▶ sqlite writer thread ──doorbell──▶ sink threads
//!  sink threads ──read outbox (own connection)──▶ AlertSink::deliver ──Delivered──▶ writer
//! ```
//!
//! Life cycle: load and validate the config and site, open the database (restoring the alert
//! state, resume and restart points), start the writer and the dispatcher (which first delivers
//! what the last run left in the outbox; the zenoh source is opened before it because the zenoh
//! alert sink publishes through its session), bind HTTP, start the sources and the pipeline, then `READY=1`.
//! SIGHUP re-reads the config file; a valid one is swapped in through a `watch` channel (alert,
//! health and retention settings; the state is kept), an invalid one is logged and ignored.
//! SIGTERM/SIGINT (or the end of every replay with `--exit-at-end`): `STOPPING=1`, stop the
//! sources, drain the source channel through the analysis, finish running events (their MCAP
//! files are finished), commit the last batch, give the sinks what is left of the grace time
//! (`grace_s`, default 10 s) to deliver, checkpoint the WAL, finish the rolling live recording,
//! close the zenoh session (after the zenoh alert sink has been flushed), stop HTTP, exit 0.
//!
//! # Channels
//!
//! Source → pipeline: 256 items; a replay waits when it is full (live sources drop the oldest and
//! count it in `metrovib_dropped_samples_total`). Pipeline → event-recording stage: 16 commands;
//! → SQLite writer: 64 commands; the pipeline waits. Sinks: a doorbell plus the outbox (never
//! full).
//!
//! # Shutdown and reload
//!
//! SIGTERM/SIGINT (or the end of every replay with `--exit-at-end`): `STOPPING=1`, sources stop,
//! the source channel is drained through the analysis, running events are finished (their MCAP
//! files too), the last batch is committed, the sinks get what is left of `grace_s` (10 s) to
//! deliver, the WAL is checkpointed, exit 0. With zenoh: sources stop, the channel drains, the
//! sinks are flushed, the rolling file is finished, and only then is the zenoh session closed.
//! SIGHUP re-reads the config file: a valid one replaces the alert, health and retention settings
//! (state kept), an invalid one is logged with its key paths and ignored.
//!
//! # Performance of the daemon
//!
//! All on the project's 2-core AMD EPYC VM (24 GiB), release, with the daemon's malloc settings.
//!
//! | what | command | result | target |
//! |---|---|---|---|
//! | replay, 16 sensors × 1024 Hz, one hour, pass-by every 120 s, 10 s intervals (hybrid 1–200 Hz), events analysed and recorded, SQLite | `SECONDS=3600 cargo test --release --test it serve_perf -- --ignored --nocapture` | 2.9–3.4 s wall = 1053–1235× real time in 13 of 13 runs (5760 intervals, 480 events); 4.5–5.3 CPU-s, 1.53–1.57 cores; no steal time, load 1.5–1.9 | ≥ 1000× |
//! | the same, 600 s of data | `cargo test --release --test it serve_perf -- --ignored --nocapture` | 0.5–0.6 s = 991–1191× (start-up included; 0.1 s clock resolution) | |
//! | live load: 64 triaxial sensors × 1024 Hz over zenoh (128-sample blocks), 1 s intervals, alerts raised and cleared continuously (5080 in 40 s) | `cargo bench --bench daemon_live` | daemon CPU 1.45 s over 39.9 s = 3.6 % of one core (zenoh, analysis, alerting, SQLite, HTTP), RSS 31 → 37 MB, 4 819 alerts | < 1 core |
//! | alert latency: end of interval → alert received from the zenoh sink | same run | p50 14.6 ms, p99 30.8 ms, max 31.6 ms | p99 ≤ 100 ms |
//! | memory over the one-hour replay (`/proc/<pid>/status` every 100 ms) | `serve_perf` | anonymous 31 / 33 / 35 MB at 10 / 50 / 90 %; file-backed 16 / 16 / 16 MB; VmRSS 47 / 50 / 51–52 MB | flat |
//!
//! The replay is CPU-bound on 2 cores, so a contended host cannot meet the target (with steal
//! time the same code measured 645–942×, with other builds on the two cores 300–500×).
//! `METROVIB_PERF_KEEP=1` keeps the one-hour file and config for direct runs. Where the time goes
//! (`perf`, per thread): the two rayon threads that analyse sensors carry 71 % of the CPU, the
//! tokio threads (source decode, apply phase, alerting) 23 %, the SQLite writer 5 %. By function:
//! the streaming bank's cascades 24 %, event analysis 16 %, the apply phase 15 %. Deferring each
//! round's apply phase to overlap the next round's analysis did not help (the apply phase does
//! not limit the wall time); thin LTO with `codegen-units = 1` was within the noise.

pub mod calibration;
pub mod calibration_config;
pub mod config;
pub mod health;
pub mod http;
pub mod live_source;
pub mod malloc;
pub mod metrics;
pub mod notify;
pub mod pacing;
pub mod page;
pub mod pipeline;
pub mod recorder;
pub mod replay_source;
pub mod settings;
pub mod status;

use crate::alert::EngineState;
use crate::config::Site;
use crate::monitor::resume::ResumePoints;
use crate::sink::alertmanager::AlertmanagerSink;
use crate::sink::dispatch::{DispatchOptions, Dispatcher, OnDelivered};
use crate::sink::log::LogSink;
use crate::sink::sqlite::writer::{self, WriterCmd, WriterStats, WRITER_QUEUE};
use crate::sink::sqlite::{Store, DB_FILE};
use crate::sink::zenoh_pub::ZenohAlertSink;
use crate::sink::AlertSink;
use crate::source::rolling::RollingRecorder;
use crate::source::zenoh::ZenohSource;
use anyhow::{Context, Result};
use settings::{Pacing, ServeSettings, ZenohSinkSession};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::signal::unix::{signal, SignalKind};
use tokio::sync::{mpsc, oneshot, watch};
use tokio::task::JoinHandle;
use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;

/// Command-line options of `metrovib serve`.
#[derive(Debug, Clone, Default)]
pub struct ServeOptions {
    /// The config file; `None`: the bundled default.
    pub config: Option<PathBuf>,
    /// Overrides the pacing of every replay source.
    pub pacing: Option<Pacing>,
    /// Shut down (as on SIGTERM) once every replay source has ended.
    pub exit_at_end: bool,
    /// The site (`--site`), instead of `$METROVIB_SITE` or the configuration's.
    pub site: Option<PathBuf>,
}

/// Loads the configuration the options name.
pub fn load_config(opts: &ServeOptions) -> Result<ServeSettings> {
    let mut cfg = match &opts.config {
        Some(p) => ServeSettings::load(p)?,
        None => ServeSettings::bundled()?,
    };
    if let Some(p) = opts.pacing {
        cfg.override_pacing(p);
    }
    if let Some(s) = &opts.site {
        cfg.override_site(s.clone());
    }
    Ok(cfg)
}

/// `metrovib check-config FILE`: validates and returns the effective configuration as TOML.
/// The site is loaded too, so a bad site path or site file fails here as well.
pub fn check_config(path: &std::path::Path) -> Result<String> {
    let cfg = ServeSettings::load(path)?;
    let site = Site::load(&cfg.site)
        .with_context(|| format!("site {} (key `site`)", cfg.site.display()))?;
    needs_model(&cfg, &site)?;
    for (i, r) in cfg.replay.iter().enumerate() {
        replay_source::replay_files(&r.path)
            .with_context(|| format!("sources.replay[{i}].path"))?;
    }
    cfg.file.to_toml().context("rendering the effective configuration")
}

/// `[calibration]` needs the site's physical model: a monitoring-only site with calibration
/// enabled is a configuration error, reported at start (and by `check-config`).
fn needs_model(cfg: &ServeSettings, site: &Site) -> Result<()> {
    if cfg.calibration.enabled {
        site.model().context("[calibration] is enabled (set calibration.enabled = false)")?;
    }
    Ok(())
}

/// Runs the daemon on a multi-thread tokio runtime until it is told to stop.
pub fn run(opts: ServeOptions) -> Result<()> {
    let tuned = malloc::tune();
    if !tuned.is_empty() {
        tracing::debug!(settings = tuned.join(", "), "malloc tuned");
    }
    let rt = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .thread_name("metrovib")
        .build()
        .context("starting the tokio runtime")?;
    rt.block_on(serve(opts))
}

/// The configured sinks. Blocking (the Alertmanager sink starts its re-send thread, the zenoh
/// sink declares its publisher): call it in `spawn_blocking`.
fn sinks(
    cfg: &ServeSettings,
    site: &str,
    zenoh: Option<::zenoh::Session>,
) -> Result<Vec<Box<dyn AlertSink>>> {
    let mut v: Vec<Box<dyn AlertSink>> = Vec::new();
    if cfg.sinks.log {
        v.push(Box::new(LogSink::new()));
    }
    if let Some(am) = &cfg.sinks.alertmanager {
        v.push(Box::new(AlertmanagerSink::new(am).context("sinks.alertmanager")?));
        tracing::info!(url = %am.url, "alertmanager sink enabled");
    }
    if let Some(session) = zenoh {
        let s = ZenohAlertSink::new(session, site).context("sinks.zenoh")?;
        tracing::info!(key = %s.key(), "zenoh alert sink enabled");
        v.push(Box::new(s));
    }
    Ok(v)
}

/// The zenoh parts: the live source (with its session) and/or the alert sink's own session.
struct ZenohParts {
    source: Option<Arc<ZenohSource>>,
    own_session: Option<::zenoh::Session>,
}

impl ZenohParts {
    async fn open(cfg: &ServeSettings, site: &str) -> Result<ZenohParts> {
        let source = match &cfg.zenoh {
            Some(z) => {
                Some(Arc::new(ZenohSource::open(&z.session, site).await.context("sources.zenoh")?))
            }
            None => None,
        };
        let own_session = match &cfg.sinks.zenoh {
            Some(ZenohSinkSession::Own(own)) => {
                let zc = own.to_zenoh_config().context("sinks.zenoh")?;
                Some(
                    ::zenoh::open(zc)
                        .await
                        .map_err(|e| anyhow::anyhow!("sinks.zenoh: opening a session: {e}"))?,
                )
            }
            _ => None,
        };
        Ok(ZenohParts { source, own_session })
    }

    /// The session the zenoh alert sink publishes through, if that sink is enabled.
    fn sink_session(&self, cfg: &ServeSettings) -> Option<::zenoh::Session> {
        cfg.sinks.zenoh.as_ref()?;
        match (&self.source, &self.own_session) {
            (Some(s), _) => Some(s.session()),
            (None, Some(s)) => Some(s.clone()),
            (None, None) => None,
        }
    }

    /// Closes the source (after its forwarder has ended) and the sink's own session.
    async fn close(self) {
        if let Some(src) = self.source {
            match Arc::try_unwrap(src) {
                Ok(src) => src.close().await,
                Err(src) => close_session(&src.session(), "source").await,
            }
        }
        if let Some(s) = self.own_session {
            close_session(&s, "alert sink").await;
        }
    }
}

/// Closes a zenoh session within `CLOSE_TIMEOUT`; a failure or time-out is logged (the process
/// is stopping either way).
async fn close_session(session: &::zenoh::Session, whose: &str) {
    match tokio::time::timeout(crate::source::zenoh::CLOSE_TIMEOUT, session.close()).await {
        Ok(Ok(())) => {}
        Ok(Err(e)) => tracing::warn!(whose, error = %e, "zenoh session close failed"),
        Err(_) => tracing::warn!(whose, "zenoh session did not close in time"),
    }
}

/// The running daemon: every task, thread, channel end and token that `serve` started, and
/// who holds the other ends. `shutdown` stops them in dependency order.
struct Daemon {
    cfg: ServeSettings,
    /// Status shared with the HTTP handlers, the metrics and the watchdog.
    shared: Arc<status::DaemonStatus>,
    /// The replay sources' tasks and the live forwarder; each ends when `src_cancel` fires or
    /// its input ends (replays), dropping its sender of the source channel.
    sources: TaskTracker,
    src_cancel: CancellationToken,
    /// The live zenoh forwarder (also tracked by `sources`), joined at shutdown to finish its
    /// rolling recording.
    live: Option<JoinHandle<(Option<RollingRecorder>, live_source::ForwardStats)>>,
    /// A sender of the source channel kept until shutdown, so that the pipeline keeps running
    /// its periodic checks after every replay has ended; dropping it (after the sources') closes
    /// the channel, and the pipeline drains it and finishes.
    keep_open: mpsc::Sender<replay_source::SourceItem>,
    /// The pipeline task (it owns the analysers, the alert engine and the event-recording
    /// stage); `pipe_cancel` asks it to drain the source channel and commit its last batch.
    pipe: JoinHandle<pipeline::Pipeline>,
    pipe_cancel: CancellationToken,
    /// Validated reloaded configurations (SIGHUP) for the pipeline, which holds the receiver.
    reload_tx: watch::Sender<Arc<ServeSettings>>,
    /// Commands to the SQLite writer thread. The pipeline's event-recording stage and the
    /// dispatcher's delivery callback hold clones; the writer ends when every sender is gone.
    wtx: mpsc::Sender<WriterCmd>,
    writer: std::thread::JoinHandle<()>,
    /// One thread per alert sink, reading its outbox rows; shut down with the grace time left.
    dispatcher: Dispatcher,
    /// The zenoh source's and the zenoh sink's sessions, closed last (the sink publishes
    /// through them until the dispatcher has stopped).
    zenoh: ZenohParts,
    /// The systemd watchdog pinger (pings only while the pipeline makes progress).
    wd: JoinHandle<()>,
    wd_cancel: CancellationToken,
    /// The HTTP server; it stops accepting when `http_cancel` fires.
    http: JoinHandle<std::io::Result<()>>,
    http_cancel: CancellationToken,
}

/// The daemon: start everything, wait for a signal (or the end of the replay), shut down.
pub async fn serve(opts: ServeOptions) -> Result<()> {
    let daemon = start(&opts).await?;
    let reason = daemon.wait(&opts).await?;
    daemon.shutdown(reason).await;
    Ok(())
}

/// The alert engine's state and the per-sensor resume points of the previous run.
fn restore_state(store: &Store, db: &std::path::Path) -> Result<(EngineState, ResumePoints)> {
    let engine_state: EngineState = match store.engine_state_json()? {
        Some(js) => serde_json::from_str(&js)
            .with_context(|| format!("decoding the alert state in {}", db.display()))?,
        None => EngineState::default(),
    };
    let resume = ResumePoints {
        resume: store.progress()?,
        restart: store.restart_points()?,
        event_ends: store.event_ends()?,
    };
    let rewound: Vec<String> =
        resume.rewound().iter().map(|(s, back)| format!("{s} ({back:.0} s)")).collect();
    tracing::info!(db = %db.display(), next_seq = engine_state.next_seq,
        raised = engine_state.keys.values().filter(|k| k.active).count(),
        resumed_sensors = resume.resume.len(), rewound = rewound.join(", "), "state restored");
    Ok((engine_state, resume))
}

/// Starts the daemon's parts in dependency order: state, sinks and the SQLite writer, HTTP,
/// sources, pipeline, watchdog; then tells systemd it is ready.
async fn start(opts: &ServeOptions) -> Result<Daemon> {
    let cfg = load_config(opts)?;
    let site = Arc::new(
        Site::load(&cfg.site).with_context(|| format!("loading site {}", cfg.site.display()))?,
    );
    needs_model(&cfg, &site)?;
    let state_dir = cfg.state_dir.clone();
    std::fs::create_dir_all(&state_dir)
        .with_context(|| format!("creating state directory {}", state_dir.display()))?;
    let db = state_dir.join(DB_FILE);
    let store = Store::open(&db)?;
    let (engine_state, resume) = restore_state(&store, &db)?;

    let zenoh = ZenohParts::open(&cfg, &site.id).await?;
    let sink_session = zenoh.sink_session(&cfg);
    let (cfg_s, site_s) = (cfg.clone(), site.id.clone());
    let sinks = tokio::task::spawn_blocking(move || sinks(&cfg_s, &site_s, sink_session))
        .await
        .context("starting the sinks")??;
    let sink_names: Vec<String> = sinks.iter().map(|s| s.name().to_string()).collect();
    let (wtx, wrx) = mpsc::channel::<WriterCmd>(WRITER_QUEUE);
    let wtx_delivered = wtx.clone();
    let on_delivered: OnDelivered = Arc::new(move |sink: &str, seq: u64| {
        // The writer is gone only at shutdown, after the dispatcher: the row stays in the
        // outbox and is delivered again after the restart (sinks de-duplicate by seq).
        if wtx_delivered
            .blocking_send(WriterCmd::Delivered { sink: sink.to_string(), seq })
            .is_err()
        {
            tracing::warn!(sink, seq, "delivery not recorded: the SQLite writer has stopped");
        }
    });
    let dispatcher = Dispatcher::start(sinks, DispatchOptions::new(db.clone()), on_delivered)
        .context("starting the sink threads")?;
    let writer_stats = Arc::new(WriterStats::default());
    let writer = writer::spawn(store, sink_names, wrx, dispatcher.doorbell(), writer_stats.clone())
        .context("starting the sqlite writer")?;
    dispatcher.notify();
    let shared = Arc::new(status::DaemonStatus::new(db.clone(), site.id.clone(), writer_stats));
    if let Ok(mut s) = shared.sinks.lock() {
        *s = dispatcher.stats();
    }

    let listener = tokio::net::TcpListener::bind(cfg.listen)
        .await
        .with_context(|| format!("binding http.listen {}", cfg.listen))?;
    let addr = listener.local_addr()?;
    std::fs::write(state_dir.join("http.addr"), format!("{addr}\n"))
        .with_context(|| format!("writing {}", state_dir.join("http.addr").display()))?;
    tracing::info!(%addr, "http listening");
    let http_cancel = CancellationToken::new();
    let http = tokio::spawn(http::serve(listener, shared.clone(), http_cancel.clone()));

    let (stx, srx) = mpsc::channel(replay_source::SOURCE_QUEUE);
    let src_cancel = CancellationToken::new();
    let sources = TaskTracker::new();
    for r in cfg.replay.clone() {
        let tx = stx.clone();
        let c = src_cancel.clone();
        let path = r.path.clone();
        sources.spawn(async move {
            match replay_source::run_replay(r, tx, c).await {
                Ok(s) => tracing::info!(path = %path.display(), blocks = s.blocks,
                    passes = s.passes, errors = s.errors, "replay source ended"),
                Err(e) => tracing::error!(path = %path.display(), error = %format!("{e:#}"),
                    "replay source failed"),
            }
        });
    }
    let mut live = None;
    if let (Some(src), Some(z)) = (&zenoh.source, &cfg.zenoh) {
        let recorder = match &z.recording {
            Some(rc) => {
                let rec = RollingRecorder::new(rc, &site.id)
                    .with_context(|| format!("sources.zenoh.recording ({})", rc.dir.display()))?;
                tracing::info!(dir = %rc.dir.display(), "rolling recording of live data");
                Some(rec)
            }
            None => None,
        };
        live = Some(sources.spawn(live_source::forward(
            src.clone(),
            site.clone(),
            stx.clone(),
            recorder,
            shared.clone(),
            src_cancel.clone(),
        )));
    }
    sources.close();
    // Kept until shutdown so that the pipeline keeps running its checks after a replay ends.
    let keep_open = stx;

    let (reload_tx, reload_rx) = watch::channel(Arc::new(cfg.clone()));
    let pipe_cancel = CancellationToken::new();
    let pipeline = pipeline::Pipeline::new(
        site.clone(),
        &cfg,
        engine_state,
        resume,
        shared.clone(),
        wtx.clone(),
    )
    .context("starting the event-recording stage")?;
    let pipe = tokio::spawn(pipeline::run(pipeline, srx, reload_rx, pipe_cancel.clone()));
    shared.lock().sources_up = true;
    shared.lock().last_progress = Some(Instant::now());
    let wd_cancel = CancellationToken::new();
    let wd = tokio::spawn(notify::watchdog(shared.clone(), wd_cancel.clone()));
    notify::ready(&format!("serving {} on {addr}", site.id));
    tracing::info!(site = %site.id, sources = cfg.replay.len(),
        zenoh = zenoh.source.is_some(), "ready");

    Ok(Daemon {
        cfg,
        shared,
        sources,
        src_cancel,
        live,
        keep_open,
        pipe,
        pipe_cancel,
        reload_tx,
        wtx,
        writer,
        dispatcher,
        zenoh,
        wd,
        wd_cancel,
        http,
        http_cancel,
    })
}

impl Daemon {
    /// Serves until SIGTERM or SIGINT (or, with `--exit-at-end`, the end of every replay
    /// source); SIGHUP reloads the configuration. Returns why it stopped.
    async fn wait(&self, opts: &ServeOptions) -> Result<&'static str> {
        let mut term = signal(SignalKind::terminate()).context("installing the SIGTERM handler")?;
        let mut int = signal(SignalKind::interrupt()).context("installing the SIGINT handler")?;
        let mut hup = signal(SignalKind::hangup()).context("installing the SIGHUP handler")?;
        let mut sources_done = false;
        let reason = loop {
            tokio::select! {
                _ = term.recv() => break "SIGTERM",
                _ = int.recv() => break "SIGINT",
                _ = hup.recv() => reload(opts, &self.cfg, &self.reload_tx),
                _ = self.sources.wait(), if !sources_done => {
                    sources_done = true;
                    self.shared.lock().sources_done = true;
                    if opts.exit_at_end {
                        break "end of replay";
                    }
                    tracing::info!("every source has ended; still serving");
                }
            }
        };
        Ok(reason)
    }

    /// Stops everything within the configured grace time: sources, then the pipeline (which
    /// drains what was read), the SQLite writer's flush, the sinks, the writer thread, the live
    /// recording, zenoh, the watchdog and HTTP.
    async fn shutdown(self, reason: &'static str) {
        let Daemon {
            cfg,
            shared: _,
            sources,
            src_cancel,
            live,
            keep_open,
            pipe,
            pipe_cancel,
            reload_tx: _,
            wtx,
            writer,
            dispatcher,
            zenoh,
            wd,
            wd_cancel,
            http,
            http_cancel,
        } = self;
        let grace = cfg.grace;
        let deadline = Instant::now() + grace;
        tracing::info!(reason, grace_s = cfg.grace.as_secs_f64(), "shutting down");
        notify::stopping();
        src_cancel.cancel();
        let left = |d: Instant| d.saturating_duration_since(Instant::now());
        if tokio::time::timeout(left(deadline), sources.wait()).await.is_err() {
            tracing::warn!("sources did not stop within the grace time");
        }
        drop(keep_open);
        pipe_cancel.cancel();
        match tokio::time::timeout(left(deadline), pipe).await {
            Ok(Ok(p)) => drop(p),
            Ok(Err(e)) => tracing::error!(error = %e, "pipeline task failed"),
            Err(_) => tracing::warn!("analysis did not drain within the grace time"),
        }
        let (done_tx, done_rx) = oneshot::channel();
        if wtx.send(WriterCmd::Flush(done_tx)).await.is_err() {
            tracing::error!("the SQLite writer has stopped; nothing flushed");
        } else if tokio::time::timeout(left(deadline), done_rx).await.is_err() {
            tracing::warn!("the SQLite writer did not flush within the grace time");
        }
        let sink_grace = left(deadline);
        if let Err(e) = tokio::task::spawn_blocking(move || dispatcher.shutdown(sink_grace)).await {
            tracing::error!(error = %e, "sink shutdown task failed");
        }
        drop(wtx);
        match tokio::task::spawn_blocking(move || writer.join()).await {
            Ok(Ok(_)) => {}
            Ok(Err(_)) => tracing::error!("the SQLite writer thread panicked"),
            Err(e) => tracing::error!(error = %e, "the SQLite writer join task failed"),
        }
        // The live forwarder ended with the sources; finish its rolling file, then close zenoh
        // (only now: the zenoh alert sink has been flushed by the dispatcher above).
        if let Some(h) = live {
            match tokio::time::timeout(Duration::from_secs(1), h).await {
                Ok(Ok((recorder, st))) => {
                    tracing::info!(
                        events = st.events,
                        recorded = st.blocks_recorded,
                        record_errors = st.record_errors,
                        "zenoh forwarder ended"
                    );
                    if let Some(r) = recorder {
                        match tokio::task::spawn_blocking(move || r.finish()).await {
                            Ok(Ok(files)) => {
                                tracing::info!(files = files.len(), "rolling recording finished")
                            }
                            Ok(Err(e)) => {
                                tracing::error!(error = %e, "rolling recording: finish failed")
                            }
                            Err(e) => {
                                tracing::error!(error = %e, "rolling recording: finish task failed")
                            }
                        }
                    }
                }
                Ok(Err(e)) => tracing::error!(error = %e, "zenoh forwarder task failed"),
                Err(_) => tracing::warn!("zenoh forwarder did not stop"),
            }
        }
        zenoh.close().await;
        wd_cancel.cancel();
        if let Err(e) = wd.await {
            tracing::warn!(error = %e, "watchdog task failed");
        }
        http_cancel.cancel();
        match http.await {
            Ok(Ok(())) => {}
            Ok(Err(e)) => tracing::warn!(error = %e, "http server error"),
            Err(e) => tracing::warn!(error = %e, "http task failed"),
        }
        tracing::info!("stopped");
    }
}

/// SIGHUP: re-read and validate the config; swap it in only if valid.
fn reload(opts: &ServeOptions, running: &ServeSettings, tx: &watch::Sender<Arc<ServeSettings>>) {
    match load_config(opts) {
        Ok(new) => {
            let ignored = new.restart_only_changes(running);
            if !ignored.is_empty() {
                tracing::warn!(
                    keys = ignored.join(", "),
                    "changes of site, sources, sinks, http, state_dir and interval_s take \
                    effect only after a restart"
                );
            }
            if tx.send(Arc::new(new)).is_err() {
                // Only at shutdown: the pipeline (the one receiver) has ended.
                tracing::warn!("configuration reloaded, but the pipeline has stopped");
            }
            notify::status("configuration reloaded");
        }
        Err(e) => {
            tracing::error!(error = %format!("{e:#}"), "reload rejected; keeping the running configuration")
        }
    }
}
