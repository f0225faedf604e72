use super::*;
use std::collections::BTreeMap;
use uuid::Uuid;
use wire::{CampaignSpec, DesignSpec, Progress, Role, RunState};

async fn temp_store() -> (tempfile::TempDir, Store) {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(&dir.path().join("demcal.sqlite")).await.unwrap();
    (dir, store)
}

fn spec(n: usize) -> NewCampaign {
    let spec = CampaignSpec {
        name: "test".into(),
        trial: "repose".into(),
        preset: "tiny".into(),
        fixed: BTreeMap::new(),
        fixed_from: None,
        factors: vec![],
        design: DesignSpec::Verification { seeds: n as u32 },
        replicates: 1,
        seed: 1,
        targets: vec![],
    };
    let runs = (0..n)
        .map(|k| NewRun {
            run_order: k as u32 + 1,
            std_order: k as u32 + 1,
            point_type: "replicate".into(),
            factors: BTreeMap::new(),
            parameters: BTreeMap::from([("soil_soil.surface_energy".to_string(), 0.2)]),
            seed: k as u64 + 1,
        })
        .collect();
    NewCampaign { spec, stage_of: None, verifies: None, runs }
}

fn job(c: ClaimOutcome) -> wire::Job {
    match c {
        ClaimOutcome::Job(j) => *j,
        ClaimOutcome::Empty => panic!("expected a job"),
    }
}

fn report(response: f64) -> serde_json::Value {
    serde_json::json!({"response": response, "error": null, "run": {"wall_time_s": 1.5}})
}

fn progress(attempt: u32) -> Progress {
    Progress { attempt, fraction: 0.5, sim_time_s: 1.0, kinetic_energy_j: 1e-3, angle_deg: Some(30.0), elapsed_s: 2.0 }
}

#[tokio::test]
async fn each_run_is_leased_once_then_the_queue_is_empty() {
    let (_d, store) = temp_store().await;
    let c = store.create_campaign(spec(3)).await.unwrap();
    assert_eq!(c.counts.queued, 3);
    let policy = QueuePolicy::default();
    let w = Uuid::now_v7();
    let mut seen = Vec::new();
    for _ in 0..3 {
        let j = job(store.claim(w, "w", &policy).await.unwrap());
        assert_eq!(j.attempt, 1);
        assert_eq!(j.trial, "repose");
        assert_eq!(j.parameters["soil_soil.surface_energy"], 0.2);
        seen.push(j.run_id);
    }
    seen.sort();
    seen.dedup();
    assert_eq!(seen.len(), 3, "three distinct runs");
    assert_eq!(store.claim(w, "w", &policy).await.unwrap(), ClaimOutcome::Empty);
    assert_eq!(store.campaign(c.id).await.unwrap().counts.running, 3);
}

#[tokio::test]
async fn an_expired_lease_is_reclaimed_and_the_late_result_refused() {
    let (_d, store) = temp_store().await;
    let c = store.create_campaign(spec(1)).await.unwrap();
    let policy = QueuePolicy { lease_s: 0.05, ..QueuePolicy::default() };
    let first = job(store.claim(Uuid::now_v7(), "a", &policy).await.unwrap());
    tokio::time::sleep(std::time::Duration::from_millis(120)).await;
    let second = job(store.claim(Uuid::now_v7(), "b", &policy).await.unwrap());
    assert_eq!(second.run_id, first.run_id);
    assert_eq!(second.attempt, 2);
    let late = store.complete(first.run_id, first.attempt, &report(1.0)).await;
    assert!(matches!(late, Err(StoreError::Conflict(_))), "{late:?}");
    assert!(matches!(store.heartbeat(first.run_id, &progress(1), &policy).await, Err(StoreError::Conflict(_))));
    let done = store.complete(second.run_id, second.attempt, &report(2.0)).await.unwrap();
    assert_eq!(done, Finished::Campaign(c.id));
    let run = store.run(first.run_id).await.unwrap();
    assert_eq!((run.state, run.response, run.worker.as_deref()), (RunState::Done, Some(2.0), Some("b")));
    // Completing again with the holding attempt changes nothing and is not an error.
    assert_eq!(store.complete(second.run_id, second.attempt, &report(3.0)).await.unwrap(), Finished::No);
    assert_eq!(store.run(first.run_id).await.unwrap().response, Some(2.0));
}

