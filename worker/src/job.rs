//! Running one job: the trial on the worker's rayon pool, the heartbeat beside it, then the
//! uploads and the completion (or the failure); on shutdown the grace period, then the release.
//!
//! Every way a job can end is one [`End`]; the job's folder is removed whichever it is.

use crate::client::{CallError, Client, Retry};
use crate::config::WorkerConfig;
use crate::files;
use crate::heartbeat::{self, Latest, LeaseEnd};
use crate::spec::{TrialSpec, is_retryable, trial_spec};
use crate::stop::Stop;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::pin::pin;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use tokio::task::JoinHandle;
use tokio::time::Instant;
use trials::{TrialConfig, TrialError, TrialReport};
use wire::{Completion, Failure, Job, Release};

/// Longest the worker tries to give a job back on shutdown: the lease runs out by itself soon
/// after, so a release is a courtesy that saves the next attempt that wait.
const RELEASE_GIVE_UP: Duration = Duration::from_secs(10);

/// How a job ended for this worker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum End {
    /// The result was stored.
    Completed,
    /// A failure was stored.
    Failed,
    /// Nothing was stored: the campaign was cancelled, the lease was lost, or the server could
    /// not be reached or refused the result.
    Dropped,
    /// Given back unfinished (shutdown).
    Released,
}

/// What a job needs from the worker.
#[derive(Debug)]
pub(crate) struct Worker<'a> {
    pub(crate) client: &'a Client,
    pub(crate) config: &'a WorkerConfig,
    pub(crate) pool: Arc<rayon::ThreadPool>,
}

/// Runs one claimed job to its end.
pub(crate) async fn run(w: &Worker<'_>, job: Job, stop: Stop) -> End {
    tracing::info!(campaign = %job.campaign_id, trial = %job.trial, preset = %job.preset, seed = job.seed, "claimed");
    if stop.is_requested() {
        // A claim that was under way when the stop came.
        return release(w, &job).await;
    }
    let spec = match trial_spec(&job) {
        Ok(spec) => spec,
        Err(e) => return fail(w, &job, e, false).await,
    };
    let dir = w.config.work_dir.join(format!("{}-{}", job.run_id, job.attempt));
    // A folder left by a worker that was killed is stale: start clean.
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        return fail(w, &job, format!("cannot create {}: {e}", dir.display()), true).await;
    }
    let end = run_in(w, &job, spec, &dir, stop).await;
    if let Err(e) = std::fs::remove_dir_all(&dir) {
        tracing::warn!(dir = %dir.display(), error = %e, "cannot remove the job's folder");
    }
    end
}

async fn run_in(w: &Worker<'_>, job: &Job, spec: TrialSpec, dir: &Path, mut stop: Stop) -> End {
    let latest = Latest::new();
    let cancel = Arc::new(AtomicBool::new(false));
    let mut trial = start_trial(w.pool.clone(), spec, dir.to_path_buf(), latest.clone(), cancel.clone());
    let mut lease = pin!(heartbeat::keep(w.client, job, &latest));
    let mut deadline: Option<Instant> = None;

    // While the trial runs.
    let result = loop {
        tokio::select! {
            r = &mut trial => break r,
            end = &mut lease => {
                cancel.store(true, Ordering::Relaxed);
                let _ = trial.await;
                return dropped(end);
            }
            () = stop.requested(), if deadline.is_none() => {
                tracing::info!(grace_s = w.config.grace.as_secs_f64(), "stop requested; letting the trial finish");
                deadline = Some(Instant::now() + w.config.grace);
            }
            () = sleep_until(deadline), if deadline.is_some() => {
                tracing::info!("grace period over; cancelling the trial");
                cancel.store(true, Ordering::Relaxed);
                let _ = trial.await;
                return release(w, job).await;
            }
        }
    };

    // Storing the result, while the heartbeat keeps the lease (large uploads over a slow link can
    // outlast it). A lost or refused lease is left for the result's own call to find (it gets the
    // same 409), so a completion that raced a heartbeat is never miscounted.
    let mut finish = pin!(finish(w, job, dir, result));
    let mut beating = true;
    loop {
        tokio::select! {
            end = &mut finish => return end,
            end = &mut lease, if beating => match end {
                LeaseEnd::Cancelled => return dropped(end),
                _ => beating = false,
            },
            () = stop.requested(), if deadline.is_none() => {
                deadline = Some(Instant::now() + w.config.grace);
            }
            () = sleep_until(deadline), if deadline.is_some() => {
                tracing::warn!("grace period over while storing the result; giving the job back");
                return release(w, job).await;
            }
        }
    }
}

/// Sleeps until `deadline` (never, when there is none).
async fn sleep_until(deadline: Option<Instant>) {
    match deadline {
        Some(d) => tokio::time::sleep_until(d).await,
        None => std::future::pending().await,
    }
}

