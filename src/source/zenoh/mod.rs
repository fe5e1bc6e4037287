//! The live zenoh source: a zenoh session subscribed to the sensors' data and liveliness keys,
//! handing [`LiveEvent`]s to the daemon's pipeline.
//!
//! This module owns the session's life (open with explicit endpoints, subscriptions, bounded
//! close) and the hand-over from zenoh's threads to the pipeline:
//!
//! ```text
//!  zenoh RX ──callback──▶ data ring (drop oldest, counted) ──┐
//!  zenoh RX ──callback──▶ presence ring (drop oldest) ───────┤
//!  zenoh RX ──callback──▶ trains ring (drop oldest) ─────────┴─ recv(): decode ─▶ LiveEvent
//! ```
//!
//! * The subscriber is declared with `.callback(..)` pushing into [`ring::DropOldestRing`]s:
//!   zenoh is never blocked by a slow pipeline. A full data ring drops its oldest sample; the
//!   loss is counted ([`LiveStats::dropped`]) and reported once per burst as
//!   [`LiveEvent::Dropped`] before the next event. Presence has its own small ring so that a data
//!   flood cannot push sensor online/offline changes out.
//! * Decoding happens in [`ZenohSource::recv`], on the consumer's task, not on zenoh's threads
//!   (rules in [`decode`]).
//! * Liveliness: a subscriber with history on `vib/alive/<site>/*` turns token appearance and
//!   disappearance into [`LiveEvent::Presence`]; `sensor` is the key's part after
//!   `vib/alive/<site>/` (the short sensor id of the site configuration, the `<sensor>` chunk of
//!   `vib/<site>/<sensor>/accel`), or the last chunk for other key expressions.
//! * Train log: a subscriber on `vib/<site>/trains` (configurable) turns each JSON message
//!   (`source::trains`) into [`LiveEvent::Train`], or [`LiveEvent::Malformed`] naming the key.
//!   It has its own small ring, like presence.
//! * Reconnection: `connect` endpoints are retried by zenoh for ever, also after the remote end
//!   restarts; blocks simply resume, and the gap shows in `first_sample_index`.
//! * zenoh needs tokio's multi-thread runtime (it panics on current_thread). The session is
//!   shared with the zenoh alert sink ([`ZenohSource::session`]); [`ZenohSource::close`] closes
//!   it for every clone, so close the source after the alert sink has flushed.
//!
//! Files: [`config`] (configuration and validation), [`ring`] (the drop-oldest hand-over),
//! [`decode`] (payload decoding, Imu assembly and counters).
//!
//! Live load (`tests/bench/live_load.rs`): 64 triaxial sensors at 1024 Hz (128-sample blocks,
//! 8 per second per sensor) published over zenoh on loopback by a child process into a
//! `ZenohSource`, every axis fed to a streaming Welch 1/3-octave analyser (8 s windows, interval
//! values every second). `METROVIB_LIVE_LOAD_S=30 cargo test --bench live_load` (dev profile,
//! the 2-core VM shared with three other builds, load ≈ 6): 15 360 of 15 360 blocks received,
//! 0 ring drops, 65 800 samples/s per axis (197 400 /s for 3 axes), 514 blocks/s; CPU of the
//! receiving process 0.44 s over 29.9 s = 1.5 % of one core (utime + stime, zenoh's threads
//! included, the publisher excluded); receive latency (arrival − stamp of the block's last
//! sample) p50 / p99 / max 1.1 / 11.6 / 71 ms. `cargo bench --bench live_load` runs the same for
//! 30 s in the release profile. Tests: `tests/it/zenoh_source.rs` (ports in the 18210–18252 range,
//! real sessions, the Python publisher).

pub mod config;
pub mod decode;
pub mod ring;

pub use config::{ZenohMode, ZenohSourceConfig};
pub use decode::{LiveStats, SensorLiveStats};

use crate::source::live::LiveEvent;
use crate::units::TimestampNs;
use ::zenoh::pubsub::Subscriber;
use ::zenoh::sample::{Sample, SampleKind};
use ::zenoh::Session;
use decode::LiveDecoder;
use ring::DropOldestRing;
use std::collections::VecDeque;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

