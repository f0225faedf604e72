//! The REST API, `/api/v1`: thin handlers over the storage layer.

mod auth;
mod body;
mod campaigns;
mod catalog;
mod error;
mod events;
mod jobs;
mod ops;
mod runs;

pub use auth::COOKIE;
pub use catalog::{Catalog, catalog};
pub use error::ApiErr;
pub use ops::ApiDoc;

use crate::store::{QueuePolicy, Store};
use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::routing::{get, post, put};
use std::sync::Arc;
use std::sync::atomic::AtomicU64;

/// Largest JSON body accepted, bytes: a campaign of thousands of explicit points fits.
pub const MAX_JSON_BYTES: usize = 1 << 20;
/// Largest uploaded file, bytes (a compressed final snapshot of a quick-preset run is well
/// under a megabyte; a paper-scale one may reach tens).
pub const MAX_FILE_BYTES: usize = 64 << 20;

/// What every handler sees.
#[derive(Debug)]
pub struct AppState {
    /// The database.
    pub store: Store,
    /// The queue's terms.
    pub policy: QueuePolicy,
    /// Reads (dashboard, GETs, events) need no token: for a server on a trusted machine.
    pub open_read: bool,
    /// Claims answered with a job since start.
    pub claims: AtomicU64,
    /// Claims answered empty since start.
    pub empty_claims: AtomicU64,
    /// Raised when the server begins to shut down: event streams end then, so an open dashboard
    /// does not hold the graceful shutdown forever.
    pub stopping: tokio::sync::watch::Sender<bool>,
}

/// Shared state.
pub type Shared = Arc<AppState>;

/// The router of the whole API.
pub fn router(state: Shared) -> Router {
    let api = Router::new()
        .route("/campaigns", post(campaigns::create).get(campaigns::list))
        .route("/campaigns/{id}", get(campaigns::get).delete(campaigns::remove))
        .route("/campaigns/{id}/runs", get(campaigns::runs))
        .route("/campaigns/{id}/cancel", post(campaigns::cancel))
        .route("/campaigns/{id}/analysis", get(campaigns::analysis))
        .route("/campaigns/{id}/optimum", post(campaigns::optimum).get(campaigns::get_optimum))
        .route("/campaigns/{id}/verify", post(campaigns::verify))
        .route("/campaigns/{id}/verification", get(campaigns::verification))
        .route("/campaigns/{id}/events", get(events::campaign_events))
        .route("/runs/{id}", get(runs::get))
        .route("/runs/{id}/retry", post(runs::retry))
        .route("/runs/{id}/files/{name}", get(runs::file))
        .route("/runs/{id}/progress", get(runs::progress))
        .route("/runs/{id}/picture.svg", get(runs::picture))
        .route("/jobs/claim", post(jobs::claim))
        .route("/jobs/{id}/heartbeat", post(jobs::heartbeat))
        .route("/jobs/{id}/complete", post(jobs::complete))
        .route("/jobs/{id}/fail", post(jobs::fail))
        .route("/jobs/{id}/release", post(jobs::release))
        .route("/jobs/{id}/files/{name}", put(jobs::put_file).layer(DefaultBodyLimit::max(MAX_FILE_BYTES)))
        .route("/workers", get(ops::workers))
        .route("/whoami", get(ops::whoami))
        .route("/catalog", get(catalog::get))
        .route("/tokens", post(ops::create_token))
        .route("/events", get(events::all_events))
        .route("/openapi.json", get(ops::openapi))
        .fallback(ops::not_found)
        .layer(axum::middleware::from_fn_with_state(state.clone(), auth::authenticate));
    Router::new()
        .nest(wire::API, api)
        .merge(crate::dashboard::routes())
        .route("/healthz", get(ops::healthz))
        .route("/metrics", get(ops::metrics))
        .layer(DefaultBodyLimit::max(MAX_JSON_BYTES))
        .with_state(state)
}

#[cfg(test)]
mod tests;
