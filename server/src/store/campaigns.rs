//! Campaigns and their run points.

use super::{Result, Store, StoreError, events, now, parse_uuid};
use serde_json::Value;
use sqlx::Row;
use sqlx::sqlite::SqliteRow;
use std::collections::BTreeMap;
use uuid::Uuid;
use wire::{CampaignSpec, CampaignState, CampaignView, Progress, RunCounts, RunState, RunView};

/// A campaign to store, with every run point.
#[derive(Debug, Clone)]
pub struct NewCampaign {
    /// Its spec, `fixed` completed from any `fixed_from`.
    pub spec: CampaignSpec,
    /// The campaign whose optimum gave the fixed parameters.
    pub stage_of: Option<Uuid>,
    /// The campaign whose solution this one verifies, and the solution's rank.
    pub verifies: Option<(Uuid, usize)>,
    /// The runs, in run order.
    pub runs: Vec<NewRun>,
}

/// One run point.
#[derive(Debug, Clone, PartialEq)]
pub struct NewRun {
    /// From 1.
    pub run_order: u32,
    /// From 1.
    pub std_order: u32,
    /// `edge`, `center`, … (see [`wire::RunView::point_type`]).
    pub point_type: String,
    /// The factors' natural values.
    pub factors: BTreeMap<String, f64>,
    /// Every parameter the run sets (fixed and factors).
    pub parameters: BTreeMap<String, f64>,
    /// Seed.
    pub seed: u64,
}

const RUN_COLUMNS: &str = "id, campaign_id, run_order, std_order, point_type, factors, seed, state, attempt, \
     worker_name, started_at, finished_at, progress, response, error, wall_time_s, \
     (SELECT group_concat(name, char(31)) FROM (SELECT name FROM files f WHERE f.run_id = runs.id ORDER BY name)) AS files";

impl Store {
    /// Stores a campaign and all its runs in one transaction, each run a queued job.
    pub async fn create_campaign(&self, new: NewCampaign) -> Result<CampaignView> {
        let id = Uuid::now_v7();
        let at = now();
        let mut tx = self.write().await?;
        sqlx::query(
            "INSERT INTO campaigns (id, name, trial, preset, spec, state, stage_of, verifies, verify_rank, created_at)
             VALUES (?, ?, ?, ?, ?, 'running', ?, ?, ?, ?)",
        )
        .bind(id.to_string())
        .bind(&new.spec.name)
        .bind(&new.spec.trial)
        .bind(&new.spec.preset)
        .bind(serde_json::to_string(&new.spec)?)
        .bind(new.stage_of.map(|u| u.to_string()))
        .bind(new.verifies.map(|v| v.0.to_string()))
        .bind(new.verifies.map(|v| v.1 as i64))
        .bind(at)
        .execute(&mut *tx)
        .await?;
        for r in &new.runs {
            sqlx::query(
                "INSERT INTO runs (id, campaign_id, run_order, std_order, point_type, factors, parameters, seed, state)
                 VALUES (?, ?, ?, ?, ?, ?, ?, ?, 'queued')",
            )
            .bind(Uuid::now_v7().to_string())
            .bind(id.to_string())
            .bind(r.run_order as i64)
            .bind(r.std_order as i64)
            .bind(&r.point_type)
            .bind(serde_json::to_string(&r.factors)?)
            .bind(serde_json::to_string(&r.parameters)?)
            .bind(r.seed as i64)
            .execute(&mut *tx)
            .await?;
        }
        events::insert(&mut tx, "campaign", id, None, &serde_json::json!({"state": "running", "runs": new.runs.len()}))
            .await?;
        tx.commit().await?;
        self.campaign(id).await
    }

    /// One campaign with its run counts.
    pub async fn campaign(&self, id: Uuid) -> Result<CampaignView> {
        let row = sqlx::query(&format!("{CAMPAIGN_SELECT} WHERE c.id = ?"))
            .bind(id.to_string())
            .fetch_optional(&self.pool)
            .await?
            .ok_or_else(|| StoreError::NotFound(format!("campaign {id}")))?;
        campaign_view(&row)
    }

