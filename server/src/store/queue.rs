//! The job queue: claims with leases, heartbeats, fenced completion, retries with backoff.
//!
//! A run is `queued` until a worker claims it; the claim sets it `running`, raises its `attempt`
//! (the fencing number) and gives it a lease that heartbeats extend. Every later write from the
//! worker names its attempt, and is refused once the run has left that attempt (the lease
//! expired and the run was reclaimed, or it finished). An expired lease counts as a failure;
//! after `max_attempts` failures the run is `failed` with the last error kept.

use super::{Result, Store, StoreError, events, now, parse_uuid, progress, workers};
use serde_json::{Value, json};
use sqlx::{Row, SqliteConnection};
use std::collections::BTreeMap;
use uuid::Uuid;
use wire::{HeartbeatReply, Job, Progress};

/// The queue's terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QueuePolicy {
    /// A lease runs out this long after the claim or the last heartbeat, s. 60: six missed
    /// heartbeats, so a busy network does not lose a run, while a dead worker's run waits at most
    /// a minute.
    pub lease_s: f64,
    /// Workers heartbeat this often, s.
    pub heartbeat_s: f64,
    /// A run fails for good after this many failed attempts (errors or expired leases). 3, as
    /// Slurm's and Kubernetes' usual retry limits.
    pub max_attempts: u32,
    /// Wait before retrying a failed run: `backoff_s`·2^(failures−1), at most `backoff_cap_s`, s.
    pub backoff_s: f64,
    /// See `backoff_s`.
    pub backoff_cap_s: f64,
}

impl Default for QueuePolicy {
    fn default() -> Self {
        QueuePolicy { lease_s: 60.0, heartbeat_s: 10.0, max_attempts: 3, backoff_s: 5.0, backoff_cap_s: 300.0 }
    }
}

/// What a claim got.
#[derive(Debug, Clone, PartialEq)]
pub enum ClaimOutcome {
    /// A job, leased.
    Job(Box<Job>),
    /// Nothing to do now.
    Empty,
}

/// What a completion or failure did to the campaign.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Finished {
    /// Its last run just finished: the campaign is over (analyse it).
    Campaign(Uuid),
    /// Runs remain.
    No,
}

impl Store {
    /// Leases the oldest queued run of a running campaign to `worker`: expired leases are
    /// reclaimed first, and the claim is one `UPDATE … RETURNING` inside `BEGIN IMMEDIATE`, so
    /// no run is ever leased twice.
    pub async fn claim(&self, worker: Uuid, worker_name: &str, policy: &QueuePolicy) -> Result<ClaimOutcome> {
        let at = now();
        let mut tx = self.write().await?;
        reclaim(&mut tx, at, policy).await?;
        let row = sqlx::query(
            "UPDATE runs SET state = 'running', attempt = attempt + 1, lease_expires = ?, worker_id = ?,
                 worker_name = ?, started_at = ?, progress = NULL
             WHERE id = (SELECT r.id FROM runs r JOIN campaigns c ON c.id = r.campaign_id
                         WHERE r.state = 'queued' AND r.not_before <= ? AND c.state = 'running'
                         ORDER BY r.campaign_id, r.run_order LIMIT 1)
             RETURNING id, campaign_id, attempt, parameters, seed",
        )
        .bind(at + policy.lease_s)
        .bind(worker.to_string())
        .bind(worker_name)
        .bind(at)
        .bind(at)
        .fetch_optional(&mut *tx)
        .await?;
        let Some(row) = row else {
            workers::seen(&mut tx, worker, worker_name, None, at).await?;
            tx.commit().await?;
            return Ok(ClaimOutcome::Empty);
        };
        let run = parse_uuid(&row.try_get::<String, _>("id")?)?;
        let campaign = parse_uuid(&row.try_get::<String, _>("campaign_id")?)?;
        let attempt = row.try_get::<i64, _>("attempt")? as u32;
        let parameters: BTreeMap<String, f64> = serde_json::from_str(&row.try_get::<String, _>("parameters")?)?;
        let seed = row.try_get::<i64, _>("seed")? as u64;
        let (trial, preset): (String, String) = sqlx::query_as("SELECT trial, preset FROM campaigns WHERE id = ?")
            .bind(campaign.to_string())
            .fetch_one(&mut *tx)
            .await?;
        progress::forget_before(&mut tx, run, attempt).await?;
        workers::seen(&mut tx, worker, worker_name, Some(run), at).await?;
        events::insert(
            &mut tx,
            "run",
            campaign,
            Some(run),
            &json!({"state": "running", "attempt": attempt, "worker": worker_name}),
        )
        .await?;
        tx.commit().await?;
        Ok(ClaimOutcome::Job(Box::new(Job {
            run_id: run,
            campaign_id: campaign,
            attempt,
            trial,
            preset,
            parameters,
            seed,
            lease_s: policy.lease_s,
            heartbeat_s: policy.heartbeat_s,
        })))
    }

