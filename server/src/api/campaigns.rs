//! Campaign handlers.

use super::Shared;
use super::auth::require;
use super::body::Body;
use super::error::{ApiErr, ApiResult};
use crate::analysis::{VerificationRow, find_optimum, verification_row};
use crate::plan::plan;
use axum::Json;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, StatusCode};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use utoipa::ToSchema;
use uuid::Uuid;
use wire::{ApiError, CampaignSpec, CampaignView, DesignSpec, FieldError, Role, RunView};

/// Creates a campaign and queues its runs.
#[utoipa::path(post, path = "/api/v1/campaigns", request_body = CampaignSpec, tag = "campaigns",
    responses((status = 201, body = CampaignView), (status = 422, body = ApiError), (status = 401, body = ApiError)))]
pub async fn create(
    State(state): State<Shared>,
    headers: HeaderMap,
    Body(spec): Body<CampaignSpec>,
) -> ApiResult<(StatusCode, Json<CampaignView>)> {
    require(&state, &headers, Role::Submit).await?;
    let view = submit(&state, spec, None).await?;
    Ok((StatusCode::CREATED, Json(view)))
}

/// Plans and stores a campaign (also used by `verify`).
pub async fn submit(state: &Shared, spec: CampaignSpec, verifies: Option<(Uuid, usize)>) -> ApiResult<CampaignView> {
    let mut inherited = BTreeMap::new();
    let mut stage_of = None;
    if let Some(from) = &spec.fixed_from {
        let parent = match state.store.campaign(from.campaign).await {
            Ok(p) => p,
            Err(_) => {
                return Err(ApiErr::fields(vec![FieldError::new(
                    "fixed_from.campaign",
                    format!("no campaign {}", from.campaign),
                )]));
            }
        };
        let Some((optimum, chosen)) = state.store.optimum(parent.id).await? else {
            return Err(ApiErr::fields(vec![FieldError::new(
                "fixed_from.campaign",
                format!("campaign {} has no optimum yet (POST …/optimum first)", parent.id),
            )]));
        };
        let rank = from.rank.unwrap_or(chosen);
        inherited = parameters_at(&parent, &optimum, rank).ok_or_else(|| {
            ApiErr::fields(vec![FieldError::new("fixed_from.rank", format!("no solution of rank {rank}"))])
        })?;
        stage_of = Some(parent.id);
    }
    let mut new = plan(&spec, &inherited).map_err(ApiErr::fields)?;
    new.stage_of = stage_of;
    new.verifies = verifies;
    let view = state.store.create_campaign(new).await?;
    tracing::info!(campaign = %view.id, runs = view.counts.total, "campaign {:?} created", view.name);
    Ok(view)
}

/// A campaign's fixed parameters with its factors at the stored optimum's solution of `rank`
/// (natural units): what a staged campaign inherits and a verification runs. `None` when there
/// is no such solution.
fn parameters_at(parent: &CampaignView, optimum: &Value, rank: usize) -> Option<BTreeMap<String, f64>> {
    let solution = optimum["solutions"].as_array()?.iter().find(|s| s["rank"] == rank)?;
    let natural = solution["natural"].as_array()?;
    let mut fixed = parent.spec.fixed.clone();
    for (f, v) in parent.spec.factors.iter().zip(natural) {
        fixed.insert(f.name.clone(), v.as_f64()?);
    }
    Some(fixed)
}

/// All campaigns, newest first.
#[utoipa::path(get, path = "/api/v1/campaigns", tag = "campaigns", responses((status = 200, body = [CampaignView])))]
pub async fn list(State(state): State<Shared>, headers: HeaderMap) -> ApiResult<Json<Vec<CampaignView>>> {
    require(&state, &headers, Role::Read).await?;
    Ok(Json(state.store.campaigns().await?))
}

/// One campaign with its run counts.
#[utoipa::path(get, path = "/api/v1/campaigns/{id}", tag = "campaigns", params(("id" = Uuid, Path)),
    responses((status = 200, body = CampaignView), (status = 404, body = ApiError)))]
pub async fn get(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
) -> ApiResult<Json<CampaignView>> {
    require(&state, &headers, Role::Read).await?;
    Ok(Json(state.store.campaign(id).await?))
}

/// A campaign's runs in run order.
#[utoipa::path(get, path = "/api/v1/campaigns/{id}/runs", tag = "campaigns", params(("id" = Uuid, Path)),
    responses((status = 200, body = [RunView]), (status = 404, body = ApiError)))]
