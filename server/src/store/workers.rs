//! Workers as the queue has seen them.

use super::{Result, Store, parse_uuid};
use sqlx::{Row, SqliteConnection};
use uuid::Uuid;
use wire::WorkerView;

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
    /// Every worker, most recently seen first.
    pub async fn workers(&self) -> Result<Vec<WorkerView>> {
        let rows = sqlx::query(
            "SELECT id, name, last_seen, current_run, runs_done, run_seconds FROM workers ORDER BY last_seen DESC",
        )
        .fetch_all(&self.pool)
        .await?;
        rows.iter()
            .map(|r| {
                let id: String = r.try_get("id")?;
                let current: Option<String> = r.try_get("current_run")?;
                let done = r.try_get::<i64, _>("runs_done")? as u32;
                let seconds: f64 = r.try_get("run_seconds")?;
                Ok(WorkerView {
                    id: parse_uuid(&id)?,
                    name: r.try_get("name")?,
                    last_seen: r.try_get("last_seen")?,
                    current_run: current.map(|c| parse_uuid(&c)).transpose()?,
                    runs_done: done,
                    mean_run_s: (done > 0).then(|| seconds / done as f64),
                })
            })
            .collect()
    }
}
