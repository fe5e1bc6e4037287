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

pub mod analysis;
pub mod calibration;
pub mod calibration_config;
pub mod config;
pub mod health;
pub mod health_rows;
pub mod http;
pub mod live_source;
pub mod malloc;
pub mod metrics;
pub mod notify;
pub mod observe;
pub mod pacing;
pub mod page;
pub mod pipeline;
pub mod recorder;
pub mod replay_source;
pub mod status;

use crate::alert::EngineState;
use crate::config::Site;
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
use config::{Pacing, ServeConfig};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::signal::unix::{signal, SignalKind};
use tokio::sync::{mpsc, oneshot, watch};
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
}

/// Loads the configuration the options name.
pub fn load_config(opts: &ServeOptions) -> Result<ServeConfig> {
    let mut cfg = match &opts.config {
        Some(p) => ServeConfig::load(p)?,
        None => ServeConfig::bundled()?,
    };
    if let Some(p) = opts.pacing {
        cfg.override_pacing(p);
    }
    Ok(cfg)
}

/// `metrovib check-config FILE`: validates and returns the effective configuration as TOML.
/// The site is loaded too, so a bad site path or site file fails here as well.
pub fn check_config(path: &std::path::Path) -> Result<String> {
    let cfg = ServeConfig::load(path)?;
    Site::load(&cfg.site).with_context(|| format!("site {} (key `site`)", cfg.site.display()))?;
    for (i, r) in cfg.sources.replay.iter().enumerate() {
        replay_source::replay_files(&r.path)
            .with_context(|| format!("sources.replay[{i}].path"))?;
    }
    Ok(cfg.to_toml())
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
    cfg: &ServeConfig,
    site: &str,
    zenoh: Option<::zenoh::Session>,
) -> Result<Vec<Box<dyn AlertSink>>> {
    let mut v: Vec<Box<dyn AlertSink>> = Vec::new();
    if cfg.sinks.log.enabled {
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
    async fn open(cfg: &ServeConfig, site: &str) -> Result<ZenohParts> {
        let source = match &cfg.sources.zenoh {
            Some(z) => {
                Some(Arc::new(ZenohSource::open(&z.source(), site).await.context("sources.zenoh")?))
            }
            None => None,
        };
        let own_session = match cfg.sinks.zenoh.as_ref().filter(|z| z.enabled) {
            Some(zs) if source.is_none() => {
                let zc = zs
                    .own_session()
                    .to_zenoh_config()
                    .map_err(anyhow::Error::msg)
                    .context("sinks.zenoh")?;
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
    fn sink_session(&self, cfg: &ServeConfig) -> Option<::zenoh::Session> {
        cfg.sinks.zenoh.as_ref().filter(|z| z.enabled)?;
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
                Err(src) => {
                    let _ = tokio::time::timeout(
                        crate::source::zenoh::CLOSE_TIMEOUT,
                        src.session().close(),
                    )
                    .await;
                }
            }
        }
        if let Some(s) = self.own_session {
            let _ = tokio::time::timeout(crate::source::zenoh::CLOSE_TIMEOUT, s.close()).await;
        }
    }
}

/// The daemon.
pub async fn serve(opts: ServeOptions) -> Result<()> {
    let cfg = load_config(&opts)?;
    let site = Arc::new(
        Site::load(&cfg.site).with_context(|| format!("loading site {}", cfg.site.display()))?,
    );
    let state_dir = cfg.state_dir();
    std::fs::create_dir_all(&state_dir)
        .with_context(|| format!("creating state directory {}", state_dir.display()))?;
    let db = state_dir.join(DB_FILE);
    let store = Store::open(&db)?;
    let engine_state: EngineState = match store.engine_state_json()? {
        Some(js) => serde_json::from_str(&js)
            .with_context(|| format!("decoding the alert state in {}", db.display()))?,
        None => EngineState::default(),
    };
    let resume = pipeline::ResumePoints {
        resume: store.progress()?,
        restart: store.restart_points()?,
        event_ends: store.event_ends()?,
    };
    let rewound: Vec<String> =
        resume.rewound().iter().map(|(s, back)| format!("{s} ({back:.0} s)")).collect();
    tracing::info!(db = %db.display(), next_seq = engine_state.next_seq,
        raised = engine_state.keys.values().filter(|k| k.active).count(),
        resumed_sensors = resume.resume.len(), rewound = rewound.join(", "), "state restored");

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
        let _ = wtx_delivered.blocking_send(WriterCmd::Delivered { sink: sink.to_string(), seq });
    });
    let dispatcher = Dispatcher::start(sinks, DispatchOptions::new(db.clone()), on_delivered)
        .context("starting the sink threads")?;
    let writer_stats = Arc::new(WriterStats::default());
    let writer = writer::spawn(store, sink_names, wrx, dispatcher.doorbell(), writer_stats.clone())
        .context("starting the sqlite writer")?;
    dispatcher.notify();
    let shared = Arc::new(status::Shared::new(db.clone(), site.id.clone(), writer_stats));
    if let Ok(mut s) = shared.sinks.lock() {
        *s = dispatcher.stats();
    }

    let listener = tokio::net::TcpListener::bind(cfg.listen())
        .await
        .with_context(|| format!("binding http.listen {}", cfg.listen()))?;
    let addr = listener.local_addr()?;
    std::fs::write(state_dir.join("http.addr"), format!("{addr}\n"))
        .with_context(|| format!("writing {}", state_dir.join("http.addr").display()))?;
    tracing::info!(%addr, "http listening");
    let http_cancel = CancellationToken::new();
    let http = tokio::spawn(http::serve(listener, shared.clone(), http_cancel.clone()));

    let (stx, srx) = mpsc::channel(replay_source::SOURCE_QUEUE);
    let src_cancel = CancellationToken::new();
    let sources = TaskTracker::new();
    for r in cfg.sources.replay.clone() {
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
    if let (Some(src), Some(z)) = (&zenoh.source, &cfg.sources.zenoh) {
        let recorder = match z.recording.as_ref().filter(|r| r.is_enabled()) {
            Some(r) => {
                let rc = r.rolling(&state_dir);
                let rec = RollingRecorder::new(&rc, &site.id)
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
    tracing::info!(site = %site.id, sources = cfg.sources.replay.len(),
        zenoh = zenoh.source.is_some(), "ready");

    let mut term = signal(SignalKind::terminate()).context("installing the SIGTERM handler")?;
    let mut int = signal(SignalKind::interrupt()).context("installing the SIGINT handler")?;
    let mut hup = signal(SignalKind::hangup()).context("installing the SIGHUP handler")?;
    let mut sources_done = false;
    let reason = loop {
        tokio::select! {
            _ = term.recv() => break "SIGTERM",
            _ = int.recv() => break "SIGINT",
            _ = hup.recv() => reload(&opts, &cfg, &reload_tx),
            _ = sources.wait(), if !sources_done => {
                sources_done = true;
                shared.lock().sources_done = true;
                if opts.exit_at_end {
                    break "end of replay";
                }
                tracing::info!("every source has ended; still serving");
            }
        }
    };
    let grace = Duration::from_secs_f64(cfg.grace_s);
    let deadline = Instant::now() + grace;
    tracing::info!(reason, grace_s = cfg.grace_s, "shutting down");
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
    if wtx.send(WriterCmd::Flush(done_tx)).await.is_ok() {
        let _ = tokio::time::timeout(left(deadline), done_rx).await;
    }
    let sink_grace = left(deadline);
    let _ = tokio::task::spawn_blocking(move || dispatcher.shutdown(sink_grace)).await;
    drop(wtx);
    let _ = tokio::task::spawn_blocking(move || writer.join()).await;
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
    let _ = wd.await;
    http_cancel.cancel();
    match http.await {
        Ok(Ok(())) => {}
        Ok(Err(e)) => tracing::warn!(error = %e, "http server error"),
        Err(e) => tracing::warn!(error = %e, "http task failed"),
    }
    tracing::info!("stopped");
    Ok(())
}

/// SIGHUP: re-read and validate the config; swap it in only if valid.
fn reload(opts: &ServeOptions, running: &ServeConfig, tx: &watch::Sender<Arc<ServeConfig>>) {
    match load_config(opts) {
        Ok(new) => {
            if new.site != running.site
                || new.sources != running.sources
                || new.http != running.http
                || new.state_dir != running.state_dir
                || new.interval_s != running.interval_s
                || new.sinks != running.sinks
            {
                tracing::warn!(
                    "site, sources, sinks, http, state_dir and interval_s changes \
                    take effect only after a restart"
                );
            }
            let _ = tx.send(Arc::new(new));
            notify::status("configuration reloaded");
        }
        Err(e) => {
            tracing::error!(error = %format!("{e:#}"), "reload rejected; keeping the running configuration")
        }
    }
}