pub async fn runs(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
) -> ApiResult<Json<Vec<RunView>>> {
    require(&state, &headers, Role::Read).await?;
    Ok(Json(state.store.runs(id).await?))
}

/// Cancels a running campaign: queued runs at once, running ones at their next heartbeat.
#[utoipa::path(post, path = "/api/v1/campaigns/{id}/cancel", tag = "campaigns", params(("id" = Uuid, Path)),
    responses((status = 200, body = CampaignView), (status = 409, body = ApiError)))]
pub async fn cancel(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
) -> ApiResult<Json<CampaignView>> {
    require(&state, &headers, Role::Submit).await?;
    Ok(Json(state.store.cancel_campaign(id).await?))
}

/// Deletes a campaign with its runs and files.
#[utoipa::path(delete, path = "/api/v1/campaigns/{id}", tag = "campaigns", params(("id" = Uuid, Path)),
    responses((status = 204), (status = 404, body = ApiError)))]
pub async fn remove(State(state): State<Shared>, headers: HeaderMap, Path(id): Path<Uuid>) -> ApiResult<StatusCode> {
    require(&state, &headers, Role::Submit).await?;
    state.store.delete_campaign(id).await?;
    Ok(StatusCode::NO_CONTENT)
}

/// The stored analysis: ANOVA, fit statistics, coefficients, equation, diagnostics (404 until
/// the campaign has finished).
#[utoipa::path(get, path = "/api/v1/campaigns/{id}/analysis", tag = "analysis", params(("id" = Uuid, Path)),
    responses((status = 200, body = Object), (status = 404, body = ApiError)))]
pub async fn analysis(State(state): State<Shared>, headers: HeaderMap, Path(id): Path<Uuid>) -> ApiResult<Json<Value>> {
    require(&state, &headers, Role::Read).await?;
    match state.store.analysis(id).await? {
        Some(a) => Ok(Json(a)),
        None => Err(ApiErr::not_found(format!("the analysis of campaign {id} (its runs are not all done)"))),
    }
}

/// What `POST …/optimum` takes.
#[derive(Debug, Clone, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OptimumRequest {
    /// The measured value to hit (default: the campaign's target).
    #[serde(default)]
    pub target: Option<f64>,
    /// Which solution to choose for staged campaigns and verification (default 1, the best).
    #[serde(default)]
    pub choose: Option<usize>,
}

/// The optimum and the choice made from it.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct OptimumReply {
    /// Ranked solutions, the solution set and warnings (the rsm crate's `Optimum`).
    #[schema(value_type = Object)]
    pub optimum: Value,
    /// The chosen solution's rank.
    pub chosen_rank: usize,
    /// The target hit.
    pub target: f64,
}

/// Finds the settings that hit the target on the fitted surface and stores the choice.
#[utoipa::path(post, path = "/api/v1/campaigns/{id}/optimum", tag = "analysis", params(("id" = Uuid, Path)),
    request_body = OptimumRequest,
    responses((status = 200, body = OptimumReply), (status = 409, body = ApiError), (status = 422, body = ApiError)))]
pub async fn optimum(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
    Body(req): Body<OptimumRequest>,
) -> ApiResult<Json<OptimumReply>> {
    require(&state, &headers, Role::Submit).await?;
    let view = state.store.campaign(id).await?;
    if matches!(view.spec.design, DesignSpec::Verification { .. }) {
        return Err(ApiErr::new(StatusCode::CONFLICT, "a verification has no response surface to optimise"));
    }
    let Some(target) = req.target.or(view.spec.targets.first().map(|t| t.value)) else {
        return Err(ApiErr::fields(vec![FieldError::new("target", "the campaign has no target: give one")]));
    };
    if !target.is_finite() {
        return Err(ApiErr::fields(vec![FieldError::new("target", format!("must be finite, got {target}"))]));
    }
    let runs = state.store.runs(id).await?;
    if view.counts.queued + view.counts.running > 0 {
        return Err(ApiErr::new(StatusCode::CONFLICT, format!("campaign {id} still has runs to make")));
    }
    let optimum = find_optimum(&view, &runs, target).map_err(|e| ApiErr::new(StatusCode::CONFLICT, e))?;
    let chosen_rank = req.choose.unwrap_or(1);
    if !optimum.solutions.iter().any(|s| s.rank == chosen_rank) {
        return Err(ApiErr::fields(vec![FieldError::new(
            "choose",
            format!("no solution of rank {chosen_rank} ({} found)", optimum.solutions.len()),
        )]));
    }
    let value =
        serde_json::to_value(&optimum).map_err(|e| ApiErr::new(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
    state.store.set_optimum(id, &value, chosen_rank).await?;
    Ok(Json(OptimumReply { optimum: value, chosen_rank, target }))
}

/// The stored optimum (404 before `POST …/optimum`).
#[utoipa::path(get, path = "/api/v1/campaigns/{id}/optimum", tag = "analysis", params(("id" = Uuid, Path)),
    responses((status = 200, body = OptimumReply), (status = 404, body = ApiError)))]
