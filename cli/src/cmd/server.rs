//! `demcal server`: the HTTP server with its SQLite job queue.

use anyhow::{Context, Result};
use clap::Args;
use server::{QueuePolicy, ServerConfig};
use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;

/// Where the server keeps its database unless told otherwise.
pub const DEFAULT_DB: &str = "demcal-data/demcal.sqlite";

/// Arguments of `demcal server`.
#[derive(Debug, Args)]
pub struct ServerArgs {
    /// The SQLite database file (created with its folder when missing).
    #[arg(long, default_value = DEFAULT_DB)]
    pub db: PathBuf,
    /// Address to listen on; port 0 picks a free port (the address is printed on stdout).
    #[arg(long, default_value = "127.0.0.1:8080")]
    pub listen: SocketAddr,
    /// Let reads (dashboard, GET, events) through without a token: for a server on a trusted
    /// machine only.
    #[arg(long)]
    pub open_read: bool,
    /// Seconds a lease lasts after a claim or heartbeat.
    #[arg(long, value_name = "S", default_value_t = QueuePolicy::default().lease_s)]
    pub lease: f64,
    /// Seconds between a worker's heartbeats.
    #[arg(long, value_name = "S", default_value_t = QueuePolicy::default().heartbeat_s)]
    pub heartbeat: f64,
    /// Failed attempts (errors or lost leases) after which a run fails for good.
    #[arg(long, value_name = "N", default_value_t = QueuePolicy::default().max_attempts)]
    pub max_attempts: u32,
}

/// The queue's terms from the flags, checked.
fn policy(args: &ServerArgs) -> Result<QueuePolicy> {
    anyhow::ensure!(args.lease.is_finite() && args.lease > 0.0, "--lease: expected seconds > 0, got {}", args.lease);
    anyhow::ensure!(
        args.heartbeat.is_finite() && args.heartbeat > 0.0 && args.heartbeat < args.lease,
        "--heartbeat: expected seconds > 0 and below --lease ({}), got {}",
        args.lease,
        args.heartbeat
    );
    anyhow::ensure!(args.max_attempts >= 1, "--max-attempts: expected at least 1");
    Ok(QueuePolicy {
        lease_s: args.lease,
        heartbeat_s: args.heartbeat,
        max_attempts: args.max_attempts,
        ..QueuePolicy::default()
    })
}

/// Resolves on SIGTERM or SIGINT.
pub async fn shutdown_signal() {
    let ctrl_c = tokio::signal::ctrl_c();
    #[cfg(unix)]
    {
        let mut term =
            tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).expect("SIGTERM handler");
        tokio::select! {
            _ = ctrl_c => {}
            _ = term.recv() => {}
        }
    }
    #[cfg(not(unix))]
    let _ = ctrl_c.await;
}

/// Runs `demcal server`.
pub fn run(args: ServerArgs) -> Result<()> {
    super::logging();
    let policy = policy(&args)?;
    let config = ServerConfig { db: args.db.clone(), listen: args.listen, policy, open_read: args.open_read };
    let rt = tokio::runtime::Runtime::new().context("start the async runtime")?;
    rt.block_on(async {
        let bound = server::bind(&config)
            .await
            .with_context(|| format!("open {} and listen on {}", config.db.display(), config.listen))?;
        let mut out = std::io::stdout();
        writeln!(out, "listening on http://{}", bound.addr)?;
        out.flush()?;
        bound.serve(shutdown_signal()).await?;
        tracing::info!("server stopped");
        Ok(())
    })
}
