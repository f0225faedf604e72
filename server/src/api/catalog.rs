//! What a campaign may be made of, for forms: the trials with their responses, the presets, the
//! parameters with their defaults and units, the designs and the planner's limits. From the
//! trials library and the planner, so a form never offers what the server would refuse.

use super::Shared;
use super::auth::require;
use super::error::ApiResult;
use crate::plan::{MAX_CENTER_POINTS, MAX_REPLICATES, MAX_RUNS, MAX_VERIFICATION_SEEDS};
use axum::Json;
use axum::extract::State;
use axum::http::HeaderMap;
use serde::{Deserialize, Serialize};
use trials::{Preset, SoilParams, TrialKind};
use utoipa::ToSchema;
use wire::Role;

/// `GET /api/v1/catalog`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Catalog {
    /// The trials.
    pub trials: Vec<TrialInfo>,
    /// The presets, smallest last.
    pub presets: Vec<PresetInfo>,
    /// Every parameter a campaign may fix or vary.
    pub parameters: Vec<ParameterInfo>,
    /// The designs.
    pub designs: Vec<DesignInfo>,
    /// The planner's limits.
    pub limits: Limits,
}

/// A trial.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct TrialInfo {
    /// `repose`, `slide` or `field`.
    pub name: String,
    /// What its response is, with its unit.
    pub response: String,
    /// The response's unit.
    pub unit: String,
}

/// A preset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PresetInfo {
    /// `paper`, `quick` or `tiny`.
    pub name: String,
    /// What it is for.
    pub description: String,
}

/// A parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ParameterInfo {
    /// Its name (`soil_soil.surface_energy`).
    pub name: String,
    /// For people (`soil–soil surface energy`).
    pub label: String,
    /// Its unit (empty for dimensionless).
    pub unit: String,
    /// The value it has unless fixed or varied (the paper's calibrated set).
    pub default: f64,
}

/// A design.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct DesignInfo {
    /// The `kind` of `DesignSpec`.
    pub kind: String,
    /// For people.
    pub label: String,
    /// Fewest factors.
    pub min_factors: usize,
    /// Most factors.
    pub max_factors: usize,
}

/// The planner's limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Limits {
    /// Most centre points.
    pub max_center_points: usize,
    /// Most replicates per point.
    pub max_replicates: u32,
    /// Most runs in a campaign.
    pub max_runs: usize,
    /// Most seeds of a verification.
    pub max_verification_seeds: u32,
}

/// A parameter's unit, from its name.
pub fn unit(name: &str) -> &'static str {
    match name.rsplit('.').next() {
        Some("surface_energy") => "J/m²",
        Some("density") => "kg/m³",
        Some("shear_modulus") => "Pa",
        _ => "",
    }
}

/// A parameter's name for people: `soil_steel.rolling_friction` → `soil–steel rolling friction`.
pub fn label(name: &str) -> String {
    let (group, field) = name.split_once('.').unwrap_or(("", name));
    let group = group.replace('_', "–");
    format!("{group} {}", field.replace('_', " ")).trim().to_string()
}

/// The catalog.
pub fn catalog() -> Catalog {
    let trials = [TrialKind::Repose, TrialKind::Slide, TrialKind::Field]
        .into_iter()
        .map(|k| TrialInfo {
            name: k.name().into(),
            response: k.response_label().into(),
            unit: if k == TrialKind::Field { "mm" } else { "°" }.into(),
        })
        .collect();
    let presets = [
        (Preset::Quick, "coarse-grained: a repose or slide run takes about a minute on 2 cores"),
        (Preset::Paper, "the paper's 1 mm spheres and masses: hours a run, for a cluster"),
        (Preset::Tiny, "seconds a run: for checking the plumbing, not for physics"),
    ]
    .into_iter()
    .map(|(p, d)| PresetInfo { name: p.name().into(), description: d.into() })
    .collect();
    let parameters = SoilParams::default()
        .to_named()
        .into_iter()
        .map(|(name, default)| ParameterInfo {
            name: name.into(),
            label: label(name),
            unit: unit(name).into(),
            default,
        })
        .collect();
    let design = |kind: &str, label: &str, min_factors, max_factors| DesignInfo {
        kind: kind.into(),
        label: label.into(),
        min_factors,
        max_factors,
    };
    Catalog {
        trials,
        presets,
        parameters,
        designs: vec![
            design("box_behnken", "Box–Behnken", 3, 7),
            design("central_composite", "Central composite", 2, 8),
            design("factorial", "Three-level factorial", 1, 5),
            design("verification", "Verification (replicate seeds of the fixed set)", 0, 0),
        ],
        limits: Limits {
            max_center_points: MAX_CENTER_POINTS,
            max_replicates: MAX_REPLICATES,
            max_runs: MAX_RUNS,
            max_verification_seeds: MAX_VERIFICATION_SEEDS,
        },
    }
}

/// The trials, presets, parameters and designs a campaign may use.
#[utoipa::path(get, path = "/api/v1/catalog", tag = "campaigns", responses((status = 200, body = Catalog)))]
pub async fn get(State(state): State<Shared>, headers: HeaderMap) -> ApiResult<Json<Catalog>> {
    require(&state, &headers, Role::Read).await?;
    Ok(Json(catalog()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_catalog_names_every_parameter_the_trials_know_with_its_unit() {
        let c = catalog();
        assert_eq!(c.parameters.len(), trials::params::NAMES.len());
        let gamma = c.parameters.iter().find(|p| p.name == "soil_soil.surface_energy").unwrap();
        assert_eq!(
            (gamma.label.as_str(), gamma.unit.as_str(), gamma.default),
            ("soil–soil surface energy", "J/m²", 0.2)
        );
        assert_eq!(label("soil.shear_modulus"), "soil shear modulus");
        assert!(c.trials.iter().any(|t| t.name == "repose" && t.unit == "°"));
        assert!(c.designs.iter().any(|d| d.kind == "box_behnken" && d.min_factors == 3));
    }
}
