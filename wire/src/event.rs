//! What the server streams as Server-Sent Events.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;
use uuid::Uuid;

/// One event. The SSE `id` is `id`, the SSE `event` is `kind`, the data is this object as JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Event {
    /// Increasing event number (a client that reconnects with `Last-Event-ID` gets what it missed).
    pub id: i64,
    /// Unix time, s.
    pub at: f64,
    /// `run` (a run's state changed), `progress` (a heartbeat), `campaign` (a campaign's state
    /// changed) or `analysis` (a campaign's analysis was stored).
    pub kind: String,
    /// The campaign.
    pub campaign_id: Uuid,
    /// The run, for run and progress events.
    #[serde(default)]
    pub run_id: Option<Uuid>,
    /// The run or campaign as it now is, or the progress.
    pub data: serde_json::Value,
}
