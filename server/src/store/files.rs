//! Files a worker uploads with a run (its picture, result and compressed final snapshot).

use super::{Result, Store, StoreError};
use uuid::Uuid;

impl Store {
    /// Stores a file of a run, fenced by the lease: only the attempt that holds the run may.
    pub async fn put_file(&self, run: Uuid, attempt: u32, name: &str, content: &[u8]) -> Result<()> {
        let mut tx = self.write().await?;
        let row: Option<(String, i64)> = sqlx::query_as("SELECT state, attempt FROM runs WHERE id = ?")
            .bind(run.to_string())
            .fetch_optional(&mut *tx)
            .await?;
        match row {
            None => return Err(StoreError::NotFound(format!("run {run}"))),
            Some((state, a)) if state != "running" || a != attempt as i64 => {
                return Err(StoreError::Conflict(format!(
                    "run {run} is {state} at attempt {a}; attempt {attempt} no longer holds it"
                )));
            }
            Some(_) => {}
        }
        sqlx::query(
            "INSERT INTO files (run_id, name, attempt, content) VALUES (?, ?, ?, ?)
             ON CONFLICT (run_id, name) DO UPDATE SET attempt = excluded.attempt, content = excluded.content",
        )
        .bind(run.to_string())
        .bind(name)
        .bind(attempt as i64)
        .bind(content)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(())
    }

    /// A run's file.
    pub async fn file(&self, run: Uuid, name: &str) -> Result<Vec<u8>> {
        sqlx::query_scalar("SELECT content FROM files WHERE run_id = ? AND name = ?")
            .bind(run.to_string())
            .bind(name)
            .fetch_optional(&self.pool)
            .await?
            .ok_or_else(|| StoreError::NotFound(format!("file {name} of run {run}")))
    }
}