    /// All campaigns, newest first.
    pub async fn campaigns(&self) -> Result<Vec<CampaignView>> {
        let rows = sqlx::query(&format!("{CAMPAIGN_SELECT} ORDER BY c.id DESC")).fetch_all(&self.pool).await?;
        rows.iter().map(campaign_view).collect()
    }

    /// A campaign's runs in run order.
    pub async fn runs(&self, campaign: Uuid) -> Result<Vec<RunView>> {
        self.campaign(campaign).await?;
        let rows = sqlx::query(&format!("SELECT {RUN_COLUMNS} FROM runs WHERE campaign_id = ? ORDER BY run_order"))
            .bind(campaign.to_string())
            .fetch_all(&self.pool)
            .await?;
        rows.iter().map(run_view).collect()
    }

    /// One run.
    pub async fn run(&self, id: Uuid) -> Result<RunView> {
        let row = sqlx::query(&format!("SELECT {RUN_COLUMNS} FROM runs WHERE id = ?"))
            .bind(id.to_string())
            .fetch_optional(&self.pool)
            .await?
            .ok_or_else(|| StoreError::NotFound(format!("run {id}")))?;
        run_view(&row)
    }

    /// The full trial reports of a campaign's finished runs, in run order, with their views.
    pub async fn reports(&self, campaign: Uuid) -> Result<Vec<(RunView, Value)>> {
        let runs = self.runs(campaign).await?;
        let rows = sqlx::query("SELECT id, report FROM runs WHERE campaign_id = ? AND report IS NOT NULL")
            .bind(campaign.to_string())
            .fetch_all(&self.pool)
            .await?;
        let mut by_id = BTreeMap::new();
        for row in rows {
            let id: String = row.try_get("id")?;
            let report: String = row.try_get("report")?;
            by_id.insert(id, serde_json::from_str::<Value>(&report)?);
        }
        Ok(runs.into_iter().filter_map(|r| by_id.remove(&r.id.to_string()).map(|rep| (r, rep))).collect())
    }

    /// The trial's full report of a finished run (`None` before it finished).
    pub async fn run_report(&self, id: Uuid) -> Result<Option<Value>> {
        let text: Option<Option<String>> = sqlx::query_scalar("SELECT report FROM runs WHERE id = ?")
            .bind(id.to_string())
            .fetch_optional(&self.pool)
            .await?;
        let text = text.ok_or_else(|| StoreError::NotFound(format!("run {id}")))?;
        Ok(text.map(|t| serde_json::from_str(&t)).transpose()?)
    }

    /// Cancels a running campaign: queued runs are cancelled now, running ones at their next
    /// heartbeat.
    pub async fn cancel_campaign(&self, id: Uuid) -> Result<CampaignView> {
        let mut tx = self.write().await?;
        let state: Option<String> = sqlx::query_scalar("SELECT state FROM campaigns WHERE id = ?")
            .bind(id.to_string())
            .fetch_optional(&mut *tx)
            .await?;
        match state.as_deref() {
            None => return Err(StoreError::NotFound(format!("campaign {id}"))),
            Some("running") => {}
            Some(other) => return Err(StoreError::State(format!("campaign {id} is {other}, not running"))),
        }
        let at = now();
        sqlx::query("UPDATE campaigns SET state = 'cancelled', finished_at = ? WHERE id = ?")
            .bind(at)
            .bind(id.to_string())
            .execute(&mut *tx)
            .await?;
        sqlx::query("UPDATE runs SET state = 'cancelled', finished_at = ? WHERE campaign_id = ? AND state = 'queued'")
            .bind(at)
            .bind(id.to_string())
            .execute(&mut *tx)
            .await?;
        events::insert(&mut tx, "campaign", id, None, &serde_json::json!({"state": "cancelled"})).await?;
        tx.commit().await?;
        self.campaign(id).await
    }

