//! Operations: health, metrics, the OpenAPI document, workers, tokens.

use super::Shared;
use super::auth::require;
use super::body::Body;
use super::error::{ApiErr, ApiResult};
use axum::Json;
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::IntoResponse;
use serde::{Deserialize, Serialize};
use std::fmt::Write;
use std::sync::atomic::Ordering;
use utoipa::{OpenApi, ToSchema};
use uuid::Uuid;
use wire::{ApiError, Role, Whoami, WorkerView};

/// The OpenAPI document, generated from the handlers and the wire types.
#[derive(Debug, OpenApi)]
#[openapi(
    info(title = "demcal", description = "DEM calibration campaigns, their job queue and analysis"),
    paths(
        super::campaigns::create, super::campaigns::list, super::campaigns::get, super::campaigns::runs,
        super::campaigns::cancel, super::campaigns::remove, super::campaigns::analysis, super::campaigns::optimum,
        super::campaigns::get_optimum, super::campaigns::verify, super::campaigns::verification,
        super::runs::get, super::runs::retry, super::runs::file, super::runs::progress, super::runs::picture,
        super::catalog::get,
        super::jobs::claim, super::jobs::heartbeat, super::jobs::put_file, super::jobs::complete,
        super::jobs::fail, super::jobs::release,
        super::events::all_events, super::events::campaign_events,
        workers, whoami, create_token, healthz, metrics, openapi
    ),
    components(schemas(
        wire::CampaignSpec, wire::FactorSpec, wire::DesignSpec, wire::FixedFrom, wire::Target,
        wire::CampaignView, wire::CampaignState, wire::RunCounts, wire::RunView, wire::RunState, wire::WorkerView,
        wire::Claim, wire::Job, wire::Progress, wire::HeartbeatReply, wire::Completion, wire::Failure, wire::Release,
        wire::ApiError, wire::FieldError, wire::Event, wire::Role, wire::Whoami, wire::CurrentJob,
        wire::ProgressSample, super::catalog::Catalog, super::catalog::TrialInfo, super::catalog::PresetInfo,
        super::catalog::ParameterInfo, super::catalog::DesignInfo, super::catalog::Limits,
        super::campaigns::OptimumRequest, super::campaigns::OptimumReply, super::campaigns::VerifyRequest,
        crate::analysis::VerificationRow, crate::analysis::Replicates, TokenRequest, TokenReply
    )),
    modifiers(&Bearer)
)]
pub struct ApiDoc;

#[derive(Debug)]
struct Bearer;

impl utoipa::Modify for Bearer {
    fn modify(&self, doc: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityRequirement, SecurityScheme};
        let components = doc.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "bearer",
            SecurityScheme::Http(HttpBuilder::new().scheme(HttpAuthScheme::Bearer).build()),
        );
        doc.security = Some(vec![SecurityRequirement::new("bearer", Vec::<String>::new())]);
    }
}

/// The OpenAPI 3.1 document of this API.
#[utoipa::path(get, path = "/api/v1/openapi.json", tag = "ops", responses((status = 200, body = Object)))]
pub async fn openapi() -> impl IntoResponse {
    Json(ApiDoc::openapi())
}

/// Alive and the database answers.
#[utoipa::path(get, path = "/healthz", tag = "ops", responses((status = 200, body = String), (status = 503, body = String)))]
pub async fn healthz(State(state): State<Shared>) -> impl IntoResponse {
    match sqlx::query_scalar::<_, i64>("SELECT 1").fetch_one(state.store.pool()).await {
        Ok(_) => (StatusCode::OK, "ok\n".to_string()),
        Err(e) => (StatusCode::SERVICE_UNAVAILABLE, format!("database: {e}\n")),
    }
}

/// Bucket bounds of the run-duration histogram, s: tiny runs take seconds, quick ones a minute,
/// paper-scale ones hours.
const DURATION_BUCKETS: [f64; 9] = [1.0, 5.0, 15.0, 30.0, 60.0, 120.0, 300.0, 900.0, 3600.0];

