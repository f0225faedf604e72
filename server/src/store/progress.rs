//! The time series of each run's current attempt, from the progress reports that come with the
//! heartbeats: what the run page charts (kinetic energy and the angle estimate against simulated
//! time).

use super::{Result, Store};
use sqlx::{Row, SqliteConnection};
use uuid::Uuid;
use wire::{Progress, ProgressSample};

/// Most points kept per run. Past it the series is thinned to every other point (the first and
/// the latest kept), so a run of hours keeps its whole history at a coarser step and the table
/// stays small: 1,000 points draw as a smooth line at any chart width a page has.
pub const MAX_SAMPLES_PER_RUN: i64 = 1000;

/// Appends a heartbeat's reports to the series of `attempt`, in the caller's transaction. A
/// worker that sends no reports of its own adds its latest values, once each.
pub(super) async fn record(conn: &mut SqliteConnection, run: Uuid, attempt: u32, p: &Progress) -> Result<()> {
    let mut points = p.samples.clone();
    if points.is_empty() {
        let last: Option<f64> = sqlx::query_scalar(
            "SELECT sim_time_s FROM progress_samples WHERE run_id = ? AND attempt = ? ORDER BY id DESC LIMIT 1",
        )
        .bind(run.to_string())
        .bind(attempt as i64)
        .fetch_optional(&mut *conn)
        .await?;
        // Before the trial's first report a heartbeat carries zeros: no point of the series.
        let reported = p.sim_time_s > 0.0 || p.kinetic_energy_j > 0.0;
        if reported && last.is_none_or(|t| p.sim_time_s > t) {
            points.push(p.sample());
        }
    }
    for s in &points {
        sqlx::query(
            "INSERT INTO progress_samples (run_id, attempt, fraction, sim_time_s, kinetic_energy_j, angle_deg, elapsed_s)
             VALUES (?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(run.to_string())
        .bind(attempt as i64)
        .bind(s.fraction)
        .bind(s.sim_time_s)
        .bind(s.kinetic_energy_j)
        .bind(s.angle_deg)
        .bind(s.elapsed_s)
        .execute(&mut *conn)
        .await?;
    }
    if points.is_empty() {
        return Ok(());
    }
    let n: i64 = sqlx::query_scalar("SELECT count(*) FROM progress_samples WHERE run_id = ? AND attempt = ?")
        .bind(run.to_string())
        .bind(attempt as i64)
        .fetch_one(&mut *conn)
        .await?;
    if n > MAX_SAMPLES_PER_RUN {
        sqlx::query(
            "DELETE FROM progress_samples WHERE id IN (
                 SELECT id FROM (SELECT id, row_number() OVER (ORDER BY id) AS k, count(*) OVER () AS n
                                 FROM progress_samples WHERE run_id = ? AND attempt = ?)
                 WHERE k % 2 = 0 AND k < n)",
        )
        .bind(run.to_string())
        .bind(attempt as i64)
        .execute(&mut *conn)
        .await?;
    }
    Ok(())
}

/// Forgets the series of a run's earlier attempts (a new attempt starts its own).
pub(super) async fn forget_before(conn: &mut SqliteConnection, run: Uuid, attempt: u32) -> Result<()> {
    sqlx::query("DELETE FROM progress_samples WHERE run_id = ? AND attempt < ?")
        .bind(run.to_string())
        .bind(attempt as i64)
        .execute(conn)
        .await?;
    Ok(())
}

impl Store {
    /// The time series of a run's current (or last) attempt, oldest first.
    pub async fn progress_history(&self, run: Uuid) -> Result<Vec<ProgressSample>> {
        self.run(run).await?;
        let rows = sqlx::query(
            "SELECT fraction, sim_time_s, kinetic_energy_j, angle_deg, elapsed_s FROM progress_samples
             WHERE run_id = ? AND attempt = (SELECT attempt FROM runs WHERE id = ?) ORDER BY id",
        )
        .bind(run.to_string())
        .bind(run.to_string())
        .fetch_all(&self.pool)
        .await?;
        rows.iter()
            .map(|r| {
                Ok(ProgressSample {
                    fraction: r.try_get("fraction")?,
                    sim_time_s: r.try_get("sim_time_s")?,
                    kinetic_energy_j: r.try_get("kinetic_energy_j")?,
                    angle_deg: r.try_get("angle_deg")?,
                    elapsed_s: r.try_get("elapsed_s")?,
                })
            })
            .collect()
    }
}
