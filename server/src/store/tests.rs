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
    Progress {
        attempt,
        fraction: 0.5,
        sim_time_s: 1.0,
        kinetic_energy_j: 1e-3,
        angle_deg: Some(30.0),
        elapsed_s: 2.0,
        samples: Vec::new(),
    }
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

fn progress_at(attempt: u32, t: f64, samples: &[f64]) -> Progress {
    let sample = |t: f64| wire::ProgressSample {
        fraction: t / 10.0,
        sim_time_s: t,
        kinetic_energy_j: 1e-3 / (1.0 + t),
        angle_deg: (t > 1.0).then_some(30.0 + t),
        elapsed_s: 2.0 * t,
    };
    Progress {
        attempt,
        fraction: t / 10.0,
        sim_time_s: t,
        kinetic_energy_j: 1e-3 / (1.0 + t),
        angle_deg: None,
        elapsed_s: 2.0 * t,
        samples: samples.iter().map(|&s| sample(s)).collect(),
    }
}

#[tokio::test]
async fn heartbeats_build_the_runs_time_series_and_a_new_attempt_starts_its_own() {
    let (_d, store) = temp_store().await;
    store.create_campaign(spec(1)).await.unwrap();
    let policy = QueuePolicy { lease_s: 0.2, ..QueuePolicy::default() };
    let w = Uuid::now_v7();
    let j = job(store.claim(w, "w", &policy).await.unwrap());
    // Before the trial's first report: zeros, no point.
    let zeros = Progress { kinetic_energy_j: 0.0, ..progress_at(1, 0.0, &[]) };
    store.heartbeat(j.run_id, &zeros, &policy).await.unwrap();
    assert!(store.progress_history(j.run_id).await.unwrap().is_empty());
    store.heartbeat(j.run_id, &progress_at(1, 0.3, &[0.1, 0.2, 0.3]), &policy).await.unwrap();
    // A worker that sends only its latest values adds them once.
    store.heartbeat(j.run_id, &progress_at(1, 0.5, &[]), &policy).await.unwrap();
    store.heartbeat(j.run_id, &progress_at(1, 0.5, &[]), &policy).await.unwrap();
    let times: Vec<f64> = store.progress_history(j.run_id).await.unwrap().iter().map(|s| s.sim_time_s).collect();
    assert_eq!(times, [0.1, 0.2, 0.3, 0.5]);
    // The run keeps the latest values only; the points went to the series.
    let run = store.run(j.run_id).await.unwrap();
    assert!(run.progress.unwrap().samples.is_empty());
    // The progress event carries the points, for live charts.
    let events = store.events_since(0, None, 100).await.unwrap();
    let beat =
        events.iter().find(|e| e.kind == "progress" && e.data["samples"].is_array()).expect("an event with samples");
    assert_eq!(beat.data["samples"].as_array().unwrap().len(), 3);
    // The lease runs out; the next attempt starts a fresh series.
    tokio::time::sleep(std::time::Duration::from_millis(300)).await;
    let again = job(store.claim(w, "w", &policy).await.unwrap());
    assert_eq!(again.attempt, 2);
    assert!(store.progress_history(j.run_id).await.unwrap().is_empty());
    store.heartbeat(j.run_id, &progress_at(2, 0.2, &[0.2]), &policy).await.unwrap();
    assert_eq!(store.progress_history(j.run_id).await.unwrap().len(), 1);
}