/// Prometheus text: jobs by state, claims, run durations.
#[utoipa::path(get, path = "/metrics", tag = "ops", responses((status = 200, body = String, content_type = "text/plain")))]
pub async fn metrics(State(state): State<Shared>) -> ApiResult<impl IntoResponse> {
    let mut out = String::new();
    let _ = writeln!(out, "# HELP demcal_jobs Runs by state.\n# TYPE demcal_jobs gauge");
    let counts = state.store.run_state_counts().await?;
    for s in ["queued", "running", "done", "failed", "cancelled"] {
        let n = counts.iter().find(|(k, _)| k == s).map(|(_, n)| *n).unwrap_or(0);
        let _ = writeln!(out, "demcal_jobs{{state=\"{s}\"}} {n}");
    }
    let _ =
        writeln!(out, "# HELP demcal_claims_total Claims answered since start.\n# TYPE demcal_claims_total counter");
    let _ = writeln!(out, "demcal_claims_total{{result=\"job\"}} {}", state.claims.load(Ordering::Relaxed));
    let _ = writeln!(out, "demcal_claims_total{{result=\"empty\"}} {}", state.empty_claims.load(Ordering::Relaxed));
    let durations = state.store.run_durations().await?;
    let _ = writeln!(out, "# HELP demcal_run_duration_seconds Claim to completion of finished runs.");
    let _ = writeln!(out, "# TYPE demcal_run_duration_seconds histogram");
    for b in DURATION_BUCKETS {
        let n = durations.iter().filter(|d| **d <= b).count();
        let _ = writeln!(out, "demcal_run_duration_seconds_bucket{{le=\"{b}\"}} {n}");
    }
    let _ = writeln!(out, "demcal_run_duration_seconds_bucket{{le=\"+Inf\"}} {}", durations.len());
    let _ = writeln!(out, "demcal_run_duration_seconds_sum {}", durations.iter().sum::<f64>());
    let _ = writeln!(out, "demcal_run_duration_seconds_count {}", durations.len());
    Ok(([(header::CONTENT_TYPE, "text/plain; version=0.0.4")], out))
}

/// The workers seen.
#[utoipa::path(get, path = "/api/v1/workers", tag = "ops", responses((status = 200, body = [WorkerView])))]
pub async fn workers(State(state): State<Shared>, headers: HeaderMap) -> ApiResult<Json<Vec<WorkerView>>> {
    require(&state, &headers, Role::Read).await?;
    Ok(Json(state.store.workers().await?))
}

/// The role of the caller's token: `role: null` without one (the page then shows its login
/// form, or reads on an open-read server), 401 for a token the server does not know.
#[utoipa::path(get, path = "/api/v1/whoami", tag = "ops",
    responses((status = 200, body = Whoami), (status = 401, body = ApiError)))]
pub async fn whoami(State(state): State<Shared>, headers: HeaderMap) -> ApiResult<Json<Whoami>> {
    let role = match super::auth::presented(&headers, Role::Read) {
        Some(token) => Some(
            state
                .store
                .token_role(token)
                .await?
                .ok_or_else(|| ApiErr::new(StatusCode::UNAUTHORIZED, "unknown token"))?,
        ),
        None => None,
    };
    Ok(Json(Whoami { role, open_read: state.open_read }))
}

/// What `POST /api/v1/tokens` takes.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TokenRequest {
    /// The role.
    pub role: Role,
    /// A note for people ("node 7", "Jane's laptop").
    #[serde(default)]
    pub label: Option<String>,
}

/// A new token: shown once, stored hashed.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct TokenReply {
    /// Its id.
    pub id: Uuid,
    /// The token.
    pub token: String,
    /// Its role.
    pub role: Role,
}

/// Creates a token (admin only).
#[utoipa::path(post, path = "/api/v1/tokens", tag = "ops", request_body = TokenRequest,
    responses((status = 201, body = TokenReply), (status = 403, body = ApiError)))]
pub async fn create_token(
    State(state): State<Shared>,
    headers: HeaderMap,
    Body(req): Body<TokenRequest>,
) -> ApiResult<(StatusCode, Json<TokenReply>)> {
    require(&state, &headers, Role::Admin).await?;
    let (id, token) = state.store.create_token(req.role, req.label.as_deref()).await?;
    Ok((StatusCode::CREATED, Json(TokenReply { id, token, role: req.role })))
}

/// 404 for any other API path.
pub async fn not_found() -> ApiErr {
    ApiErr::not_found("this API path")
}
