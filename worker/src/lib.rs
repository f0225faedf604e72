//! The demcal worker.
//!
//! Claims runs from the server over HTTP, runs each trial on its own rayon pool, heartbeats with
//! progress, uploads the pictures, the final state and the result, and completes the run. It
//! never touches the database: the server is the only writer, and every write after the claim
//! carries the lease's attempt number, so a worker that lost its lease cannot overwrite the
//! attempt that took over.
//!
//! ```no_run
//! # async fn example() -> anyhow::Result<()> {
//! let mut config = worker::WorkerConfig::new("http://127.0.0.1:8080", "token");
//! config.exit_when_idle = Some(std::time::Duration::from_secs(60));
//! let summary = worker::run(config, async { let _ = tokio::signal::ctrl_c().await; }).await?;
//! println!("{summary}");
//! # Ok(()) }
//! ```
//!
//! The parts, in the order a job meets them: `client` (HTTP with retries, `backoff`,
//! `status`), `spec` (the job as a trial), `job` (running it), `heartbeat` (keeping the
//! lease), `files` (what is uploaded).

mod backoff;
mod client;
mod config;
mod files;
mod heartbeat;
mod jitter;
mod job;
mod spec;
mod status;
mod stop;

pub use config::{WorkerConfig, default_name, default_work_dir};

use anyhow::Context;
use client::{CallError, Client, Retry};
use job::{End, Worker};
use std::future::Future;
use std::sync::Arc;
use tokio::time::Instant;
use tracing::Instrument;
use wire::Claim;

/// What a worker did, by how its jobs ended.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WorkerSummary {
    /// Jobs whose result was stored.
    pub completed: u32,
    /// Jobs whose failure was stored (the trial failed, or the job could not be read).
    pub failed: u32,
    /// Jobs given up without storing anything: the campaign was cancelled, the lease was lost,
    /// or the server stayed unreachable or refused the result.
    pub dropped: u32,
    /// Jobs given back unfinished on shutdown.
    pub released: u32,
}

impl WorkerSummary {
    fn count(&mut self, end: End) {
        match end {
            End::Completed => self.completed += 1,
            End::Failed => self.failed += 1,
            End::Dropped => self.dropped += 1,
            End::Released => self.released += 1,
        }
    }
}

impl std::fmt::Display for WorkerSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} completed, {} failed, {} dropped, {} released",
            self.completed, self.failed, self.dropped, self.released
        )
    }
}

/// Runs a worker until `shutdown` resolves, or until it has been idle for
/// `config.exit_when_idle`.
///
/// On shutdown it stops claiming; a running trial gets `config.grace` to finish and be completed,
/// after which it is cancelled and given back. It returns an error only when it cannot work at
/// all: bad settings, a work folder it cannot create, or a claim the server refuses (a bad token).
pub async fn run(config: WorkerConfig, shutdown: impl Future<Output = ()> + Send) -> anyhow::Result<WorkerSummary> {
    config.validate()?;
    let (raise, stop) = stop::channel();
    // The loop is never dropped half-way: on shutdown it is told, and finishes its job.
    let mut work = std::pin::pin!(work(&config, stop));
    tokio::select! {
        r = &mut work => return r,
        () = shutdown => {
            tracing::info!("stop requested");
            raise.raise();
        }
    }
    work.await
}

/// The claim loop.
async fn work(config: &WorkerConfig, stop: stop::Stop) -> anyhow::Result<WorkerSummary> {
    let client = Client::new(&config.server, &config.token)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.threads)
        .thread_name(|i| format!("demcal-trial-{i}"))
        .build()
        .context("cannot start the trial threads")?;
    let created_dir = !config.work_dir.exists();
    std::fs::create_dir_all(&config.work_dir)
        .with_context(|| format!("cannot create the work folder {}", config.work_dir.display()))?;
    let worker = Worker { client: &client, config, pool: Arc::new(pool) };
    tracing::info!(
        id = %config.worker_id,
        name = %config.name,
        server = %config.server,
        threads = config.threads,
        work_dir = %config.work_dir.display(),
        "worker started"
    );
    let result = claim_loop(&worker, stop).await;
    if created_dir {
        // Only when empty, so nothing a user left there (or a job's folder that could not be
        // removed) is lost.
        let _ = std::fs::remove_dir(&config.work_dir);
    }
    let summary = result?;
    tracing::info!(%summary, "worker stopped");
    Ok(summary)
}

async fn claim_loop(w: &Worker<'_>, mut stop: stop::Stop) -> anyhow::Result<WorkerSummary> {
    let config = w.config;
    let claim = Claim { worker_id: config.worker_id, worker_name: config.name.clone() };
    let mut summary = WorkerSummary::default();
    let mut rng = jitter::Rng::from_os();
    let mut idle_since = Instant::now();
    while !stop.is_requested() {
        let idle_until = config.exit_when_idle.map(|d| idle_since + d);
        let retry = Retry { until: idle_until, stop: Some(stop.clone()) };
        match w.client.claim(&claim, retry).await {
            Ok(Some(job)) => {
                let span = tracing::info_span!("job", run = %job.run_id, attempt = job.attempt);
                let end = job::run(w, job, stop.clone()).instrument(span).await;
                summary.count(end);
                idle_since = Instant::now();
            }
            Ok(None) => {
                let now = Instant::now();
                if idle_until.is_some_and(|until| now >= until) {
                    tracing::info!(idle_s = (now - idle_since).as_secs_f64(), "idle; exiting");
                    break;
                }
                let mut wait = rng.spread(config.poll, jitter::POLL_SPREAD);
                if let Some(until) = idle_until {
                    // Claim once more right at the idle limit rather than up to a poll after it.
                    wait = wait.min(until - now);
                }
                tokio::select! {
                    () = tokio::time::sleep(wait) => {}
                    () = stop.requested() => break,
                }
            }
            Err(CallError::Stopped) => break,
            Err(CallError::GaveUp(e)) => {
                // Only with an idle limit: claims are otherwise retried for ever.
                tracing::warn!(error = %e, "no server to claim from within the idle limit; exiting");
                break;
            }
            Err(e) => anyhow::bail!("the server refused the claim: {e}"),
        }
    }
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_is_a_send_future_so_a_caller_can_spawn_local_workers() {
        fn assert_send<T: Send>(_: &T) {}
        let fut = run(WorkerConfig::new("http://127.0.0.1:1", "t"), async {});
        assert_send(&fut);
    }

    #[test]
    fn summary_counts_each_end_and_prints_all_four() {
        let mut s = WorkerSummary::default();
        for end in [End::Completed, End::Completed, End::Failed, End::Dropped, End::Released] {
            s.count(end);
        }
        assert_eq!(s, WorkerSummary { completed: 2, failed: 1, dropped: 1, released: 1 });
        assert_eq!(s.to_string(), "2 completed, 1 failed, 1 dropped, 1 released");
    }
}
