//! Run handlers.

use super::Shared;
use super::auth::require;
use super::error::ApiResult;
use axum::Json;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::IntoResponse;
use uuid::Uuid;
use wire::{ApiError, Role, RunView};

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
