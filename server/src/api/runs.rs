//! Run handlers.

use super::Shared;
use super::auth::require;
use super::error::{ApiErr, ApiResult};
use axum::Json;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::IntoResponse;
use uuid::Uuid;
use wire::{ApiError, ProgressSample, Role, RunView};

/// One run.
#[utoipa::path(get, path = "/api/v1/runs/{id}", tag = "runs", params(("id" = Uuid, Path)),
    responses((status = 200, body = RunView), (status = 404, body = ApiError)))]
pub async fn get(State(state): State<Shared>, headers: HeaderMap, Path(id): Path<Uuid>) -> ApiResult<Json<RunView>> {
    require(&state, &headers, Role::Read).await?;
    Ok(Json(state.store.run(id).await?))
}

/// Queues a failed run again.
#[utoipa::path(post, path = "/api/v1/runs/{id}/retry", tag = "runs", params(("id" = Uuid, Path)),
    responses((status = 200, body = RunView), (status = 409, body = ApiError)))]
pub async fn retry(State(state): State<Shared>, headers: HeaderMap, Path(id): Path<Uuid>) -> ApiResult<Json<RunView>> {
    require(&state, &headers, Role::Submit).await?;
    state.store.retry(id).await?;
    Ok(Json(state.store.run(id).await?))
}

/// A file the worker uploaded with the run (`pile.svg`, `result.json`, `final.vtk.gz`, …).
#[utoipa::path(get, path = "/api/v1/runs/{id}/files/{name}", tag = "runs",
    params(("id" = Uuid, Path), ("name" = String, Path)),
    responses((status = 200, content_type = "application/octet-stream"), (status = 404, body = ApiError)))]
pub async fn file(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path((id, name)): Path<(Uuid, String)>,
) -> ApiResult<impl IntoResponse> {
    require(&state, &headers, Role::Read).await?;
    let bytes = state.store.file(id, &name).await?;
    let kind = match name.rsplit('.').next() {
        Some("svg") => "image/svg+xml",
        Some("json") => "application/json",
        Some("gz") => "application/gzip",
        Some("png") => "image/png",
        _ => "application/octet-stream",
    };
    Ok((StatusCode::OK, [(header::CONTENT_TYPE, kind)], bytes))
}

/// The time series of the run's current attempt (kinetic energy and the angle estimate against
/// simulated time), oldest first; the run's `progress` events carry the points that follow.
#[utoipa::path(get, path = "/api/v1/runs/{id}/progress", tag = "runs", params(("id" = Uuid, Path)),
    responses((status = 200, body = [ProgressSample]), (status = 404, body = ApiError)))]
pub async fn progress(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
) -> ApiResult<Json<Vec<ProgressSample>>> {
    require(&state, &headers, Role::Read).await?;
    Ok(Json(state.store.progress_history(id).await?))
}

/// The final state of the run as a picture: its spheres from the side with the fitted flank
/// lines or the tilted plate, drawn from the uploaded `final.vtk.gz` (404 before it is there).
#[utoipa::path(get, path = "/api/v1/runs/{id}/picture.svg", tag = "runs", params(("id" = Uuid, Path)),
    responses((status = 200, content_type = "image/svg+xml"), (status = 404, body = ApiError)))]
pub async fn picture(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
) -> ApiResult<impl IntoResponse> {
    require(&state, &headers, Role::Read).await?;
    let run = state.store.run(id).await?;
    let campaign = state.store.campaign(run.campaign_id).await?;
    let gz = state.store.file(id, "final.vtk.gz").await?;
    let report = state.store.run_report(id).await?;
    let (trial, preset) = (campaign.spec.trial, campaign.spec.preset);
    // Decompressing and drawing a large snapshot takes a while: off the async threads.
    let svg = tokio::task::spawn_blocking(move || {
        use std::io::Read;
        let mut text = String::new();
        flate2::read::GzDecoder::new(&gz[..])
            .read_to_string(&mut text)
            .map_err(|e| format!("final.vtk.gz does not decompress: {e}"))?;
        let particles = crate::picture::parse_vtk(&text)?;
        Ok::<_, String>(crate::picture::render(&particles, report.as_ref(), &trial, &preset))
    })
    .await
    .map_err(|e| ApiErr::new(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?
    .map_err(|e| ApiErr::new(StatusCode::UNPROCESSABLE_ENTITY, e))?;
    Ok((
        StatusCode::OK,
        [(header::CONTENT_TYPE, "image/svg+xml"), (header::CACHE_CONTROL, "private, max-age=3600")],
        svg,
    ))
}
