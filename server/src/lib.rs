//! The demcal server: campaigns over a versioned REST API, run points stored in SQLite as a job
//! queue with leases, workers that pull jobs over HTTP, and the analysis of finished campaigns.

pub mod analysis;
pub mod api;
pub mod dashboard;
pub mod finish;
pub mod picture;
pub mod plan;
pub mod serve;
pub mod store;

pub use serve::{Bound, ServerConfig, bind};
pub use store::{QueuePolicy, Store};
