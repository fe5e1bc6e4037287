//! Replay pacing under tokio's paused clock (current-thread runtime, no zenoh): real time,
//! ×N and as fast as possible, measured in virtual time, and the channel policy (a full
//! channel makes the replay wait; nothing is dropped).
#![allow(clippy::unwrap_used)] // test helpers: a panic is a test failure

use crate::serve_common;
use metrovib::app::serve::config::{AtEnd, PacingMode};
use metrovib::app::serve::pacing::Pacer;
use metrovib::app::serve::replay_source::{run_replay, SourceItem};
use metrovib::app::serve::settings::{Pacing, ReplaySource};
use metrovib::source::live::LiveEvent;
use metrovib::units::TimestampNs;
use serve_common::*;
use std::time::Duration;
use tokio::sync::mpsc;
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

#[tokio::test(start_paused = true)]
async fn pacer_maps_log_time_to_instants() {
    let now = Instant::now();
    let mut p = Pacer::new(Some(2.0));
    assert_eq!(p.due(TimestampNs(10_000_000_000), now), Some(now));
    assert_eq!(p.due(TimestampNs(14_000_000_000), now), Some(now + Duration::from_secs(2)));
    // A step back re-anchors; so does a jump beyond the longest wait.
    assert_eq!(p.due(TimestampNs(1_000_000_000), now), Some(now));
    assert_eq!(p.due(TimestampNs(1_000_000_000 + 3_600_000_000_000), now), Some(now));
    assert_eq!(Pacer::new(None).due(TimestampNs(5), now), None);
}

async fn replay(
    path: std::path::PathBuf,
    pacing: PacingMode,
    speed: f64,
    at_end: AtEnd,
    cap: usize,
) -> (Vec<SourceItem>, Duration) {
    let pacing = match pacing {
        PacingMode::Fast => Pacing::Fast,
        PacingMode::Realtime => Pacing::Realtime { speed },
    };
    let cfg = ReplaySource { path, pacing, at_end };
    let (tx, mut rx) = mpsc::channel(cap);
    let cancel = CancellationToken::new();
    let start = Instant::now();
    let c2 = cancel.clone();
    let h = tokio::spawn(run_replay(cfg, tx, c2));
    let mut items = Vec::new();
    while let Some(it) = rx.recv().await {
        items.push(it);
        if items.len() >= 120 {
            cancel.cancel();
        }
    }
    let stats = h.await.unwrap().unwrap();
    assert!(stats.blocks as usize >= items.len().min(60));
    (items, start.elapsed())
}

fn rec(dir: &std::path::Path) -> std::path::PathBuf {
    let p = dir.join("r.mcap");
    write_recording(
        &p,
        &Spec {
            duration_s: 60,
            passbys_s: vec![],
            missing_blocks: vec![],
            clipped_blocks: vec![],
            ..Spec::default()
        },
    );
    p
}

#[tokio::test(start_paused = true)]
async fn realtime_pacing_takes_the_recording_duration() {
    let dir = tempfile::tempdir().unwrap();
    let (items, took) = replay(rec(dir.path()), PacingMode::Realtime, 1.0, AtEnd::Stop, 4).await;
    assert_eq!(items.len(), 60);
    // The last block (t = 59 s) is released 59 s after the first.
    let span = items[59].sent - items[0].sent;
    assert!((span.as_secs_f64() - 59.0).abs() < 0.01, "{span:?}");
    assert!(took >= Duration::from_secs(59));
}

#[tokio::test(start_paused = true)]
async fn speed_factor_and_fast_pacing() {
    let dir = tempfile::tempdir().unwrap();
    let (items, _) = replay(rec(dir.path()), PacingMode::Realtime, 4.0, AtEnd::Stop, 4).await;
    let span = items[59].sent - items[0].sent;
    assert!((span.as_secs_f64() - 59.0 / 4.0).abs() < 0.01, "{span:?}");
    let (items, took) = replay(rec(dir.path()), PacingMode::Fast, 1.0, AtEnd::Stop, 1).await;
    assert_eq!(items.len(), 60, "a capacity-1 channel blocks the replay but drops nothing");
    assert!(took < Duration::from_millis(1), "fast replay took {took:?} of virtual time");
}

#[tokio::test(start_paused = true)]
async fn loop_continues_time_and_sample_index() {
    let dir = tempfile::tempdir().unwrap();
    let (items, _) = replay(rec(dir.path()), PacingMode::Fast, 1.0, AtEnd::Loop, 8).await;
    assert!(items.len() >= 120);
    let blocks: Vec<_> = items
        .iter()
        .filter_map(|i| match &i.event {
            LiveEvent::Block(b) => Some(b.clone()),
            _ => None,
        })
        .collect();
    for w in blocks.windows(2).take(110) {
        assert_eq!(
            w[1].first_sample_index,
            w[0].first_sample_index + 256,
            "contiguous across the loop"
        );
        assert_eq!(w[1].t0.0 - w[0].t0.0, 1_000_000_000);
    }
}
