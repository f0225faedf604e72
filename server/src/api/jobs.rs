//! The worker side: claim, heartbeat, upload, complete, fail, release. Every write after the
//! claim is fenced by the attempt number; a lost lease answers 409.

use super::Shared;
use super::auth::require;
use super::body::Body;
use super::error::{ApiErr, ApiResult};
use crate::store::{ClaimOutcome, Finished};
use axum::Json;
use axum::body::Bytes;
use axum::extract::{Path, Query, State};
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use std::sync::atomic::Ordering;
use utoipa::IntoParams;
use uuid::Uuid;
use wire::{ApiError, Claim, Completion, Failure, FieldError, HeartbeatReply, Job, Progress, Release, Role};

/// Leases the next queued run (204 when there is none).
#[utoipa::path(post, path = "/api/v1/jobs/claim", tag = "jobs", request_body = Claim,
    responses((status = 200, body = Job), (status = 204), (status = 401, body = ApiError), (status = 403, body = ApiError)))]
pub async fn claim(State(state): State<Shared>, headers: HeaderMap, Body(c): Body<Claim>) -> ApiResult<Response> {
    require(&state, &headers, Role::Worker).await?;
    let name = c.worker_name.trim();
    if name.is_empty() || name.len() > 200 {
        return Err(ApiErr::fields(vec![FieldError::new("worker_name", "must be 1–200 characters")]));
    }
    match state.store.claim(c.worker_id, name, &state.policy).await? {
        ClaimOutcome::Job(job) => {
            state.claims.fetch_add(1, Ordering::Relaxed);
            tracing::info!(run = %job.run_id, attempt = job.attempt, worker = name, "claimed");
            Ok(Json(*job).into_response())
        }
        ClaimOutcome::Empty => {
            state.empty_claims.fetch_add(1, Ordering::Relaxed);
            Ok(StatusCode::NO_CONTENT.into_response())
        }
    }
}

/// Extends the lease and records progress; `proceed: false` when the campaign was cancelled.
#[utoipa::path(post, path = "/api/v1/jobs/{id}/heartbeat", tag = "jobs", params(("id" = Uuid, Path)),
    request_body = Progress,
    responses((status = 200, body = HeartbeatReply), (status = 409, body = ApiError)))]
pub async fn heartbeat(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
    Body(p): Body<Progress>,
) -> ApiResult<Json<HeartbeatReply>> {
    require(&state, &headers, Role::Worker).await?;
    check_progress(&p)?;
    Ok(Json(state.store.heartbeat(id, &p, &state.policy).await?))
}

fn check_progress(p: &Progress) -> ApiResult<()> {
    let mut bad = Vec::new();
    for (name, v) in [
        ("fraction", Some(p.fraction)),
        ("sim_time_s", Some(p.sim_time_s)),
        ("kinetic_energy_j", Some(p.kinetic_energy_j)),
        ("elapsed_s", Some(p.elapsed_s)),
        ("angle_deg", p.angle_deg),
    ] {
        if let Some(v) = v
            && !v.is_finite()
        {
            bad.push(FieldError::new(name, format!("must be finite, got {v}")));
        }
    }
    if p.samples.len() > MAX_SAMPLES_PER_HEARTBEAT {
        bad.push(FieldError::new(
            "samples",
            format!("at most {MAX_SAMPLES_PER_HEARTBEAT} reports a heartbeat, got {}", p.samples.len()),
        ));
    }
    for (i, s) in p.samples.iter().enumerate() {
        for (name, v) in [
            ("fraction", Some(s.fraction)),
            ("sim_time_s", Some(s.sim_time_s)),
            ("kinetic_energy_j", Some(s.kinetic_energy_j)),
            ("elapsed_s", Some(s.elapsed_s)),
            ("angle_deg", s.angle_deg),
        ] {
            if let Some(v) = v
                && !v.is_finite()
            {
                bad.push(FieldError::new(format!("samples[{i}].{name}"), format!("must be finite, got {v}")));
            }
        }
    }
    if bad.is_empty() { Ok(()) } else { Err(ApiErr::fields(bad)) }
}