/// Capacity of the presence ring (changes of sensor liveliness).
pub const PRESENCE_RING_CAPACITY: usize = 1024;

/// Capacity of the train-log ring (one message per passage).
pub const TRAINS_RING_CAPACITY: usize = 256;

/// Bound on `close`: undeclarations and `session.close()` each get this long (zenoh's own close
/// timeout is 10 s; a daemon's stop budget is smaller).
pub const CLOSE_TIMEOUT: Duration = Duration::from_secs(5);

/// Why the source could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum ZenohSourceError {
    /// The configuration has problems (each names its key).
    #[error("zenoh source configuration: {}", problems.join("; "))]
    InvalidConfig { problems: Vec<String> },
    /// `zenoh::open` failed.
    #[error("zenoh source: opening the session (mode {mode}, listen {listen:?}, connect {connect:?}) failed: {reason}")]
    Open { mode: String, listen: Vec<String>, connect: Vec<String>, reason: String },
    /// A subscription could not be declared.
    #[error("zenoh source: declaring the {what} subscriber on {key_expr:?} failed: {reason}")]
    Declare { what: &'static str, key_expr: String, reason: String },
}

/// The wall clock in ns since the epoch (receive time of events; the data carries its own
/// acquisition time).
fn now_ns() -> TimestampNs {
    let d = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    TimestampNs(i64::try_from(d.as_nanos()).unwrap_or(i64::MAX))
}

struct Received {
    sample: Sample,
    at: TimestampNs,
}

struct PresenceChange {
    sensor: String,
    online: bool,
    at: TimestampNs,
}

/// Closes a ring when zenoh drops the callback holding it (undeclaration or session close).
struct CloseOnDrop<T>(Arc<DropOldestRing<T>>);

impl<T> Drop for CloseOnDrop<T> {
    fn drop(&mut self) {
        self.0.close();
    }
}

fn presence_event(p: PresenceChange) -> LiveEvent {
    LiveEvent::Presence { sensor: p.sensor, online: p.online, at: p.at }
}

/// Closes the half-opened session (bounded) and names the subscription that failed.
async fn declare_failed(
    session: &Session,
    what: &'static str,
    key_expr: String,
    e: impl std::fmt::Display,
) -> ZenohSourceError {
    let _ = tokio::time::timeout(CLOSE_TIMEOUT, session.close()).await;
    ZenohSourceError::Declare { what, key_expr, reason: e.to_string() }
}

/// A train-log sample as an event: [`LiveEvent::Train`], or `Malformed` naming the key.
fn train_event(r: Received) -> LiveEvent {
    let key = r.sample.key_expr().as_str().to_string();
    let payload = r.sample.payload().to_bytes();
    match crate::source::trains::parse(&payload, &format!("zenoh key {key}")) {
        Ok(t) => LiveEvent::Train(t),
        Err(e) => LiveEvent::Malformed { key, reason: e.to_string(), at: r.at },
    }
}

struct Consumer {
    decoder: LiveDecoder,
    pending: VecDeque<LiveEvent>,
    reported_drops: u64,
}

/// The live zenoh source; see the module documentation.
pub struct ZenohSource {
    session: Session,
    data_sub: Option<Subscriber<()>>,
    alive_sub: Option<Subscriber<()>>,
    trains_sub: Option<Subscriber<()>>,
    data: Arc<DropOldestRing<Received>>,
    presence: Arc<DropOldestRing<PresenceChange>>,
    trains: Arc<DropOldestRing<Received>>,
    consumer: Mutex<Consumer>,
    key_expr: String,
    liveliness_key_expr: String,
}

/// The sensor named by a liveliness key (see the module documentation).
pub fn presence_sensor(key: &str, site: &str) -> String {
    let prefix = format!("vib/alive/{site}/");
    match key.strip_prefix(&prefix) {
        Some(rest) if !rest.is_empty() => rest.to_string(),
        _ => key.rsplit('/').next().unwrap_or(key).to_string(),
    }
}