/// Starts the trial on a blocking thread, inside the worker's pool. Progress goes to `latest`;
/// raising `cancel` stops the trial at its next progress report.
fn start_trial(
    pool: Arc<rayon::ThreadPool>,
    spec: TrialSpec,
    out_dir: PathBuf,
    latest: Latest,
    cancel: Arc<AtomicBool>,
) -> JoinHandle<Result<TrialReport, TrialError>> {
    tokio::task::spawn_blocking(move || {
        let mut progress = |p: &trials::Progress| {
            latest.set(p);
            if cancel.load(Ordering::Relaxed) { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
        };
        pool.install(|| {
            let mut cfg = TrialConfig {
                preset: spec.preset,
                params: spec.params,
                seed: spec.seed,
                out_dir,
                // The final state is always written; the snapshot series is for local inspection.
                vtk: false,
                progress: &mut progress,
            };
            trials::run_trial(spec.kind, &mut cfg)
        })
    })
}

/// Stores what the trial gave: its result, or why it failed.
async fn finish(
    w: &Worker<'_>,
    job: &Job,
    dir: &Path,
    result: Result<Result<TrialReport, TrialError>, tokio::task::JoinError>,
) -> End {
    match result {
        Ok(Ok(report)) => deliver(w, job, dir, report).await,
        Ok(Err(e)) => {
            let retryable = is_retryable(&e);
            fail(w, job, e.to_string(), retryable).await
        }
        // A panic in the DEM core: perhaps a bug hit by these parameters only, perhaps not; the
        // server's attempt limit stops a run that panics every time.
        Err(e) => fail(w, job, format!("the trial crashed: {e}"), true).await,
    }
}

/// Uploads the trial's files, then completes the job. A trial without a measurement (diverged,
/// refused pile) is a completion too: its report says why.
async fn deliver(w: &Worker<'_>, job: &Job, dir: &Path, report: TrialReport) -> End {
    let planned = files::select(&report.files);
    let (from, max) = (dir.to_path_buf(), w.config.max_file_bytes);
    let uploads = match tokio::task::spawn_blocking(move || files::prepare(&from, &planned, max)).await {
        Ok(uploads) => uploads,
        Err(e) => {
            tracing::warn!(error = %e, "cannot prepare the files; completing without them");
            Vec::new()
        }
    };
    let mut sent = Vec::new();
    for u in &uploads {
        let retry = Retry::within(w.config.give_up);
        match w.client.upload(job.run_id, job.attempt, &u.name, &u.body, retry).await {
            Ok(()) => sent.push(u.name.as_str()),
            Err(CallError::TooLarge) => {
                tracing::warn!(file = %u.name, bytes = u.body.len(), "server refused the file as too large; going on without it")
            }
            // A refused file (a name the server does not take) is not worth the result.
            Err(CallError::Fatal(e)) => {
                tracing::error!(file = %u.name, error = %e, "server refused the file; going on without it")
            }
            Err(e) => return not_stored(e, "upload"),
        }
    }
    let report_json = match serde_json::to_value(&report) {
        Ok(v) => v,
        Err(e) => return fail(w, job, format!("cannot encode the report: {e}"), true).await,
    };
    let body = Completion { attempt: job.attempt, report: report_json };
    match w.client.complete(job.run_id, &body, Retry::within(w.config.give_up)).await {
        Ok(()) => {
            let wall_s = report.run.wall_time_s;
            match (report.response, &report.error) {
                (Some(response), _) => tracing::info!(response, wall_s, files = ?sent, "completed"),
                (None, error) => {
                    tracing::warn!(error = error.as_deref().unwrap_or("none given"), wall_s, files = ?sent, "completed without a measurement")
                }
            }
            End::Completed
        }
        Err(e) => not_stored(e, "complete"),
    }
}

/// Reports a failure.
async fn fail(w: &Worker<'_>, job: &Job, error: String, retryable: bool) -> End {
    let body = Failure { attempt: job.attempt, error: error.clone(), retryable };
    match w.client.fail(job.run_id, &body, Retry::within(w.config.give_up)).await {
        Ok(()) => {
            tracing::warn!(error = %error, retryable, "failed");
            End::Failed
        }
        Err(e) => {
            tracing::warn!(error = %error, retryable, "failed, and the failure could not be stored");
            not_stored(e, "fail")
        }
    }
}

/// Gives the job back unfinished.
async fn release(w: &Worker<'_>, job: &Job) -> End {
    let body = Release { attempt: job.attempt };
    match w.client.release(job.run_id, &body, Retry::within(RELEASE_GIVE_UP.min(w.config.give_up))).await {
        Ok(()) => {
            tracing::info!("released");
            End::Released
        }
        Err(CallError::LeaseLost) => dropped(LeaseEnd::Lost),
        Err(e) => {
            tracing::warn!(error = %e, "cannot release the job; its lease will run out");
            End::Dropped
        }
    }
}

/// A job dropped because its lease ended.
fn dropped(end: LeaseEnd) -> End {
    match end {
        LeaseEnd::Cancelled => tracing::info!("campaign cancelled; dropped"),
        LeaseEnd::Lost => tracing::info!("lease lost to another attempt; dropped"),
        LeaseEnd::Refused(e) => tracing::error!(error = %e, "server refused the heartbeat; dropped"),
    }
    End::Dropped
}

/// A job dropped because a call to store its outcome did not succeed.
fn not_stored(e: CallError, call: &str) -> End {
    match e {
        CallError::LeaseLost => dropped(LeaseEnd::Lost),
        e => {
            tracing::error!(call, error = %e, "result not stored; dropped");
            End::Dropped
        }
    }
}