    /// Extends a lease and records progress; tells the worker to stop when the campaign was
    /// cancelled (the run is then cancelled).
    pub async fn heartbeat(&self, run: Uuid, progress: &Progress, policy: &QueuePolicy) -> Result<HeartbeatReply> {
        let at = now();
        let mut tx = self.write().await?;
        let held = fence(&mut tx, run, progress.attempt).await?;
        if held.campaign_state == "cancelled" {
            sqlx::query("UPDATE runs SET state = 'cancelled', finished_at = ?, lease_expires = NULL WHERE id = ?")
                .bind(at)
                .bind(run.to_string())
                .execute(&mut *tx)
                .await?;
            release_worker(&mut tx, &held, at).await?;
            events::insert(&mut tx, "run", held.campaign, Some(run), &json!({"state": "cancelled"})).await?;
            tx.commit().await?;
            return Ok(HeartbeatReply { proceed: false, lease_s: 0.0 });
        }
        // The run keeps the latest values; the reports in between go to its time series.
        let latest = Progress { samples: Vec::new(), ..progress.clone() };
        sqlx::query("UPDATE runs SET lease_expires = ?, progress = ? WHERE id = ?")
            .bind(at + policy.lease_s)
            .bind(serde_json::to_string(&latest)?)
            .bind(run.to_string())
            .execute(&mut *tx)
            .await?;
        progress::record(&mut tx, run, progress.attempt, progress).await?;
        if let Some(w) = held.worker {
            sqlx::query("UPDATE workers SET last_seen = ?, current_run = ? WHERE id = ?")
                .bind(at)
                .bind(run.to_string())
                .bind(w.to_string())
                .execute(&mut *tx)
                .await?;
        }
        events::insert(&mut tx, "progress", held.campaign, Some(run), &serde_json::to_value(progress)?).await?;
        tx.commit().await?;
        Ok(HeartbeatReply { proceed: true, lease_s: policy.lease_s })
    }

    /// Stores a run's result. Completing again with the same attempt is harmless; a result from
    /// an attempt that no longer holds the run is refused.
    pub async fn complete(&self, run: Uuid, attempt: u32, report: &Value) -> Result<Finished> {
        let at = now();
        let mut tx = self.write().await?;
        let done: Option<(String, i64)> = sqlx::query_as("SELECT state, attempt FROM runs WHERE id = ?")
            .bind(run.to_string())
            .fetch_optional(&mut *tx)
            .await?;
        if let Some((state, a)) = &done
            && state == "done"
            && *a == attempt as i64
        {
            return Ok(Finished::No);
        }
        let held = fence(&mut tx, run, attempt).await?;
        let response = report.get("response").and_then(Value::as_f64).filter(|v| v.is_finite());
        let error = report.get("error").and_then(Value::as_str);
        let wall = report.pointer("/run/wall_time_s").and_then(Value::as_f64);
        sqlx::query(
            "UPDATE runs SET state = 'done', finished_at = ?, lease_expires = NULL, response = ?, error = ?,
                 report = ?, wall_time_s = ? WHERE id = ?",
        )
        .bind(at)
        .bind(response)
        .bind(error)
        .bind(serde_json::to_string(report)?)
        .bind(wall)
        .bind(run.to_string())
        .execute(&mut *tx)
        .await?;
        if let Some(w) = held.worker {
            sqlx::query(
                "UPDATE workers SET runs_done = runs_done + 1, run_seconds = run_seconds + ?, current_run = NULL,
                     last_seen = ? WHERE id = ?",
            )
            .bind(at - held.started_at.unwrap_or(at))
            .bind(at)
            .bind(w.to_string())
            .execute(&mut *tx)
            .await?;
        }
        events::insert(
            &mut tx,
            "run",
            held.campaign,
            Some(run),
            &json!({"state": "done", "response": response, "error": error}),
        )
        .await?;
        let finished = finish_if_over(&mut tx, held.campaign, at).await?;
        tx.commit().await?;
        Ok(finished)
    }