impl ZenohSource {
    /// Opens the session and declares the data and liveliness subscribers for `site`.
    pub async fn open(
        cfg: &ZenohSourceConfig,
        site: &str,
    ) -> Result<ZenohSource, ZenohSourceError> {
        let mut problems = cfg.validate();
        if ::zenoh::key_expr::KeyExpr::try_from(format!("vib/{site}/x")).is_err()
            || site.contains(['*', '$', '/'])
        {
            problems.push(format!("site: {site:?} cannot be a single key-expression chunk"));
        }
        if !problems.is_empty() {
            return Err(ZenohSourceError::InvalidConfig { problems });
        }
        let open_err = |reason: String| ZenohSourceError::Open {
            mode: format!("{:?}", cfg.mode).to_lowercase(),
            listen: cfg.listen.clone(),
            connect: cfg.connect.clone(),
            reason,
        };
        let zc = cfg.to_zenoh_config().map_err(|e| open_err(e.to_string()))?;
        let session = ::zenoh::open(zc).await.map_err(|e| open_err(e.to_string()))?;

        let key_expr = cfg.data_key_expr(site);
        let liveliness_key_expr = cfg.liveliness_key(site);
        let data = Arc::new(DropOldestRing::new(cfg.ring_capacity));
        let presence = Arc::new(DropOldestRing::new(PRESENCE_RING_CAPACITY));

        let guard = CloseOnDrop(data.clone());
        let data_sub = session
            .declare_subscriber(key_expr.clone())
            .callback(move |sample| {
                guard.0.push(Received { sample, at: now_ns() });
            })
            .await;
        let data_sub = match data_sub {
            Ok(s) => s,
            Err(e) => return Err(declare_failed(&session, "data", key_expr, e).await),
        };
        let pguard = CloseOnDrop(presence.clone());
        let site_owned = site.to_string();
        let alive_sub = session
            .liveliness()
            .declare_subscriber(liveliness_key_expr.clone())
            .history(true)
            .callback(move |s: Sample| {
                let sensor = presence_sensor(s.key_expr().as_str(), &site_owned);
                let online = s.kind() == SampleKind::Put;
                pguard.0.push(PresenceChange { sensor, online, at: now_ns() });
            })
            .await;
        let alive_sub = match alive_sub {
            Ok(s) => s,
            Err(e) => {
                return Err(declare_failed(&session, "liveliness", liveliness_key_expr, e).await)
            }
        };
        let trains_key_expr = cfg.trains_key(site);
        let trains = Arc::new(DropOldestRing::new(TRAINS_RING_CAPACITY));
        let tguard = CloseOnDrop(trains.clone());
        let trains_sub = session
            .declare_subscriber(trains_key_expr.clone())
            .callback(move |sample| {
                tguard.0.push(Received { sample, at: now_ns() });
            })
            .await;
        let trains_sub = match trains_sub {
            Ok(s) => s,
            Err(e) => return Err(declare_failed(&session, "trains", trains_key_expr, e).await),
        };
        tracing::info!(
            key_expr = %key_expr,
            liveliness = %liveliness_key_expr,
            trains = %trains_key_expr,
            listen = ?cfg.listen,
            connect = ?cfg.connect,
            "zenoh source open"
        );
        Ok(ZenohSource {
            session,
            data_sub: Some(data_sub),
            alive_sub: Some(alive_sub),
            trains_sub: Some(trains_sub),
            data,
            presence,
            trains,
            consumer: Mutex::new(Consumer {
                decoder: LiveDecoder::new(cfg.imu_block_s),
                pending: VecDeque::new(),
                reported_drops: 0,
            }),
            key_expr,
            liveliness_key_expr,
        })
    }

