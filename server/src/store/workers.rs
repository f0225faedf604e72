//! Workers as the queue has seen them.

use super::{Result, Store, parse_uuid};
use sqlx::{Row, SqliteConnection};
use uuid::Uuid;
use wire::{CurrentJob, Progress, WorkerView};

/// Records that a worker was seen now, holding `run` (or nothing).
pub(super) async fn seen(conn: &mut SqliteConnection, id: Uuid, name: &str, run: Option<Uuid>, at: f64) -> Result<()> {
    sqlx::query(
        "INSERT INTO workers (id, name, first_seen, last_seen, current_run) VALUES (?, ?, ?, ?, ?)
         ON CONFLICT (id) DO UPDATE SET name = excluded.name, last_seen = excluded.last_seen,
         current_run = excluded.current_run",
    )
    .bind(id.to_string())
    .bind(name)
    .bind(at)
    .bind(at)
    .bind(run.map(|r| r.to_string()))
    .execute(conn)
    .await?;
    Ok(())
}

impl Store {
    /// Every worker, most recently seen first, with the run it holds.
    pub async fn workers(&self) -> Result<Vec<WorkerView>> {
        let rows = sqlx::query(
            "SELECT w.id, w.name, w.first_seen, w.last_seen, w.current_run, w.runs_done, w.run_seconds,
                    r.run_order, r.campaign_id, r.started_at, r.progress, c.name AS campaign_name
             FROM workers w
             LEFT JOIN runs r ON r.id = w.current_run AND r.state = 'running'
             LEFT JOIN campaigns c ON c.id = r.campaign_id
             ORDER BY w.last_seen DESC",
        )
        .fetch_all(&self.pool)
        .await?;
        rows.iter()
            .map(|r| {
                let id: String = r.try_get("id")?;
                let current: Option<String> = r.try_get("current_run")?;
                let current = current.map(|c| parse_uuid(&c)).transpose()?;
                let done = r.try_get::<i64, _>("runs_done")? as u32;
                let seconds: f64 = r.try_get("run_seconds")?;
                let campaign: Option<String> = r.try_get("campaign_id")?;
                let current_job = match (current, campaign) {
                    (Some(run), Some(campaign)) => {
                        let progress: Option<String> = r.try_get("progress")?;
                        let progress = progress.map(|p| serde_json::from_str::<Progress>(&p)).transpose()?;
                        Some(CurrentJob {
                            run,
                            run_order: r.try_get::<i64, _>("run_order")? as u32,
                            campaign: parse_uuid(&campaign)?,
                            campaign_name: r.try_get("campaign_name")?,
                            started_at: r.try_get("started_at")?,
                            fraction: progress.map(|p| p.fraction),
                        })
                    }
                    _ => None,
                };
                Ok(WorkerView {
                    id: parse_uuid(&id)?,
                    name: r.try_get("name")?,
                    first_seen: r.try_get("first_seen")?,
                    last_seen: r.try_get("last_seen")?,
                    current_run: current,
                    current_job,
                    runs_done: done,
                    mean_run_s: (done > 0).then(|| seconds / done as f64),
                })
            })
            .collect()
    }
}
