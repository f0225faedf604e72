//! The SQLite storage layer: campaigns and their runs, the job queue, workers, tokens, events and
//! files. Every write that reads before it writes runs in `BEGIN IMMEDIATE`, so concurrent
//! claims serialise on SQLite's single writer instead of failing on a stale snapshot.

mod campaigns;
mod events;
mod files;
mod progress;
mod queue;
mod tokens;
mod workers;

pub use campaigns::{NewCampaign, NewRun};
pub use progress::MAX_SAMPLES_PER_RUN;
pub use queue::{ClaimOutcome, Finished, QueuePolicy};

use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use sqlx::{Sqlite, SqlitePool, Transaction};
use std::path::Path;
use std::str::FromStr;
use std::time::Duration;
use thiserror::Error;

/// Why a storage call failed.
#[derive(Debug, Error)]
pub enum StoreError {
    /// Nothing with this id.
    #[error("{0} not found")]
    NotFound(String),
    /// The write is fenced out: the lease passed to another attempt or the run is over.
    #[error("conflict: {0}")]
    Conflict(String),
    /// The request cannot be honoured in the current state (cancel a finished campaign).
    #[error("{0}")]
    State(String),
    /// The database failed.
    #[error("database: {0}")]
    Db(#[from] sqlx::Error),
    /// A migration failed.
    #[error("migration: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    /// A stored JSON column did not parse (a bug or a hand-edited database).
    #[error("stored JSON: {0}")]
    Json(#[from] serde_json::Error),
}

/// Storage result.
pub type Result<T> = std::result::Result<T, StoreError>;

/// The database.
#[derive(Debug, Clone)]
pub struct Store {
    pool: SqlitePool,
}

/// How long a connection waits for SQLite's write lock before giving up, s. Claims hold it for
/// well under a millisecond; 30 s rides out a slow disk or a large campaign insert.
pub const BUSY_TIMEOUT_S: u64 = 30;

/// Now, Unix seconds.
pub fn now() -> f64 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs_f64()).unwrap_or(0.0)
}

impl Store {
    /// Opens (creating if needed) the database file and applies the migrations. Every connection
    /// runs in WAL mode with foreign keys on and the busy timeout set.
    pub async fn open(path: &Path) -> Result<Store> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| StoreError::Db(sqlx::Error::Io(e)))?;
        }
        let url = format!("sqlite://{}", path.display());
        let options = SqliteConnectOptions::from_str(&url)?
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Normal)
            .foreign_keys(true)
            .busy_timeout(Duration::from_secs(BUSY_TIMEOUT_S));
        let pool = SqlitePoolOptions::new().max_connections(8).connect_with(options).await?;
        sqlx::migrate!("../migrations").run(&pool).await?;
        Ok(Store { pool })
    }

    /// The connection pool (for health checks).
    pub fn pool(&self) -> &SqlitePool {
        &self.pool
    }

    /// A write transaction that holds the write lock from its first statement.
    ///
    /// The `BEGIN IMMEDIATE` runs in a task of its own, so that it is never cancelled halfway.
    /// sqlx 0.8's SQLite `begin` is not cancel-safe. After a custom `BEGIN` has run, it waits
    /// for the connection again to check that a transaction is open, and only then makes the
    /// `Transaction` whose drop rolls it back. A future dropped in between leaves its connection
    /// inside a transaction that nothing ends. Requests are dropped so whenever a client gives
    /// up (a worker's 30 s timeout, a browser leaving a page), and more often the longer writers
    /// queue for the lock. The connection then holds the write lock for good: every later write
    /// fails with "database is locked", and a `begin` on that connection fails with "attempted
    /// to call begin_with at non-zero transaction depth". In a task the `BEGIN` runs to its end.
    /// If nobody is left to take the transaction, it is dropped and rolled back like any other.
    async fn write(&self) -> Result<Transaction<'static, Sqlite>> {
        let pool = self.pool.clone();
        let begin = tokio::spawn(async move { pool.begin_with("BEGIN IMMEDIATE").await });
        match begin.await {
            Ok(tx) => Ok(tx?),
            Err(e) => {
                Err(StoreError::Db(sqlx::Error::Protocol(format!("the task beginning a transaction failed: {e}"))))
            }
        }
    }
}

fn parse_uuid(s: &str) -> Result<uuid::Uuid> {
    uuid::Uuid::parse_str(s).map_err(|e| StoreError::State(format!("stored id {s:?}: {e}")))
}

#[cfg(test)]
mod tests;
