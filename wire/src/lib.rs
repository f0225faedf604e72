//! The wire format of demcal's REST API (`/api/v1`): what clients send and what the server
//! answers. One crate so the server, the worker and the CLI cannot drift apart; the server's
//! OpenAPI document is generated from these types.

pub mod campaign;
pub mod error;
pub mod event;
pub mod job;
pub mod role;
pub mod run;

pub use campaign::{CampaignSpec, DesignSpec, FactorSpec, FixedFrom, Target};
pub use error::{ApiError, FieldError};
pub use event::Event;
pub use job::{Claim, Completion, Failure, HeartbeatReply, Job, Progress, ProgressSample, Release};
pub use role::{Role, Whoami};
pub use run::{CampaignState, CampaignView, CurrentJob, RunCounts, RunState, RunView, WorkerView};

/// The API's path prefix.
pub const API: &str = "/api/v1";
