//! The HTTP interface (axum, loopback by default): `/healthz`, `/metrics`, `/api/events`,
//! `/api/alerts`, `/api/sensors` and the status page `/`. Handlers only read: the shared status
//! (a short lock) and the SQLite history through a fresh read-only connection on a blocking
//! thread (WAL readers never block the writer).
//!
//! # HTTP
//!
//! `/healthz` (503 when the pipeline made no progress for 30 s), `/metrics` (Prometheus text:
//! blocks, samples, drops, gaps, malformed, per-sensor band levels and margins, alert states,
//! lag, sink queue/delivered/retries/failures, live counters, calibration), `/api/events?limit=N`,
//! `/api/alerts` (`active` and `history`), `/api/sensors`, and the status page `/` (each sensor's
//! latest spectrum against its criteria curves as inline SVG, active alerts, recent events). The
//! status page and metrics do not carry the synthetic label (the blocks the daemon analyses do
//! not carry the channel metadata).

use super::status::DaemonStatus;
use crate::sink::sqlite::{open_reader, query};
use axum::extract::{Query, State};
use axum::http::{header, StatusCode};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use serde::Deserialize;
use std::sync::Arc;
use std::time::Duration;
use tokio_util::sync::CancellationToken;

/// `/healthz` fails when the pipeline made no progress for this long.
pub const STALE_AFTER: Duration = Duration::from_secs(30);

/// `?limit=N` (default 100, at most 10 000).
#[derive(Debug, Deserialize)]
pub struct ListParams {
    pub limit: Option<u32>,
}

fn limit(p: &ListParams) -> u32 {
    p.limit.unwrap_or(100).min(10_000)
}

/// The router over the shared state.
pub fn router(shared: Arc<DaemonStatus>) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/healthz", get(healthz))
        .route("/metrics", get(metrics))
        .route("/api/events", get(events))
        .route("/api/alerts", get(alerts))
        .route("/api/sensors", get(sensors))
        .with_state(shared)
}

/// Serves until `cancel` fires.
pub async fn serve(
    listener: tokio::net::TcpListener,
    shared: Arc<DaemonStatus>,
    cancel: CancellationToken,
) -> std::io::Result<()> {
    axum::serve(listener, router(shared))
        .with_graceful_shutdown(async move { cancel.cancelled().await })
        .await
}

fn internal(e: impl std::fmt::Display) -> Response {
    (StatusCode::INTERNAL_SERVER_ERROR, format!("error: {e}\n")).into_response()
}

async fn healthz(State(s): State<Arc<DaemonStatus>>) -> Response {
    let (fresh, body) = {
        let st = s.lock();
        let age = st.last_progress.map(|t| t.elapsed());
        let fresh = st.sources_up && age.is_some_and(|a| a < STALE_AFTER);
        let body = serde_json::json!({
            "status": if fresh { "ok" } else { "stale" },
            "sources_up": st.sources_up,
            "sources_done": st.sources_done,
            "last_progress_s": age.map(|a| a.as_secs_f64()),
            "active_alerts": st.active_alerts.len(),
            "lag_s": st.lag_s,
        });
        (fresh, body)
    };
    let code = if fresh { StatusCode::OK } else { StatusCode::SERVICE_UNAVAILABLE };
    (code, Json(body)).into_response()
}

async fn metrics(State(s): State<Arc<DaemonStatus>>) -> Response {
    let body = super::metrics::render(&s);
    ([(header::CONTENT_TYPE, "text/plain; version=0.0.4; charset=utf-8")], body).into_response()
}

async fn events(State(s): State<Arc<DaemonStatus>>, Query(p): Query<ListParams>) -> Response {
    let db = s.db_path.clone();
    let n = limit(&p);
    let r = tokio::task::spawn_blocking(move || {
        let c = open_reader(&db)?;
        query::events(&c, &db, n)
    })
    .await;
    match r {
        Ok(Ok(rows)) => Json(serde_json::json!({ "events": rows })).into_response(),
        Ok(Err(e)) => internal(e),
        Err(e) => internal(e),
    }
}

async fn alerts(State(s): State<Arc<DaemonStatus>>, Query(p): Query<ListParams>) -> Response {
    let db = s.db_path.clone();
    let n = limit(&p);
    let active = s.lock().active_alerts.clone();
    let r = tokio::task::spawn_blocking(move || {
        let c = open_reader(&db)?;
        query::alerts(&c, &db, n)
    })
    .await;
    match r {
        Ok(Ok(rows)) => {
            Json(serde_json::json!({ "active": active, "history": rows })).into_response()
        }
        Ok(Err(e)) => internal(e),
        Err(e) => internal(e),
    }
}

async fn sensors(State(s): State<Arc<DaemonStatus>>) -> Response {
    let sensors: Vec<_> = s.lock().sensors.values().cloned().collect();
    Json(serde_json::json!({ "site": s.site_id, "sensors": sensors })).into_response()
}

async fn page(State(s): State<Arc<DaemonStatus>>) -> Response {
    let db = s.db_path.clone();
    let recent = match tokio::task::spawn_blocking(move || {
        open_reader(&db).and_then(|c| query::events(&c, &db, 20))
    })
    .await
    {
        Ok(Ok(events)) => events,
        // The page still shows the live status; the recent-events table is empty and the
        // failure is logged (the /api/events answer reports it as an error).
        Ok(Err(e)) => {
            tracing::warn!(error = %e, "status page: recent events not readable");
            Vec::new()
        }
        Err(e) => {
            tracing::error!(error = %e, "status page: the events query task failed");
            Vec::new()
        }
    };
    Html(super::page::render(&s, &recent)).into_response()
}