#[tokio::test]
async fn a_retryable_failure_waits_its_backoff_and_fails_for_good_after_max_attempts() {
    let (_d, store) = temp_store().await;
    let c = store.create_campaign(spec(1)).await.unwrap();
    let policy = QueuePolicy { backoff_s: 0.2, max_attempts: 2, ..QueuePolicy::default() };
    let w = Uuid::now_v7();
    let j = job(store.claim(w, "w", &policy).await.unwrap());
    assert_eq!(store.fail(j.run_id, j.attempt, "disk full", true, &policy).await.unwrap(), Finished::No);
    assert_eq!(store.claim(w, "w", &policy).await.unwrap(), ClaimOutcome::Empty, "still backing off");
    tokio::time::sleep(std::time::Duration::from_millis(250)).await;
    let j = job(store.claim(w, "w", &policy).await.unwrap());
    assert_eq!(j.attempt, 2);
    let over = store.fail(j.run_id, j.attempt, "disk full again", true, &policy).await.unwrap();
    assert_eq!(over, Finished::Campaign(c.id));
    let run = store.run(j.run_id).await.unwrap();
    assert_eq!(run.state, RunState::Failed);
    assert_eq!(run.error.as_deref(), Some("disk full again"));
    assert_eq!(store.campaign(c.id).await.unwrap().state, wire::CampaignState::Failed);
    store.retry(j.run_id).await.unwrap();
    assert_eq!(store.campaign(c.id).await.unwrap().state, wire::CampaignState::Running);
    assert_eq!(job(store.claim(w, "w", &policy).await.unwrap()).attempt, 3);
}

#[tokio::test]
async fn a_cancelled_campaign_stops_its_running_jobs_at_the_next_heartbeat() {
    let (_d, store) = temp_store().await;
    let c = store.create_campaign(spec(2)).await.unwrap();
    let policy = QueuePolicy::default();
    let j = job(store.claim(Uuid::now_v7(), "w", &policy).await.unwrap());
    assert!(store.heartbeat(j.run_id, &progress(j.attempt), &policy).await.unwrap().proceed);
    let cancelled = store.cancel_campaign(c.id).await.unwrap();
    assert_eq!((cancelled.counts.cancelled, cancelled.counts.running), (1, 1));
    assert!(!store.heartbeat(j.run_id, &progress(j.attempt), &policy).await.unwrap().proceed);
    assert_eq!(store.run(j.run_id).await.unwrap().state, RunState::Cancelled);
    assert_eq!(store.claim(Uuid::now_v7(), "w", &policy).await.unwrap(), ClaimOutcome::Empty);
    assert!(matches!(store.cancel_campaign(c.id).await, Err(StoreError::State(_))));
}

#[tokio::test]
async fn tokens_are_stored_hashed_and_know_their_role() {
    let (dir, store) = temp_store().await;
    let (_, token) = store.create_token(Role::Worker, Some("node 1")).await.unwrap();
    assert!(token.starts_with("dmc_") && token.len() > 60);
    assert_eq!(store.token_role(&token).await.unwrap(), Some(Role::Worker));
    assert_eq!(store.token_role("dmc_guess").await.unwrap(), None);
    drop(store);
    let bytes = std::fs::read(dir.path().join("demcal.sqlite")).unwrap();
    let wal = std::fs::read(dir.path().join("demcal.sqlite-wal")).unwrap_or_default();
    let needle = &token.as_bytes()[4..];
    assert!(!bytes.windows(needle.len()).chain(wal.windows(needle.len())).any(|w| w == needle), "plain token stored");
}

#[tokio::test]
async fn a_reopened_database_keeps_campaigns_runs_and_events() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("demcal.sqlite");
    let id = {
        let store = Store::open(&path).await.unwrap();
        let c = store.create_campaign(spec(2)).await.unwrap();
        let j = job(store.claim(Uuid::now_v7(), "w", &QueuePolicy::default()).await.unwrap());
        store.complete(j.run_id, j.attempt, &report(31.5)).await.unwrap();
        c.id
    };
    let store = Store::open(&path).await.unwrap();
    let c = store.campaign(id).await.unwrap();
    assert_eq!((c.counts.done, c.counts.queued), (1, 1));
    let events = store.events_since(0, Some(id), 100).await.unwrap();
    let kinds: Vec<&str> = events.iter().map(|e| e.kind.as_str()).collect();
    assert_eq!(kinds, ["campaign", "run", "run"]);
    assert!(events.windows(2).all(|w| w[0].id < w[1].id));
    let runs = store.runs(id).await.unwrap();
    assert_eq!(runs.iter().filter(|r| r.response == Some(31.5)).count(), 1);
}
