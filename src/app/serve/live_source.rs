//! The live zenoh source in the daemon: a forwarder task that loops [`ZenohSource::recv`] and
//! sends [`SourceItem`]s into the same pipeline channel as the replay sources, writes the blocks
//! to the optional rolling MCAP recorder and refreshes the live counters shown in `/metrics`.
//!
//! Channel policy: the forwarder **awaits** the pipeline channel. This never blocks zenoh:
//! zenoh's callback only pushes into the source's drop-oldest ring, and `recv()` is called only
//! once the previous event was accepted, so back-pressure accumulates in that ring, which drops
//! its oldest sample when full, counts it (`LiveStats::dropped`, `metrovib_live_dropped_total`)
//! and reports it as a [`LiveEvent::Dropped`] that the pipeline adds to
//! `metrovib_dropped_samples_total`. A second drop counter here would count the same loss twice.
//!
//! Presence events carry the short sensor id of the liveliness key (`p36`); they are mapped to
//! the pipeline's sensor id: the configured sensor on topic `/vib/<site>/<sensor>/accel`, else
//! `<site>/<sensor>` (what the pipeline calls a block's unconfigured sensor).
//!
//! # Live zenoh in the daemon
//!
//! `[sources.zenoh]` (the keys of `source::zenoh`, validated with their key paths) runs a
//! forwarder task beside the replay sources: it loops `ZenohSource::recv()` and sends the events
//! into the same 256-item pipeline channel. It awaits that channel: zenoh is never blocked (its
//! callback only fills the source's drop-oldest ring), so back-pressure piles up in the ring,
//! whose drops are counted once (`metrovib_live_dropped_total` and, through `LiveEvent::Dropped`,
//! `metrovib_dropped_samples_total` plus the `dropped` health alert). Presence
//! (`vib/alive/<site>/<sensor>`) is mapped to the pipeline's sensor id (the configured sensor on
//! `/vib/<site>/<sensor>/accel`, else `<site>/<sensor>`); a token that disappears raises
//! `offline` once `health.offline_s` has passed, a returning publisher clears it.
//! `[sources.zenoh.recording]` writes every live block to rolling MCAP files in
//! `<state_dir>/live/`. `/metrics` adds `metrovib_live_{received,decoded,malformed,dropped,
//! presence_events}_total` and `metrovib_live_queued`. A third subscriber on `vib/<site>/trains`
//! (`trains_key_expr`, its own ring of 256) turns the operator's train log into
//! `LiveEvent::Train`; a message that is not one becomes `Malformed` naming the key.
//!
//! Tests (`cargo test --test it serve_live`, ports 18400–18499, the real daemon binary, real zenoh
//! sessions, the Python publisher and the real `prometheus-alertmanager`):
//! `live_alarm_over_zenoh_reaches_the_zenoh_alert_topic_and_python_blocks_arrive` (Rust publisher
//! → raised alarm JSON on `vib/<site>/alerts`, live counters in `/metrics`, Python blocks
//! decoded, rolling file written), `liveliness_token_gone_raises_offline_and_a_returning_publisher_clears_it`,
//! `alertmanager_lists_the_live_alarm_then_resolves_it`,
//! `alertmanager_down_at_first_gets_the_queued_alert_once_started`,
//! `live_config_problems_are_reported_with_their_key_paths`,
//! `zenoh_sink_without_a_source_uses_its_own_session`.

use super::replay_source::SourceItem;
use super::status::DaemonStatus;
use crate::config::Site;
use crate::source::live::LiveEvent;
use crate::source::rolling::RollingRecorder;
use crate::source::zenoh::ZenohSource;
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::mpsc;
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

/// How often the live counters are copied into the shared status.
const STATS_EVERY: Duration = Duration::from_millis(500);

/// The pipeline's sensor id for the short id of a liveliness key.
pub fn pipeline_sensor(site: &Site, short: &str) -> String {
    let topic = format!("/vib/{}/{short}/accel", site.id);
    match site.sensor_for_topic(&topic).sensor {
        Some(s) => s.id.clone(),
        None => format!("{}/{short}", site.id),
    }
}

/// What the forwarder did.
#[derive(Debug, Default, Clone, PartialEq)]
pub struct ForwardStats {
    pub events: u64,
    pub blocks_recorded: u64,
    pub record_errors: u64,
}

fn wall_ns() -> i64 {
    let d = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    i64::try_from(d.as_nanos()).unwrap_or(i64::MAX)
}

/// Runs until `cancel` fires, the source ends or the pipeline is gone. Returns the recorder (to
/// be finished after the pipeline has drained) and the counts.
pub async fn forward(
    src: Arc<ZenohSource>,
    site: Arc<Site>,
    tx: mpsc::Sender<SourceItem>,
    mut recorder: Option<RollingRecorder>,
    shared: Arc<DaemonStatus>,
    cancel: CancellationToken,
) -> (Option<RollingRecorder>, ForwardStats) {
    let mut stats = ForwardStats::default();
    let mut tick = tokio::time::interval(STATS_EVERY);
    tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let publish = |shared: &DaemonStatus, src: &ZenohSource| {
        let s = src.stats();
        match shared.live.lock() {
            Ok(mut l) => *l = Some(s),
            Err(p) => *p.into_inner() = Some(s),
        }
    };
    loop {
        let ev = tokio::select! {
            _ = cancel.cancelled() => break,
            _ = tick.tick() => {
                publish(&shared, &src);
                continue;
            }
            ev = src.recv() => ev,
        };
        let Some(ev) = ev else {
            tracing::warn!("zenoh source ended (session closed)");
            break;
        };
        let ev = match ev {
            LiveEvent::Presence { sensor, online, at } => {
                LiveEvent::Presence { sensor: pipeline_sensor(&site, &sensor), online, at }
            }
            LiveEvent::Block(b) => {
                if let Some(r) = recorder.as_mut() {
                    match r.write(&b, wall_ns()) {
                        Ok(()) => stats.blocks_recorded += 1,
                        Err(e) => {
                            stats.record_errors += 1;
                            tracing::error!(error = %e, sensor = %b.sensor_id,
                                "rolling recording: write failed (block still analysed)");
                        }
                    }
                }
                LiveEvent::Block(b)
            }
            other => other,
        };
        stats.events += 1;
        let item = SourceItem { event: ev, sent: Instant::now() };
        tokio::select! {
            r = tx.send(item) => if r.is_err() { break },
            _ = cancel.cancelled() => break,
        }
    }
    publish(&shared, &src);
    (recorder, stats)
}
