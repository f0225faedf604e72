//! Campaigns, runs and workers as the API shows them.

use crate::campaign::CampaignSpec;
use crate::job::Progress;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use utoipa::ToSchema;
use uuid::Uuid;

/// Where a run is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum RunState {
    /// Waiting for a worker (also after a lost lease or a retryable failure).
    Queued,
    /// Leased to a worker.
    Running,
    /// Finished with a result.
    Done,
    /// Failed for good: the error is kept.
    Failed,
    /// Its campaign was cancelled before it finished.
    Cancelled,
}

impl RunState {
    /// The name stored and shown.
    pub fn as_str(self) -> &'static str {
        match self {
            RunState::Queued => "queued",
            RunState::Running => "running",
            RunState::Done => "done",
            RunState::Failed => "failed",
            RunState::Cancelled => "cancelled",
        }
    }

    /// Parses a stored name.
    pub fn parse(s: &str) -> Option<RunState> {
        [RunState::Queued, RunState::Running, RunState::Done, RunState::Failed, RunState::Cancelled]
            .into_iter()
            .find(|r| r.as_str() == s)
    }
}

/// Where a campaign is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum CampaignState {
    /// Runs are queued or running.
    Running,
    /// Every run finished; the analysis is stored (or could not be made: see its error).
    Done,
    /// Some runs failed for good; the others finished.
    Failed,
    /// Cancelled.
    Cancelled,
}

impl CampaignState {
    /// The name stored and shown.
    pub fn as_str(self) -> &'static str {
        match self {
            CampaignState::Running => "running",
            CampaignState::Done => "done",
            CampaignState::Failed => "failed",
            CampaignState::Cancelled => "cancelled",
        }
    }

    /// Parses a stored name.
    pub fn parse(s: &str) -> Option<CampaignState> {
        [CampaignState::Running, CampaignState::Done, CampaignState::Failed, CampaignState::Cancelled]
            .into_iter()
            .find(|r| r.as_str() == s)
    }
}

/// Runs by state.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
pub struct RunCounts {
    /// Waiting.
    pub queued: u32,
    /// Leased.
    pub running: u32,
    /// Finished.
    pub done: u32,
    /// Failed for good.
    pub failed: u32,
    /// Cancelled.
    pub cancelled: u32,
    /// All runs.
    pub total: u32,
}

/// A campaign with its run counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct CampaignView {
    /// Its id (UUID v7).
    pub id: Uuid,
    /// Its name.
    pub name: String,
    /// State.
    pub state: CampaignState,
    /// The spec it was created from, with `fixed` completed from `fixed_from`.
    pub spec: CampaignSpec,
    /// Runs by state.
    pub counts: RunCounts,
    /// The campaign its fixed parameters came from, if staged.
    #[serde(default)]
    pub stage_of: Option<Uuid>,
    /// The campaign whose optimum this one verifies, if a verification.
    #[serde(default)]
    pub verifies: Option<Uuid>,
    /// Unix time of creation, s.
    pub created_at: f64,
    /// Unix time the last run finished, s.
    #[serde(default)]
    pub finished_at: Option<f64>,
    /// Estimated seconds to completion at the mean run time so far and the number of workers
    /// running it, when something is left and something has finished.
    #[serde(default)]
    pub eta_s: Option<f64>,
    /// Whether `GET .../analysis` has a fit.
    pub analysed: bool,
    /// The rank of the solution chosen when an optimum was found (`GET …/optimum` has it).
    #[serde(default)]
    pub chosen_rank: Option<usize>,
}

/// One run point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RunView {
    /// Its id (UUID v7).
    pub id: Uuid,
    /// Its campaign.
    pub campaign_id: Uuid,
    /// Position in run order, from 1.
    pub run_order: u32,
    /// Position in the design's standard order, from 1.
    pub std_order: u32,
    /// `edge`, `center`, `factorial`, `axial`, `point` or `replicate`.
    pub point_type: String,
    /// The factors' natural values.
    pub factors: BTreeMap<String, f64>,
    /// Seed of the particle factory.
    pub seed: u64,
    /// State.
    pub state: RunState,
    /// Leases taken so far (the fencing number of the current one).
    pub attempt: u32,
    /// Name of the worker that holds or held it.
    #[serde(default)]
    pub worker: Option<String>,
    /// Unix time the current or last attempt started, s.
    #[serde(default)]
    pub started_at: Option<f64>,
    /// Unix time it finished, s.
    #[serde(default)]
    pub finished_at: Option<f64>,
    /// Latest progress.
    #[serde(default)]
    pub progress: Option<Progress>,
    /// The measured response (degrees, or mm for the field trial).
    #[serde(default)]
    pub response: Option<f64>,
    /// Why it failed, or why the trial could not measure.
    #[serde(default)]
    pub error: Option<String>,
    /// Wall time of the DEM run, s.
    #[serde(default)]
    pub wall_time_s: Option<f64>,
    /// Files uploaded by the worker.
    #[serde(default)]
    pub files: Vec<String>,
}

/// A worker as the server has seen it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct WorkerView {
    /// Its id (chosen by the worker, UUID).
    pub id: Uuid,
    /// Its name.
    pub name: String,
    /// Unix time it was first seen, s.
    #[serde(default)]
    pub first_seen: f64,
    /// Unix time of its last claim or heartbeat, s.
    pub last_seen: f64,
    /// The run it holds.
    #[serde(default)]
    pub current_run: Option<Uuid>,
    /// The run it holds, with its campaign and progress, for people.
    #[serde(default)]
    pub current_job: Option<CurrentJob>,
    /// Runs it finished.
    pub runs_done: u32,
    /// Mean wall time of those runs, s.
    #[serde(default)]
    pub mean_run_s: Option<f64>,
}

/// The run a worker holds, as the workers page shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct CurrentJob {
    /// The run.
    pub run: Uuid,
    /// Its position in its campaign's run order, from 1.
    pub run_order: u32,
    /// Its campaign.
    pub campaign: Uuid,
    /// The campaign's name.
    pub campaign_name: String,
    /// Unix time the attempt started, s.
    #[serde(default)]
    pub started_at: Option<f64>,
    /// Fraction of the trial's time cap simulated at the last heartbeat.
    #[serde(default)]
    pub fraction: Option<f64>,
}