    /// Deletes a campaign with its runs, files and events.
    pub async fn delete_campaign(&self, id: Uuid) -> Result<()> {
        let mut tx = self.write().await?;
        let n = sqlx::query("DELETE FROM campaigns WHERE id = ?").bind(id.to_string()).execute(&mut *tx).await?;
        if n.rows_affected() == 0 {
            return Err(StoreError::NotFound(format!("campaign {id}")));
        }
        sqlx::query("DELETE FROM events WHERE campaign_id = ?").bind(id.to_string()).execute(&mut *tx).await?;
        tx.commit().await?;
        Ok(())
    }

    /// Stores a campaign's analysis (the fit, or why there is none).
    pub async fn set_analysis(&self, id: Uuid, analysis: &Value) -> Result<()> {
        let mut tx = self.write().await?;
        sqlx::query("UPDATE campaigns SET analysis = ? WHERE id = ?")
            .bind(serde_json::to_string(analysis)?)
            .bind(id.to_string())
            .execute(&mut *tx)
            .await?;
        events::insert(&mut tx, "analysis", id, None, &serde_json::json!({"analysed": true})).await?;
        tx.commit().await?;
        Ok(())
    }

    /// A campaign's stored analysis.
    pub async fn analysis(&self, id: Uuid) -> Result<Option<Value>> {
        let text: Option<Option<String>> = sqlx::query_scalar("SELECT analysis FROM campaigns WHERE id = ?")
            .bind(id.to_string())
            .fetch_optional(&self.pool)
            .await?;
        let text = text.ok_or_else(|| StoreError::NotFound(format!("campaign {id}")))?;
        Ok(text.map(|t| serde_json::from_str(&t)).transpose()?)
    }

    /// Stores the optimum found for a campaign and the rank chosen from it.
    pub async fn set_optimum(&self, id: Uuid, optimum: &Value, chosen_rank: usize) -> Result<()> {
        let n = sqlx::query("UPDATE campaigns SET optimum = ?, chosen_rank = ? WHERE id = ?")
            .bind(serde_json::to_string(optimum)?)
            .bind(chosen_rank as i64)
            .bind(id.to_string())
            .execute(&self.pool)
            .await?;
        if n.rows_affected() == 0 {
            return Err(StoreError::NotFound(format!("campaign {id}")));
        }
        Ok(())
    }

    /// A campaign's stored optimum and chosen rank.
    pub async fn optimum(&self, id: Uuid) -> Result<Option<(Value, usize)>> {
        let row = sqlx::query("SELECT optimum, chosen_rank FROM campaigns WHERE id = ?")
            .bind(id.to_string())
            .fetch_optional(&self.pool)
            .await?
            .ok_or_else(|| StoreError::NotFound(format!("campaign {id}")))?;
        let text: Option<String> = row.try_get("optimum")?;
        let rank: Option<i64> = row.try_get("chosen_rank")?;
        Ok(match text {
            Some(t) => Some((serde_json::from_str(&t)?, rank.unwrap_or(1) as usize)),
            None => None,
        })
    }

    /// Verification campaigns of a campaign, with the rank each verifies.
    pub async fn verifications(&self, id: Uuid) -> Result<Vec<(Uuid, usize)>> {
        let rows = sqlx::query("SELECT id, verify_rank FROM campaigns WHERE verifies = ? ORDER BY id")
            .bind(id.to_string())
            .fetch_all(&self.pool)
            .await?;
        rows.iter()
            .map(|r| {
                let id: String = r.try_get("id")?;
                let rank: Option<i64> = r.try_get("verify_rank")?;
                Ok((parse_uuid(&id)?, rank.unwrap_or(1) as usize))
            })
            .collect()
    }
}