    /// The next event; `None` once the subscriptions are gone (session closed) and everything
    /// buffered has been delivered. Cancel-safe: dropping the future loses nothing.
    pub async fn recv(&self) -> Option<LiveEvent> {
        loop {
            if let Some(e) = self.ready_event() {
                return Some(e);
            }
            if self.data.is_closed() && self.data.is_empty() {
                // The data subscription is gone (session closed): hand out what is left.
                if let Some(t) = self.trains.try_pop() {
                    return Some(train_event(t));
                }
                return self.presence.try_pop().map(presence_event);
            }
            let presence_open = !self.presence.is_closed() || !self.presence.is_empty();
            let trains_open = !self.trains.is_closed() || !self.trains.is_empty();
            tokio::select! {
                biased;
                p = self.presence.pop(), if presence_open => {
                    if let Some(p) = p {
                        self.lock().pending.push_back(presence_event(p));
                    }
                }
                t = self.trains.pop(), if trains_open => {
                    if let Some(t) = t {
                        self.lock().pending.push_back(train_event(t));
                    }
                }
                d = self.data.pop() => {
                    if let Some(r) = d {
                        self.decode(r);
                    }
                }
            }
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Consumer> {
        // The consumer state stays consistent if a holder panicked (plain counters and queues).
        self.consumer.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// A pending event, with a `Dropped` report first if samples were lost since the last one.
    fn ready_event(&self) -> Option<LiveEvent> {
        let drops = self.data.dropped() + self.presence.dropped() + self.trains.dropped();
        let mut c = self.lock();
        if drops > c.reported_drops {
            let count = drops - c.reported_drops;
            c.reported_drops = drops;
            tracing::error!(count, "zenoh source ring overflow: samples dropped (data loss)");
            return Some(LiveEvent::Dropped { count, at: now_ns() });
        }
        c.pending.pop_front()
    }

    fn decode(&self, r: Received) {
        let key = r.sample.key_expr().as_str().to_string();
        let encoding = r.sample.encoding().to_string();
        let payload = r.sample.payload().to_bytes();
        let mut c = self.lock();
        let Consumer { decoder, pending, .. } = &mut *c;
        decoder.decode(&key, &encoding, &payload, r.at, pending);
    }

    /// Counters: received, decoded, malformed, dropped (ring overflow), per-sensor counts.
    pub fn stats(&self) -> LiveStats {
        let mut s = self.lock().decoder.stats().clone();
        s.received = self.data.pushed();
        s.dropped = self.data.dropped();
        s.presence_events = self.presence.pushed();
        s.presence_dropped = self.presence.dropped();
        s.queued = self.data.len();
        s
    }

    /// The session (a cheap clone), e.g. for the zenoh alert sink.
    pub fn session(&self) -> Session {
        self.session.clone()
    }

    /// The data key expression subscribed to.
    pub fn key_expr(&self) -> &str {
        &self.key_expr
    }

    /// The liveliness key expression subscribed to.
    pub fn liveliness_key_expr(&self) -> &str {
        &self.liveliness_key_expr
    }

    /// Undeclares the subscribers and closes the session (for every clone of it), each step
    /// bounded by [`CLOSE_TIMEOUT`]. Failures are logged: at shutdown there is nothing better
    /// to do.
    pub async fn close(mut self) {
        if let Some(s) = self.data_sub.take() {
            if !matches!(tokio::time::timeout(CLOSE_TIMEOUT, s.undeclare()).await, Ok(Ok(()))) {
                tracing::warn!("zenoh source: undeclaring the data subscriber failed or timed out");
            }
        }
        if let Some(s) = self.trains_sub.take() {
            if !matches!(tokio::time::timeout(CLOSE_TIMEOUT, s.undeclare()).await, Ok(Ok(()))) {
                tracing::warn!(
                    "zenoh source: undeclaring the trains subscriber failed or timed out"
                );
            }
        }
        if let Some(s) = self.alive_sub.take() {
            if !matches!(tokio::time::timeout(CLOSE_TIMEOUT, s.undeclare()).await, Ok(Ok(()))) {
                tracing::warn!(
                    "zenoh source: undeclaring the liveliness subscriber failed or timed out"
                );
            }
        }
        match tokio::time::timeout(CLOSE_TIMEOUT, self.session.close()).await {
            Ok(Ok(())) => tracing::info!("zenoh source closed"),
            Ok(Err(e)) => tracing::warn!(error = %e, "zenoh source: session close failed"),
            Err(_) => tracing::warn!("zenoh source: session close timed out"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presence_sensor_names() {
        assert_eq!(presence_sensor("vib/alive/s1/p36", "s1"), "p36");
        assert_eq!(presence_sensor("vib/alive/s1/a/b", "s1"), "a/b");
        assert_eq!(presence_sensor("other/alive/x", "s1"), "x");
    }
}
