//! The statistics of finished campaigns: the response-surface fit of a design (the rsm crate,
//! as Design-Expert prints it), the optimum that hits the measured target, and the comparison of
//! verification runs with the model's prediction interval.

use rsm::optimize::{OptimizeOptions, Optimum, Predictor, ResponseGoal, optimize};
use rsm::{AnalysisOptions, Factor, Fit, FitData, analyze};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};
use utoipa::ToSchema;
use wire::{CampaignView, DesignSpec, RunState, RunView};

/// The response column's name in fits and solutions.
pub const RESPONSE: &str = "response";

fn factors(view: &CampaignView) -> Result<Vec<Factor>, String> {
    view.spec.factors.iter().map(|f| Factor::new(f.name.clone(), f.low, f.high).map_err(|e| e.to_string())).collect()
}

/// The finished runs with a response, as a fit takes them, and the run orders left out.
fn data(view: &CampaignView, runs: &[RunView]) -> Result<(FitData, Vec<u32>), String> {
    let factors = factors(view)?;
    let mut natural = Vec::new();
    let mut y = Vec::new();
    let mut excluded = Vec::new();
    for r in runs {
        match (r.state, r.response) {
            (RunState::Done, Some(v)) => {
                natural.push(factors.iter().map(|f| r.factors[&f.name]).collect::<Vec<f64>>());
                y.push(v);
            }
            _ => excluded.push(r.run_order),
        }
    }
    let data = FitData::new(RESPONSE, factors, &natural, y).map_err(|e| e.to_string())?;
    Ok((data, excluded))
}

/// Summary of replicate runs (a verification).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Replicates {
    /// Runs with a response.
    pub n: usize,
    /// Their mean.
    pub mean: Option<f64>,
    /// Their sample standard deviation.
    pub sd: Option<f64>,
    /// The responses in run order.
    pub responses: Vec<f64>,
    /// Run orders without a response.
    pub excluded: Vec<u32>,
}

/// Mean and spread of replicate runs.
pub fn replicates(runs: &[RunView]) -> Replicates {
    let responses: Vec<f64> = runs.iter().filter(|r| r.state == RunState::Done).filter_map(|r| r.response).collect();
    let excluded =
        runs.iter().filter(|r| r.state != RunState::Done || r.response.is_none()).map(|r| r.run_order).collect();
    let n = responses.len();
    let mean = (n > 0).then(|| responses.iter().sum::<f64>() / n as f64);
    let sd = mean
        .filter(|_| n > 1)
        .map(|m| (responses.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
    Replicates { n, mean, sd, responses, excluded }
}

/// The analysis stored when a campaign finishes: `{"kind": "fit", "analysis": …, "excluded": […]}`,
/// `{"kind": "replicates", …}` for a verification, or `{"kind": …, "error": "…"}` when the runs
/// cannot support a fit (too many failed).
pub fn analyse(view: &CampaignView, runs: &[RunView]) -> Value {
    if matches!(view.spec.design, DesignSpec::Verification { .. }) {
        return json!({"kind": "replicates", "replicates": replicates(runs)});
    }
    match data(view, runs).and_then(|(d, excluded)| {
        analyze(&d, &AnalysisOptions::default()).map(|(_, a)| (a, excluded)).map_err(|e| e.to_string())
    }) {
        Ok((a, excluded)) => json!({"kind": "fit", "analysis": a, "excluded": excluded}),
        Err(e) => json!({"kind": "fit", "error": e}),
    }
}

/// The fitted full quadratic of a campaign's finished runs.
pub fn refit(view: &CampaignView, runs: &[RunView]) -> Result<Fit, String> {
    let (d, _) = data(view, runs)?;
    rsm::fit(&d, &AnalysisOptions::default().model).map_err(|e| e.to_string())
}

/// Ranked settings that hit `target` on the fitted surface, with the solution set. The
/// acceptable limits are the observed range of the response widened to include the target, as
/// Design-Expert's defaults; a solution within 1 % of the target counts as on it.
pub fn find_optimum(view: &CampaignView, runs: &[RunView], target: f64) -> Result<Optimum, String> {
    let fit = refit(view, runs)?;
    let (lo, hi) = fit.data.y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    let goal =
        ResponseGoal::target(RESPONSE, target, lo.min(target), hi.max(target)).with_tolerance(0.01 * target.abs());
    let factors = factors(view)?;
    let pairs: Vec<(&dyn Predictor, ResponseGoal)> = vec![(&fit, goal)];
    optimize(&pairs, &factors, &OptimizeOptions::default()).map_err(|e| e.to_string())
}

/// One verification against its prediction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct VerificationRow {
    /// The verification campaign.
    pub campaign: uuid::Uuid,
    /// The solution it verifies, by rank.
    pub rank: usize,
    /// The solution's factor values, natural units.
    pub factors: std::collections::BTreeMap<String, f64>,
    /// The model's prediction there.
    pub predicted: f64,
    /// The prediction interval of one new run (95 %).
    pub pi_low: f64,
    /// See `pi_low`.
    pub pi_high: f64,
    /// The runs' mean and spread.
    pub simulated: Replicates,
    /// The measured target.
    pub measured: Option<f64>,
    /// |simulated mean − measured| / measured, %.
    pub relative_error_pct: Option<f64>,
    /// Whether every verification run lies inside the prediction interval.
    pub inside_pi: Option<bool>,
    /// Whether the verification has finished.
    pub finished: bool,
}

/// Compares a verification campaign's runs with the solution it verifies.
pub fn verification_row(
    parent: &CampaignView,
    optimum: &Optimum,
    rank: usize,
    verification: &CampaignView,
    runs: &[RunView],
) -> Option<VerificationRow> {
    let s = optimum.solutions.iter().find(|s| s.rank == rank)?;
    let r = s.responses.first()?;
    let simulated = replicates(runs);
    let measured = parent.spec.targets.first().map(|t| t.value);
    let relative_error_pct = match (simulated.mean, measured) {
        (Some(m), Some(t)) if t != 0.0 => Some(100.0 * (m - t).abs() / t.abs()),
        _ => None,
    };
    let inside_pi = (simulated.n > 0)
        .then(|| simulated.responses.iter().all(|v| (r.intervals.pi_low..=r.intervals.pi_high).contains(v)));
    Some(VerificationRow {
        campaign: verification.id,
        rank,
        factors: parent.spec.factors.iter().zip(&s.natural).map(|(f, v)| (f.name.clone(), *v)).collect(),
        predicted: r.predicted,
        pi_low: r.intervals.pi_low,
        pi_high: r.intervals.pi_high,
        simulated,
        measured,
        relative_error_pct,
        inside_pi,
        finished: verification.counts.queued + verification.counts.running == 0,
    })
}
