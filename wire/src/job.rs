//! What workers and the server say to each other about a job.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use utoipa::ToSchema;
use uuid::Uuid;

/// `POST /api/v1/jobs/claim`: a worker asks for work.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Claim {
    /// The worker's id, chosen by it once per process.
    pub worker_id: Uuid,
    /// Its name for people (host name, Slurm array index).
    pub worker_name: String,
}

/// A leased job: the run to make and the lease's terms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Job {
    /// The run.
    pub run_id: Uuid,
    /// Its campaign.
    pub campaign_id: Uuid,
    /// The fencing number: every later write for this job carries it, and is refused (409) once
    /// the lease has passed to another attempt.
    pub attempt: u32,
    /// `repose`, `slide` or `field`.
    pub trial: String,
    /// `paper`, `quick` or `tiny`.
    pub preset: String,
    /// Every parameter set for this run, by name (the rest keep the paper's calibrated set).
    pub parameters: BTreeMap<String, f64>,
    /// Seed of the particle factory.
    pub seed: u64,
    /// The lease runs out this many seconds after the claim or the last heartbeat.
    pub lease_s: f64,
    /// Heartbeat at least this often, s.
    pub heartbeat_s: f64,
}

/// Progress of a running job (`POST /api/v1/jobs/{run}/heartbeat`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Progress {
    /// The fencing number of the lease.
    #[serde(default)]
    pub attempt: u32,
    /// Fraction of the trial's time cap simulated, 0–1.
    pub fraction: f64,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Kinetic energy, J.
    pub kinetic_energy_j: f64,
    /// The current angle estimate, degrees.
    #[serde(default)]
    pub angle_deg: Option<f64>,
    /// Wall time since the run began, s.
    pub elapsed_s: f64,
    /// The trial's progress reports since the previous heartbeat, oldest first (the fields above
    /// are the latest): the server keeps them as the run's time series for its charts. Empty from
    /// a worker that sends only the latest.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub samples: Vec<ProgressSample>,
}

/// One progress report of a running trial: a point of its time series.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ProgressSample {
    /// Fraction of the trial's time cap simulated, 0–1.
    pub fraction: f64,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Kinetic energy, J.
    pub kinetic_energy_j: f64,
    /// The angle estimate, degrees, once the trial has one.
    #[serde(default)]
    pub angle_deg: Option<f64>,
    /// Wall time since the run began, s.
    pub elapsed_s: f64,
}

impl Progress {
    /// The latest report as a point of the time series.
    pub fn sample(&self) -> ProgressSample {
        ProgressSample {
            fraction: self.fraction,
            sim_time_s: self.sim_time_s,
            kinetic_energy_j: self.kinetic_energy_j,
            angle_deg: self.angle_deg,
            elapsed_s: self.elapsed_s,
        }
    }
}

/// The answer to a heartbeat.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct HeartbeatReply {
    /// False when the campaign was cancelled: stop the run and drop it.
    pub proceed: bool,
    /// The lease now runs out this many seconds from now.
    pub lease_s: f64,
}

/// `POST /api/v1/jobs/{run}/complete`: the result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Completion {
    /// The fencing number of the lease.
    pub attempt: u32,
    /// The trial's report as the trials library writes it (`result.json`).
    #[schema(value_type = Object)]
    pub report: serde_json::Value,
}

/// `POST /api/v1/jobs/{run}/fail`: the run could not be made.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Failure {
    /// The fencing number of the lease.
    pub attempt: u32,
    /// What went wrong.
    pub error: String,
    /// Whether another attempt may succeed (a crash, a full disk) or not (a bad parameter).
    pub retryable: bool,
}

/// `POST /api/v1/jobs/{run}/release`: give the job back unfinished (a worker shutting down).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Release {
    /// The fencing number of the lease.
    pub attempt: u32,
}
