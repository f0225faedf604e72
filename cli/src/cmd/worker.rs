//! `demcal worker`: the worker daemon. Claims runs from a `demcal serve` server, runs them on
//! this machine's cores and uploads the results, until stopped (SIGTERM, SIGINT) or idle.

use anyhow::{Context, Result};
use clap::Args;
use std::path::PathBuf;
use std::time::Duration;
use worker::WorkerConfig;

/// Arguments of `demcal worker`.
#[derive(Debug, Args)]
pub struct WorkerArgs {
    /// The server's URL, `http://host:port`.
    #[arg(long)]
    pub server: String,
    /// A bearer token with the `worker` role.
    #[arg(long, env = "DEMCAL_TOKEN", hide_env_values = true)]
    pub token: String,
    /// Threads for the trials (default: one per core). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// The worker's name on the dashboard (default: host name and process id).
    #[arg(long)]
    pub name: Option<String>,
    /// Folder for the trials' outputs (default: a private folder under the system's temporary
    /// folder); each run's files are deleted once uploaded.
    #[arg(long)]
    pub work_dir: Option<PathBuf>,
    /// Seconds between claims while there is nothing to do (±25 % jitter).
    #[arg(long, value_name = "S", default_value = "2", value_parser = positive_seconds)]
    pub poll: Duration,
    /// On SIGTERM or SIGINT, seconds a running trial may go on to finish before it is cancelled
    /// and given back to the server.
    #[arg(long, value_name = "S", default_value = "30", value_parser = seconds)]
    pub grace: Duration,
    /// Exit after this many seconds without a job (for Slurm job arrays).
    #[arg(long, value_name = "S", value_parser = seconds)]
    pub exit_when_idle: Option<Duration>,
    /// Largest file uploaded, MiB after compression; larger ones are skipped with a warning.
    #[arg(long, value_name = "M", default_value_t = 16.0)]
    pub max_file_mib: f64,
    /// Seconds to keep retrying a result while the server is unreachable before dropping it.
    #[arg(long, value_name = "S", default_value = "600", value_parser = seconds)]
    pub give_up: Duration,
}

/// A duration in seconds, ≥ 0.
fn seconds(s: &str) -> Result<Duration, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("{s:?} is not a number of seconds"))?;
    Duration::try_from_secs_f64(v).map_err(|_| format!("{s}: expected a finite number of seconds ≥ 0"))
}

/// A duration in seconds, > 0.
fn positive_seconds(s: &str) -> Result<Duration, String> {
    seconds(s).and_then(|d| if d.is_zero() { Err("must be positive".into()) } else { Ok(d) })
}

/// Runs `demcal worker`.
pub fn run(args: WorkerArgs) -> Result<()> {
    super::logging();
    anyhow::ensure!(
        args.max_file_mib.is_finite() && args.max_file_mib >= 0.0,
        "--max-file-mib: expected a size ≥ 0, got {}",
        args.max_file_mib
    );
    let mut config = WorkerConfig::new(args.server, args.token);
    if let Some(t) = args.threads {
        config.threads = t as usize;
    }
    if let Some(name) = args.name {
        config.name = name;
    }
    if let Some(dir) = args.work_dir {
        config.work_dir = dir;
    }
    config.poll = args.poll;
    config.grace = args.grace;
    config.exit_when_idle = args.exit_when_idle;
    config.max_file_bytes = (args.max_file_mib * (1u64 << 20) as f64) as u64;
    config.give_up = args.give_up;
    // The trials run on the worker's own rayon pool; the runtime only waits on the network.
    let runtime = tokio::runtime::Builder::new_current_thread().enable_all().build()?;
    let summary = runtime.block_on(async {
        let signals = Signals::new()?;
        let (first, second) = signals.first_and_second();
        tokio::select! {
            r = worker::run(config, first) => r,
            () = second => {
                // The running trial is abandoned; its lease runs out and another worker redoes it.
                tracing::warn!("second signal: exiting without waiting for the trial");
                std::process::exit(130);
            }
        }
    })?;
    println!("{summary}");
    Ok(())
}

/// SIGTERM and SIGINT, counted: the first asks the worker to stop gracefully, a second (an
/// impatient Ctrl-C) exits at once.
struct Signals(tokio::sync::watch::Receiver<u32>);

impl Signals {
    fn new() -> Result<Signals> {
        use tokio::signal::unix::{SignalKind, signal};
        let mut term = signal(SignalKind::terminate()).context("cannot listen for SIGTERM")?;
        let mut int = signal(SignalKind::interrupt()).context("cannot listen for SIGINT")?;
        let (tx, rx) = tokio::sync::watch::channel(0u32);
        tokio::spawn(async move {
            loop {
                tokio::select! {
                    _ = term.recv() => tracing::info!("SIGTERM"),
                    _ = int.recv() => tracing::info!("SIGINT"),
                }
                tx.send_modify(|n| *n += 1);
            }
        });
        Ok(Signals(rx))
    }

    /// A future for the first signal and one for the second.
    fn first_and_second(self) -> (impl Future<Output = ()> + Send, impl Future<Output = ()>) {
        let at = |mut rx: tokio::sync::watch::Receiver<u32>, n: u32| async move {
            // The sender lives in a task that never ends, so waiting cannot fail.
            let _ = rx.wait_for(|count| *count >= n).await;
        };
        (at(self.0.clone(), 1), at(self.0, 2))
    }
}
