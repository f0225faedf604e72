//! The event log that Server-Sent Events stream from: every state change and heartbeat, in order.

use super::{Result, Store, now, parse_uuid};
use serde_json::Value;
use sqlx::{Row, SqliteConnection};
use uuid::Uuid;
use wire::Event;

/// Appends an event in the caller's transaction, so it is stored exactly when the change is.
pub(super) async fn insert(
    conn: &mut SqliteConnection,
    kind: &str,
    campaign: Uuid,
    run: Option<Uuid>,
    data: &Value,
) -> Result<i64> {
    let id = sqlx::query("INSERT INTO events (at, kind, campaign_id, run_id, data) VALUES (?, ?, ?, ?, ?)")
        .bind(now())
        .bind(kind)
        .bind(campaign.to_string())
        .bind(run.map(|r| r.to_string()))
        .bind(serde_json::to_string(data)?)
        .execute(conn)
        .await?
        .last_insert_rowid();
    Ok(id)
}

impl Store {
    /// Events after `after` (an event id; 0 for all), oldest first, at most `limit`, optionally
    /// of one campaign.
    pub async fn events_since(&self, after: i64, campaign: Option<Uuid>, limit: u32) -> Result<Vec<Event>> {
        let rows = sqlx::query(
            "SELECT id, at, kind, campaign_id, run_id, data FROM events
             WHERE id > ? AND (? IS NULL OR campaign_id = ?) ORDER BY id LIMIT ?",
        )
        .bind(after)
        .bind(campaign.map(|c| c.to_string()))
        .bind(campaign.map(|c| c.to_string()))
        .bind(limit as i64)
        .fetch_all(&self.pool)
        .await?;
        rows.iter()
            .map(|r| {
                let campaign: String = r.try_get("campaign_id")?;
                let run: Option<String> = r.try_get("run_id")?;
                let data: String = r.try_get("data")?;
                Ok(Event {
                    id: r.try_get("id")?,
                    at: r.try_get("at")?,
                    kind: r.try_get("kind")?,
                    campaign_id: parse_uuid(&campaign)?,
                    run_id: run.map(|r| parse_uuid(&r)).transpose()?,
                    data: serde_json::from_str(&data)?,
                })
            })
            .collect()
    }

    /// The newest event id (0 when there is none): where a fresh stream starts.
    pub async fn last_event_id(&self) -> Result<i64> {
        Ok(sqlx::query_scalar::<_, Option<i64>>("SELECT max(id) FROM events").fetch_one(&self.pool).await?.unwrap_or(0))
    }
}
