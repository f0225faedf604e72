//! Running the server: open the database, catch up on analyses, reclaim expired leases in the
//! background, serve until shutdown, then finish the requests in flight.

use crate::api::{AppState, Shared, router};
use crate::store::{QueuePolicy, Store};
use std::future::Future;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

/// How to run.
#[derive(Debug, Clone)]
pub struct ServerConfig {
    /// The SQLite file (created with its folder when missing).
    pub db: PathBuf,
    /// Address to listen on (port 0 picks a free one).
    pub listen: SocketAddr,
    /// The queue's terms.
    pub policy: QueuePolicy,
    /// Reads need no token (a server on a trusted machine).
    pub open_read: bool,
}

/// A bound server, not yet serving: its address is known (port 0 resolved).
#[derive(Debug)]
pub struct Bound {
    listener: tokio::net::TcpListener,
    state: Shared,
    /// Where it listens.
    pub addr: SocketAddr,
}

/// Opens the database and binds the address.
pub async fn bind(config: &ServerConfig) -> error::Result<Bound> {
    let store = Store::open(&config.db).await?;
    let listener = tokio::net::TcpListener::bind(config.listen).await?;
    let addr = listener.local_addr()?;
    let state = Arc::new(AppState {
        store,
        policy: config.policy,
        open_read: config.open_read,
        claims: Default::default(),
        empty_claims: Default::default(),
        stopping: tokio::sync::watch::Sender::new(false),
    });
    Ok(Bound { listener, state, addr })
}

impl Bound {
    /// The shared state (for in-process callers such as `demcal calibrate`).
    pub fn state(&self) -> Shared {
        self.state.clone()
    }

    /// Serves until `shutdown` resolves, then lets the requests in flight finish.
    pub async fn serve(self, shutdown: impl Future<Output = ()> + Send + 'static) -> error::Result<()> {
        crate::finish::catch_up(&self.state).await;
        let reaper = {
            let state = self.state.clone();
            tokio::spawn(async move {
                let period = Duration::from_secs_f64((state.policy.lease_s / 4.0).clamp(0.05, 15.0));
                loop {
                    tokio::time::sleep(period).await;
                    match state.store.reclaim_expired(&state.policy).await {
                        Ok(0) => {}
                        Ok(n) => tracing::warn!("reclaimed {n} expired lease(s)"),
                        Err(e) => tracing::error!("reclaiming leases: {e}"),
                    }
                    // A reclaim may have failed a campaign's last run for good.
                    crate::finish::catch_up(&state).await;
                }
            })
        };
        tracing::info!("demcal server listening on http://{}", self.addr);
        let stopping = self.state.stopping.clone();
        let shutdown = async move {
            shutdown.await;
            let _ = stopping.send(true);
        };
        let result = axum::serve(self.listener, router(self.state.clone())).with_graceful_shutdown(shutdown).await;
        reaper.abort();
        self.state.store.pool().close().await;
        Ok(result?)
    }
}

/// Errors of binding and serving.
pub mod error {
    /// A server error.
    #[derive(Debug, thiserror::Error)]
    pub enum Error {
        /// The database.
        #[error(transparent)]
        Store(#[from] crate::store::StoreError),
        /// The socket.
        #[error("network: {0}")]
        Io(#[from] std::io::Error),
    }
    /// Result.
    pub type Result<T> = std::result::Result<T, Error>;
}