#[tokio::test]
async fn a_long_series_is_thinned_to_the_bound_keeping_its_whole_span() {
    let (_d, store) = temp_store().await;
    store.create_campaign(spec(1)).await.unwrap();
    let policy = QueuePolicy::default();
    let j = job(store.claim(Uuid::now_v7(), "w", &policy).await.unwrap());
    let per_beat = 100;
    let beats = 3 * MAX_SAMPLES_PER_RUN as usize / per_beat;
    for b in 0..beats {
        let times: Vec<f64> = (0..per_beat).map(|k| (b * per_beat + k) as f64 * 0.01).collect();
        store.heartbeat(j.run_id, &progress_at(1, *times.last().unwrap(), &times), &policy).await.unwrap();
    }
    let series = store.progress_history(j.run_id).await.unwrap();
    assert!(series.len() as i64 <= MAX_SAMPLES_PER_RUN, "{} points", series.len());
    assert!(series.len() as i64 > MAX_SAMPLES_PER_RUN / 4, "{} points", series.len());
    assert_eq!(series[0].sim_time_s, 0.0, "the first point is kept");
    approx::assert_relative_eq!(
        series.last().unwrap().sim_time_s,
        (beats * per_beat - 1) as f64 * 0.01,
        max_relative = 1e-12
    );
    assert!(series.windows(2).all(|w| w[0].sim_time_s < w[1].sim_time_s), "in time order");
}

#[tokio::test]
async fn a_worker_shows_its_current_job_with_campaign_and_progress() {
    let (_d, store) = temp_store().await;
    let c = store.create_campaign(spec(2)).await.unwrap();
    let policy = QueuePolicy::default();
    let w = Uuid::now_v7();
    let j = job(store.claim(w, "node-7", &policy).await.unwrap());
    store.heartbeat(j.run_id, &progress(j.attempt), &policy).await.unwrap();
    let workers = store.workers().await.unwrap();
    let job_view = workers[0].current_job.as_ref().expect("a current job");
    assert_eq!((job_view.run, job_view.run_order, job_view.campaign), (j.run_id, 1, c.id));
    assert_eq!((job_view.campaign_name.as_str(), job_view.fraction), ("test", Some(0.5)));
    assert!(workers[0].first_seen > 0.0 && workers[0].first_seen <= workers[0].last_seen);
    store.complete(j.run_id, j.attempt, &report(30.0)).await.unwrap();
    let workers = store.workers().await.unwrap();
    assert_eq!((workers[0].current_job.as_ref(), workers[0].runs_done), (None, 1));
    assert_eq!(store.run_report(j.run_id).await.unwrap().unwrap()["response"], 30.0);
    let queued = store.runs(c.id).await.unwrap().into_iter().find(|r| r.state == RunState::Queued).unwrap();
    assert_eq!(store.run_report(queued.id).await.unwrap(), None);
}

#[tokio::test]
async fn a_campaign_shows_its_chosen_rank_once_an_optimum_is_stored() {
    let (_d, store) = temp_store().await;
    let c = store.create_campaign(spec(1)).await.unwrap();
    assert_eq!(c.chosen_rank, None);
    store.set_optimum(c.id, &serde_json::json!({"solutions": []}), 2).await.unwrap();
    assert_eq!(store.campaign(c.id).await.unwrap().chosen_rank, Some(2));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn writes_cancelled_at_any_point_leave_the_database_writable() {
    // Clients give up on requests at any moment (a worker's timeout, a browser leaving a page),
    // and the server drops the request's future wherever it is, `BEGIN` included. Whatever the
    // moment, the database must stay writable: sqlx 0.8's SQLite `begin` could leave its
    // connection inside a transaction that nothing ended, holding the write lock for good.
    let (_dir, store) = temp_store().await;
    let mut cancelled = 0;
    for k in 0..400u64 {
        // Cancel after 0–400 µs, while two other writers keep the lock busy.
        let others: Vec<_> = (0..2)
            .map(|_| {
                let s = store.clone();
                tokio::spawn(async move { s.create_campaign(spec(2)).await })
            })
            .collect();
        let wait = Duration::from_micros((k * 7919) % 400);
        if tokio::time::timeout(wait, store.create_campaign(spec(2))).await.is_err() {
            cancelled += 1;
        }
        for o in others {
            o.await.unwrap().unwrap_or_else(|e| panic!("round {k}: {e}"));
        }
    }
    assert!(cancelled > 100, "most writes were cancelled somewhere: {cancelled} of 400");
    let last = tokio::time::timeout(Duration::from_secs(10), store.create_campaign(spec(1))).await;
    last.expect("a write got through within 10 s").expect("and succeeded");
}