/// Most progress reports one heartbeat may carry (a worker thins what it collects to fewer).
pub const MAX_SAMPLES_PER_HEARTBEAT: usize = 2000;

/// The attempt of a file upload.
#[derive(Debug, Deserialize, IntoParams)]
pub struct AttemptQuery {
    /// The fencing number of the lease.
    pub attempt: u32,
}

/// Uploads a file of the run (raw body), fenced by the lease.
#[utoipa::path(put, path = "/api/v1/jobs/{id}/files/{name}", tag = "jobs",
    params(("id" = Uuid, Path), ("name" = String, Path), AttemptQuery),
    request_body(content = Vec<u8>, content_type = "application/octet-stream"),
    responses((status = 204), (status = 409, body = ApiError), (status = 413, body = ApiError)))]
pub async fn put_file(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path((id, name)): Path<(Uuid, String)>,
    Query(q): Query<AttemptQuery>,
    body: Bytes,
) -> ApiResult<StatusCode> {
    require(&state, &headers, Role::Worker).await?;
    let ok = !name.is_empty()
        && name.len() <= 100
        && name.chars().all(|c| c.is_ascii_alphanumeric() || "._-".contains(c))
        && !name.starts_with('.');
    if !ok {
        return Err(ApiErr::fields(vec![FieldError::new(
            "name",
            format!("{name:?}: letters, digits, '.', '_', '-' only"),
        )]));
    }
    state.store.put_file(id, q.attempt, &name, &body).await?;
    Ok(StatusCode::NO_CONTENT)
}

/// Stores the result (harmless when repeated; 409 from an attempt that lost the lease).
#[utoipa::path(post, path = "/api/v1/jobs/{id}/complete", tag = "jobs", params(("id" = Uuid, Path)),
    request_body = Completion,
    responses((status = 200), (status = 409, body = ApiError)))]
pub async fn complete(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
    Body(c): Body<Completion>,
) -> ApiResult<StatusCode> {
    require(&state, &headers, Role::Worker).await?;
    if !c.report.is_object() {
        return Err(ApiErr::fields(vec![FieldError::new("report", "must be the trial's report object")]));
    }
    let finished = state.store.complete(id, c.attempt, &c.report).await?;
    tracing::info!(run = %id, attempt = c.attempt, response = ?c.report.get("response"), "completed");
    after(&state, finished);
    Ok(StatusCode::OK)
}

/// Records a failed attempt (queued again after a backoff, or failed for good).
#[utoipa::path(post, path = "/api/v1/jobs/{id}/fail", tag = "jobs", params(("id" = Uuid, Path)),
    request_body = Failure,
    responses((status = 200), (status = 409, body = ApiError)))]
pub async fn fail(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
    Body(f): Body<Failure>,
) -> ApiResult<StatusCode> {
    require(&state, &headers, Role::Worker).await?;
    let error: String = f.error.chars().take(4000).collect();
    let finished = state.store.fail(id, f.attempt, &error, f.retryable, &state.policy).await?;
    tracing::warn!(run = %id, attempt = f.attempt, retryable = f.retryable, "failed: {error}");
    after(&state, finished);
    Ok(StatusCode::OK)
}

/// Gives the job back unfinished.
#[utoipa::path(post, path = "/api/v1/jobs/{id}/release", tag = "jobs", params(("id" = Uuid, Path)),
    request_body = Release,
    responses((status = 200), (status = 409, body = ApiError)))]
pub async fn release(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
    Body(r): Body<Release>,
) -> ApiResult<StatusCode> {
    require(&state, &headers, Role::Worker).await?;
    state.store.release(id, r.attempt).await?;
    tracing::info!(run = %id, attempt = r.attempt, "released");
    Ok(StatusCode::OK)
}

/// A campaign that just finished is analysed off the request.
fn after(state: &Shared, finished: Finished) {
    if let Finished::Campaign(id) = finished {
        let state = state.clone();
        tokio::spawn(async move { crate::finish::analyse_campaign(&state, id).await });
    }
}