const CAMPAIGN_SELECT: &str = "SELECT c.id, c.name, c.spec, c.state, c.stage_of, c.verifies, c.created_at, c.finished_at,
        c.analysis IS NOT NULL AS analysed, CASE WHEN c.optimum IS NULL THEN NULL ELSE c.chosen_rank END AS chosen_rank,
        (SELECT count(*) FROM runs r WHERE r.campaign_id = c.id AND r.state = 'queued') AS n_queued,
        (SELECT count(*) FROM runs r WHERE r.campaign_id = c.id AND r.state = 'running') AS n_running,
        (SELECT count(*) FROM runs r WHERE r.campaign_id = c.id AND r.state = 'done') AS n_done,
        (SELECT count(*) FROM runs r WHERE r.campaign_id = c.id AND r.state = 'failed') AS n_failed,
        (SELECT count(*) FROM runs r WHERE r.campaign_id = c.id AND r.state = 'cancelled') AS n_cancelled,
        (SELECT avg(r.finished_at - r.started_at) FROM runs r WHERE r.campaign_id = c.id AND r.state = 'done') AS mean_s,
        (SELECT count(DISTINCT r.worker_id) FROM runs r WHERE r.campaign_id = c.id AND r.state = 'running') AS n_workers
     FROM campaigns c";

fn campaign_view(row: &SqliteRow) -> Result<CampaignView> {
    let id: String = row.try_get("id")?;
    let spec: String = row.try_get("spec")?;
    let state: String = row.try_get("state")?;
    let count = |c: &str| -> Result<u32> { Ok(row.try_get::<i64, _>(c)? as u32) };
    let counts = RunCounts {
        queued: count("n_queued")?,
        running: count("n_running")?,
        done: count("n_done")?,
        failed: count("n_failed")?,
        cancelled: count("n_cancelled")?,
        total: 0,
    };
    let counts =
        RunCounts { total: counts.queued + counts.running + counts.done + counts.failed + counts.cancelled, ..counts };
    let mean: Option<f64> = row.try_get("mean_s")?;
    let workers = count("n_workers")?.max(1);
    let left = counts.queued + counts.running;
    let eta_s = mean.filter(|_| left > 0).map(|m| m * left as f64 / workers as f64);
    let opt_uuid = |c: &str| -> Result<Option<Uuid>> {
        let s: Option<String> = row.try_get(c)?;
        s.map(|s| parse_uuid(&s)).transpose()
    };
    Ok(CampaignView {
        id: parse_uuid(&id)?,
        name: row.try_get("name")?,
        state: CampaignState::parse(&state).ok_or_else(|| StoreError::State(format!("stored state {state:?}")))?,
        spec: serde_json::from_str(&spec)?,
        counts,
        stage_of: opt_uuid("stage_of")?,
        verifies: opt_uuid("verifies")?,
        created_at: row.try_get("created_at")?,
        finished_at: row.try_get("finished_at")?,
        eta_s,
        analysed: row.try_get("analysed")?,
        chosen_rank: row.try_get::<Option<i64>, _>("chosen_rank")?.map(|r| r as usize),
    })
}

fn run_view(row: &SqliteRow) -> Result<RunView> {
    let id: String = row.try_get("id")?;
    let campaign: String = row.try_get("campaign_id")?;
    let factors: String = row.try_get("factors")?;
    let state: String = row.try_get("state")?;
    let progress: Option<String> = row.try_get("progress")?;
    let files: Option<String> = row.try_get("files")?;
    let started_at: Option<f64> = row.try_get("started_at")?;
    Ok(RunView {
        id: parse_uuid(&id)?,
        campaign_id: parse_uuid(&campaign)?,
        run_order: row.try_get::<i64, _>("run_order")? as u32,
        std_order: row.try_get::<i64, _>("std_order")? as u32,
        point_type: row.try_get("point_type")?,
        factors: serde_json::from_str(&factors)?,
        seed: row.try_get::<i64, _>("seed")? as u64,
        state: RunState::parse(&state).ok_or_else(|| StoreError::State(format!("stored state {state:?}")))?,
        attempt: row.try_get::<i64, _>("attempt")? as u32,
        worker: row.try_get("worker_name")?,
        started_at,
        finished_at: row.try_get("finished_at")?,
        progress: progress.map(|p| serde_json::from_str::<Progress>(&p)).transpose()?,
        response: row.try_get("response")?,
        error: row.try_get("error")?,
        wall_time_s: row.try_get("wall_time_s")?,
        files: files.map(|f| f.split('\u{1f}').map(str::to_string).collect()).unwrap_or_default(),
    })
}