    /// Records a failed attempt: queued again after the backoff, or failed for good when it may
    /// not be retried or has used its attempts.
    pub async fn fail(
        &self,
        run: Uuid,
        attempt: u32,
        error: &str,
        retryable: bool,
        policy: &QueuePolicy,
    ) -> Result<Finished> {
        let at = now();
        let mut tx = self.write().await?;
        let held = fence(&mut tx, run, attempt).await?;
        let failures = held.failures + 1;
        let again = retryable && failures < policy.max_attempts;
        let wait = (policy.backoff_s * 2f64.powi(failures as i32 - 1)).min(policy.backoff_cap_s);
        sqlx::query(
            "UPDATE runs SET state = ?, failures = ?, error = ?, lease_expires = NULL, not_before = ?,
                 finished_at = CASE WHEN ? THEN NULL ELSE ? END WHERE id = ?",
        )
        .bind(if again { "queued" } else { "failed" })
        .bind(failures as i64)
        .bind(error)
        .bind(at + if again { wait } else { 0.0 })
        .bind(again)
        .bind(at)
        .bind(run.to_string())
        .execute(&mut *tx)
        .await?;
        release_worker(&mut tx, &held, at).await?;
        let state = if again { "queued" } else { "failed" };
        events::insert(&mut tx, "run", held.campaign, Some(run), &json!({"state": state, "error": error})).await?;
        let finished = if again { Finished::No } else { finish_if_over(&mut tx, held.campaign, at).await? };
        tx.commit().await?;
        Ok(finished)
    }

