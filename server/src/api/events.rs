//! Server-Sent Events: the event log, streamed. A client that reconnects with `Last-Event-ID`
//! (browsers do) gets what it missed; a new one starts at the present unless it asks `?after=0`.

use super::Shared;
use super::auth::require;
use super::error::ApiResult;
use axum::extract::{Path, Query, State};
use axum::http::HeaderMap;
use axum::response::sse::{Event as SseEvent, KeepAlive, Sse};
use futures_util::Stream;
use serde::Deserialize;
use std::convert::Infallible;
use std::time::Duration;
use utoipa::IntoParams;
use uuid::Uuid;
use wire::Role;

/// How often a stream looks for new events, ms: live enough for a dashboard, and an indexed
/// query of nothing costs microseconds.
pub const POLL_MS: u64 = 250;

/// Where to start.
#[derive(Debug, Deserialize, IntoParams)]
pub struct Since {
    /// Events after this id (default: from now on).
    pub after: Option<i64>,
}

/// Every event.
#[utoipa::path(get, path = "/api/v1/events", tag = "events", params(Since),
    responses((status = 200, description = "text/event-stream of wire::Event", content_type = "text/event-stream")))]
pub async fn all_events(
    State(state): State<Shared>,
    headers: HeaderMap,
    Query(q): Query<Since>,
) -> ApiResult<Sse<impl Stream<Item = Result<SseEvent, Infallible>>>> {
    stream(state, headers, q, None).await
}

/// The events of one campaign.
#[utoipa::path(get, path = "/api/v1/campaigns/{id}/events", tag = "events", params(("id" = Uuid, Path), Since),
    responses((status = 200, description = "text/event-stream of wire::Event", content_type = "text/event-stream")))]
pub async fn campaign_events(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
    Query(q): Query<Since>,
) -> ApiResult<Sse<impl Stream<Item = Result<SseEvent, Infallible>>>> {
    state.store.campaign(id).await?;
    stream(state, headers, q, Some(id)).await
}

async fn stream(
    state: Shared,
    headers: HeaderMap,
    q: Since,
    campaign: Option<Uuid>,
) -> ApiResult<Sse<impl Stream<Item = Result<SseEvent, Infallible>>>> {
    require(&state, &headers, Role::Read).await?;
    let last = headers.get("last-event-id").and_then(|v| v.to_str().ok()).and_then(|v| v.parse::<i64>().ok());
    let start = match last.or(q.after) {
        Some(id) => id,
        None => state.store.last_event_id().await?,
    };
    // A stream ends when the server shuts down (a browser reconnects to the next one by itself).
    let stopping = state.stopping.subscribe();
    let s = futures_util::stream::unfold(
        (state, start, Vec::<wire::Event>::new(), stopping),
        move |(state, mut after, mut pending, mut stopping)| async move {
            loop {
                if *stopping.borrow() {
                    return None;
                }
                if let Some(e) = pending.pop() {
                    after = e.id;
                    let sse = SseEvent::default()
                        .id(e.id.to_string())
                        .event(e.kind.clone())
                        .json_data(&e)
                        .unwrap_or_else(|_| SseEvent::default().comment("unserialisable event"));
                    return Some((Ok(sse), (state, after, pending, stopping)));
                }
                let wait = match state.store.events_since(after, campaign, 500).await {
                    Ok(events) if !events.is_empty() => {
                        pending = events;
                        pending.reverse();
                        continue;
                    }
                    Ok(_) => Duration::from_millis(POLL_MS),
                    Err(e) => {
                        tracing::warn!("event stream: {e}");
                        Duration::from_secs(1)
                    }
                };
                tokio::select! {
                    _ = tokio::time::sleep(wait) => {}
                    _ = stopping.changed() => return None,
                }
            }
        },
    );
    Ok(Sse::new(s).keep_alive(KeepAlive::new().interval(Duration::from_secs(15))))
}
