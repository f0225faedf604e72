//! How a worker runs: which server, how many threads, how patient it is.

use std::path::PathBuf;
use std::time::Duration;
use uuid::Uuid;

/// A worker's settings. [`WorkerConfig::new`] fills in the defaults the `demcal worker` command
/// documents.
#[derive(Clone)]
pub struct WorkerConfig {
    /// The server's base URL, `http://host:port` (the API lives under `/api/v1` below it).
    pub server: String,
    /// A bearer token with the `worker` role.
    pub token: String,
    /// Threads of the worker's rayon pool, ≥ 1. Default: the available parallelism, since one
    /// worker runs one trial at a time and a trial uses every thread it is given.
    pub threads: usize,
    /// The worker's name for people (the dashboard, logs). Default: [`default_name`], host name
    /// and process id, which tells apart the workers of a Slurm array on one node.
    pub name: String,
    /// The worker's id, sent with every claim so the server can tell its workers apart. Default:
    /// a fresh UUID v7 per worker, so a restarted worker is a new one and never inherits a lease.
    pub worker_id: Uuid,
    /// Folder for the trials' outputs; each job runs in `<work_dir>/<run_id>-<attempt>`, deleted
    /// once its files are uploaded. Default: `<temp>/demcal-worker-<worker_id>`, private to this
    /// worker so two workers on one node never share a folder.
    pub work_dir: PathBuf,
    /// Wait between claims while the server has nothing to do (jittered by ±25 %). Default 2 s:
    /// a queued run starts within seconds, at a load of one small request per worker per poll.
    pub poll: Duration,
    /// On shutdown, how long a running trial may go on to finish and be completed before it is
    /// cancelled and given back. Default 30 s: Slurm and systemd kill after 30 s or more.
    pub grace: Duration,
    /// Exit after this long without a job (nothing to claim, or no server to claim from).
    /// Default `None`, run until stopped; a Slurm job array sets it so its nodes go back to the
    /// queue once a campaign is done.
    pub exit_when_idle: Option<Duration>,
    /// Largest file uploaded, in bytes after compression; larger ones are skipped with a warning.
    /// Default 16 MiB: a quick trial's final state compresses to well under 1 MiB, and a paper
    /// one to a few MiB.
    pub max_file_bytes: u64,
    /// How long completions, failures and uploads are retried while the server is unreachable
    /// before the result is dropped. Default 600 s: a server restart or a network hiccup passes
    /// in that time, and the lease has long run out by then, so another attempt will redo the run.
    pub give_up: Duration,
}

impl WorkerConfig {
    /// A worker of `server` with `token`, with the default settings and a fresh id.
    pub fn new(server: impl Into<String>, token: impl Into<String>) -> WorkerConfig {
        let worker_id = Uuid::now_v7();
        WorkerConfig {
            server: server.into(),
            token: token.into(),
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            name: default_name(),
            worker_id,
            work_dir: default_work_dir(worker_id),
            poll: Duration::from_secs(2),
            grace: Duration::from_secs(30),
            exit_when_idle: None,
            max_file_bytes: 16 << 20,
            give_up: Duration::from_secs(600),
        }
    }

    /// Checks the settings that would make the worker misbehave.
    pub(crate) fn validate(&self) -> anyhow::Result<()> {
        anyhow::ensure!(
            self.server.starts_with("http://") || self.server.starts_with("https://"),
            "server {:?}: expected an http:// or https:// URL",
            self.server
        );
        anyhow::ensure!(self.threads >= 1, "threads: at least 1");
        anyhow::ensure!(!self.poll.is_zero(), "poll: must be positive");
        Ok(())
    }
}

// The token is a secret: never in a log line.
impl std::fmt::Debug for WorkerConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorkerConfig")
            .field("server", &self.server)
            .field("token", &"<redacted>")
            .field("threads", &self.threads)
            .field("name", &self.name)
            .field("worker_id", &self.worker_id)
            .field("work_dir", &self.work_dir)
            .field("poll", &self.poll)
            .field("grace", &self.grace)
            .field("exit_when_idle", &self.exit_when_idle)
            .field("max_file_bytes", &self.max_file_bytes)
            .field("give_up", &self.give_up)
            .finish()
    }
}

/// `<host>-<pid>`: the host name from `/etc/hostname` or `$HOSTNAME`, else `worker`.
pub fn default_name() -> String {
    let host = std::fs::read_to_string("/etc/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok().map(|s| s.trim().to_string()).filter(|s| !s.is_empty()))
        .unwrap_or_else(|| "worker".into());
    format!("{host}-{}", std::process::id())
}

/// `<temp>/demcal-worker-<worker_id>`.
pub fn default_work_dir(worker_id: Uuid) -> PathBuf {
    std::env::temp_dir().join(format!("demcal-worker-{worker_id}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_give_a_private_work_dir_and_a_name_with_the_pid() {
        let a = WorkerConfig::new("http://127.0.0.1:8080", "t");
        let b = WorkerConfig::new("http://127.0.0.1:8080", "t");
        assert_ne!(a.worker_id, b.worker_id);
        assert_ne!(a.work_dir, b.work_dir);
        assert!(a.work_dir.ends_with(format!("demcal-worker-{}", a.worker_id)));
        assert!(a.name.ends_with(&format!("-{}", std::process::id())));
        assert!(a.threads >= 1);
        a.validate().unwrap();
    }

    #[test]
    fn debug_output_hides_the_token() {
        let c = WorkerConfig::new("http://localhost", "s3cret-token");
        assert!(!format!("{c:?}").contains("s3cret"));
    }

    #[test]
    fn a_server_without_a_scheme_is_refused() {
        let c = WorkerConfig::new("localhost:8080", "t");
        assert!(c.validate().unwrap_err().to_string().contains("localhost:8080"));
    }
}