pub async fn get_optimum(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
) -> ApiResult<Json<OptimumReply>> {
    require(&state, &headers, Role::Read).await?;
    let view = state.store.campaign(id).await?;
    let Some((optimum, chosen_rank)) = state.store.optimum(id).await? else {
        return Err(ApiErr::not_found(format!("the optimum of campaign {id}")));
    };
    let target = view.spec.targets.first().map(|t| t.value).unwrap_or(f64::NAN);
    Ok(Json(OptimumReply { optimum, chosen_rank, target }))
}

/// What `POST …/verify` takes.
#[derive(Debug, Clone, Default, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct VerifyRequest {
    /// The solution to verify (default: the chosen one).
    #[serde(default)]
    pub rank: Option<usize>,
    /// Replicate seeds (default 3).
    #[serde(default)]
    pub seeds: Option<u32>,
}

/// Queues verification runs at a solution of the optimum.
#[utoipa::path(post, path = "/api/v1/campaigns/{id}/verify", tag = "analysis", params(("id" = Uuid, Path)),
    request_body = VerifyRequest,
    responses((status = 201, body = CampaignView), (status = 409, body = ApiError), (status = 422, body = ApiError)))]
pub async fn verify(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
    Body(req): Body<VerifyRequest>,
) -> ApiResult<(StatusCode, Json<CampaignView>)> {
    require(&state, &headers, Role::Submit).await?;
    let parent = state.store.campaign(id).await?;
    let Some((optimum, chosen)) = state.store.optimum(id).await? else {
        return Err(ApiErr::new(
            StatusCode::CONFLICT,
            format!("campaign {id} has no optimum yet (POST …/optimum first)"),
        ));
    };
    let rank = req.rank.unwrap_or(chosen);
    let fixed = parameters_at(&parent, &optimum, rank)
        .ok_or_else(|| ApiErr::fields(vec![FieldError::new("rank", format!("no solution of rank {rank}"))]))?;
    let seeds = req.seeds.unwrap_or(3);
    let spec = CampaignSpec {
        name: format!("{} — verification of solution {rank}", parent.spec.name),
        trial: parent.spec.trial.clone(),
        preset: parent.spec.preset.clone(),
        fixed,
        fixed_from: None,
        factors: Vec::new(),
        design: DesignSpec::Verification { seeds },
        replicates: 1,
        // Seeds the design did not use, so a verification is not a copy of design runs.
        seed: parent.spec.seed + 100_000 * rank as u64,
        targets: parent.spec.targets.clone(),
    };
    let view = submit(&state, spec, Some((id, rank))).await?;
    Ok((StatusCode::CREATED, Json(view)))
}

/// Measured against predicted for each verification of this campaign.
#[utoipa::path(get, path = "/api/v1/campaigns/{id}/verification", tag = "analysis", params(("id" = Uuid, Path)),
    responses((status = 200, body = [VerificationRow]), (status = 404, body = ApiError)))]
pub async fn verification(
    State(state): State<Shared>,
    headers: HeaderMap,
    Path(id): Path<Uuid>,
) -> ApiResult<Json<Vec<VerificationRow>>> {
    require(&state, &headers, Role::Read).await?;
    let parent = state.store.campaign(id).await?;
    let Some((optimum, _)) = state.store.optimum(id).await? else { return Ok(Json(Vec::new())) };
    let optimum: rsm::optimize::Optimum =
        serde_json::from_value(optimum).map_err(|e| ApiErr::new(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
    let mut rows = Vec::new();
    for (v, rank) in state.store.verifications(id).await? {
        let view = state.store.campaign(v).await?;
        let runs = state.store.runs(v).await?;
        rows.extend(verification_row(&parent, &optimum, rank, &view, &runs));
    }
    Ok(Json(rows))
}