    /// Gives a job back unfinished (a worker shutting down): queued again at once, not a failure.
    pub async fn release(&self, run: Uuid, attempt: u32) -> Result<()> {
        let at = now();
        let mut tx = self.write().await?;
        let held = fence(&mut tx, run, attempt).await?;
        sqlx::query(
            "UPDATE runs SET state = 'queued', lease_expires = NULL, not_before = 0, progress = NULL WHERE id = ?",
        )
        .bind(run.to_string())
        .execute(&mut *tx)
        .await?;
        release_worker(&mut tx, &held, at).await?;
        events::insert(&mut tx, "run", held.campaign, Some(run), &json!({"state": "queued", "released": true})).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Queues a failed run again with its failures forgotten (a person decided to retry it).
    pub async fn retry(&self, run: Uuid) -> Result<()> {
        let mut tx = self.write().await?;
        let row: Option<(String, String)> = sqlx::query_as("SELECT state, campaign_id FROM runs WHERE id = ?")
            .bind(run.to_string())
            .fetch_optional(&mut *tx)
            .await?;
        let Some((state, campaign)) = row else { return Err(StoreError::NotFound(format!("run {run}"))) };
        if state != "failed" {
            return Err(StoreError::State(format!("run {run} is {state}; only a failed run can be retried")));
        }
        let campaign = parse_uuid(&campaign)?;
        sqlx::query("UPDATE runs SET state = 'queued', failures = 0, not_before = 0, finished_at = NULL WHERE id = ?")
            .bind(run.to_string())
            .execute(&mut *tx)
            .await?;
        sqlx::query(
            "UPDATE campaigns SET state = 'running', finished_at = NULL WHERE id = ? AND state IN ('failed', 'done')",
        )
        .bind(campaign.to_string())
        .execute(&mut *tx)
        .await?;
        events::insert(&mut tx, "run", campaign, Some(run), &json!({"state": "queued", "retried": true})).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Reclaims expired leases now (claims do it too); returns how many.
    pub async fn reclaim_expired(&self, policy: &QueuePolicy) -> Result<usize> {
        let mut tx = self.write().await?;
        let n = reclaim(&mut tx, now(), policy).await?;
        tx.commit().await?;
        Ok(n)
    }

    /// Runs by state over all campaigns, for `/metrics`.
    pub async fn run_state_counts(&self) -> Result<Vec<(String, i64)>> {
        Ok(sqlx::query_as("SELECT state, count(*) FROM runs GROUP BY state ORDER BY state")
            .fetch_all(&self.pool)
            .await?)
    }

    /// Wall-clock durations of finished runs (claim to completion), s, for `/metrics`.
    pub async fn run_durations(&self) -> Result<Vec<f64>> {
        Ok(sqlx::query_scalar(
            "SELECT finished_at - started_at FROM runs WHERE state = 'done' AND started_at IS NOT NULL",
        )
        .fetch_all(&self.pool)
        .await?)
    }
}

/// The run as its holder sees it.
struct Held {
    campaign: Uuid,
    campaign_state: String,
    worker: Option<Uuid>,
    started_at: Option<f64>,
    failures: u32,
}

/// Checks that `attempt` holds `run` (running, same attempt); 409 otherwise.
async fn fence(conn: &mut SqliteConnection, run: Uuid, attempt: u32) -> Result<Held> {
    let row = sqlx::query(
        "SELECT r.state, r.attempt, r.campaign_id, r.worker_id, r.started_at, r.failures, c.state AS campaign_state
         FROM runs r JOIN campaigns c ON c.id = r.campaign_id WHERE r.id = ?",
    )
    .bind(run.to_string())
    .fetch_optional(&mut *conn)
    .await?
    .ok_or_else(|| StoreError::NotFound(format!("run {run}")))?;
    let state: String = row.try_get("state")?;
    let current = row.try_get::<i64, _>("attempt")? as u32;
    if state != "running" || current != attempt {
        return Err(StoreError::Conflict(format!(
            "run {run} is {state} at attempt {current}: attempt {attempt} no longer holds its lease"
        )));
    }
    let worker: Option<String> = row.try_get("worker_id")?;
    Ok(Held {
        campaign: parse_uuid(&row.try_get::<String, _>("campaign_id")?)?,
        campaign_state: row.try_get("campaign_state")?,
        worker: worker.map(|w| parse_uuid(&w)).transpose()?,
        started_at: row.try_get("started_at")?,
        failures: row.try_get::<i64, _>("failures")? as u32,
    })
}

async fn release_worker(conn: &mut SqliteConnection, held: &Held, at: f64) -> Result<()> {
    if let Some(w) = held.worker {
        sqlx::query("UPDATE workers SET current_run = NULL, last_seen = ? WHERE id = ?")
            .bind(at)
            .bind(w.to_string())
            .execute(conn)
            .await?;
    }
    Ok(())
}

/// Requeues (or fails, or cancels) the runs whose lease ran out before `at`.
async fn reclaim(conn: &mut SqliteConnection, at: f64, policy: &QueuePolicy) -> Result<usize> {
    let rows = sqlx::query(
        "UPDATE runs SET
             failures = failures + 1,
             state = CASE
                 WHEN (SELECT state FROM campaigns c WHERE c.id = runs.campaign_id) = 'cancelled' THEN 'cancelled'
                 WHEN failures + 1 >= ? THEN 'failed'
                 ELSE 'queued' END,
             error = 'the lease of attempt ' || attempt || ' expired (worker ' || coalesce(worker_name, '?') || ' lost)',
             lease_expires = NULL,
             not_before = 0,
             finished_at = CASE WHEN failures + 1 >= ? THEN ? ELSE NULL END
         WHERE state = 'running' AND lease_expires < ?
         RETURNING id, campaign_id, state, worker_id",
    )
    .bind(policy.max_attempts as i64)
    .bind(policy.max_attempts as i64)
    .bind(at)
    .bind(at)
    .fetch_all(&mut *conn)
    .await?;
    let mut over = Vec::new();
    for row in &rows {
        let run = parse_uuid(&row.try_get::<String, _>("id")?)?;
        let campaign = parse_uuid(&row.try_get::<String, _>("campaign_id")?)?;
        let state: String = row.try_get("state")?;
        if let Some(w) = row.try_get::<Option<String>, _>("worker_id")? {
            sqlx::query("UPDATE workers SET current_run = NULL WHERE id = ? AND current_run = ?")
                .bind(w)
                .bind(run.to_string())
                .execute(&mut *conn)
                .await?;
        }
        events::insert(conn, "run", campaign, Some(run), &json!({"state": state, "lease_expired": true})).await?;
        if state != "queued" {
            over.push(campaign);
        }
    }
    for campaign in over {
        finish_if_over(conn, campaign, at).await?;
    }
    Ok(rows.len())
}

/// Marks a running campaign done (or failed) when none of its runs is queued or running.
async fn finish_if_over(conn: &mut SqliteConnection, campaign: Uuid, at: f64) -> Result<Finished> {
    let (open, failed): (i64, i64) = sqlx::query_as(
        "SELECT coalesce(sum(state IN ('queued', 'running')), 0), coalesce(sum(state = 'failed'), 0)
         FROM runs WHERE campaign_id = ?",
    )
    .bind(campaign.to_string())
    .fetch_one(&mut *conn)
    .await?;
    if open > 0 {
        return Ok(Finished::No);
    }
    let state = if failed > 0 { "failed" } else { "done" };
    let n = sqlx::query("UPDATE campaigns SET state = ?, finished_at = ? WHERE id = ? AND state = 'running'")
        .bind(state)
        .bind(at)
        .bind(campaign.to_string())
        .execute(&mut *conn)
        .await?;
    if n.rows_affected() == 0 {
        return Ok(Finished::No);
    }
    events::insert(conn, "campaign", campaign, None, &json!({"state": state})).await?;
    Ok(Finished::Campaign(campaign))
}
