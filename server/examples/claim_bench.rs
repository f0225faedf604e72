//! Queue benchmark: many workers claiming and completing at once against one server.
//!
//! `cargo run --release -p server --example claim_bench -- [CLIENTS] [RUNS]` (default 50 clients,
//! 5,000 runs). Starts a real server on 127.0.0.1 with a temporary database, queues RUNS run
//! points, and lets CLIENTS concurrent HTTP clients claim and complete them as fast as they can.
//! It fails if a run is claimed twice or any request errs (a "database is locked" would be a 500),
//! and prints claims per second.

use server::store::{NewCampaign, NewRun};
use server::{QueuePolicy, ServerConfig};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;
use tokio::sync::Mutex;
use uuid::Uuid;
use wire::{CampaignSpec, DesignSpec};

#[tokio::main]
async fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().expect("numbers")).collect();
    let clients = args.first().copied().unwrap_or(50);
    let runs = args.get(1).copied().unwrap_or(5000);
    let dir = tempfile::tempdir().unwrap();
    let config = ServerConfig {
        db: dir.path().join("bench.sqlite"),
        listen: "127.0.0.1:0".parse().unwrap(),
        policy: QueuePolicy::default(),
        open_read: false,
    };
    let bound = server::bind(&config).await.unwrap();
    let state = bound.state();
    let url = format!("http://{}", bound.addr);
    let (_, token) = state.store.create_token(wire::Role::Worker, Some("bench")).await.unwrap();
    let spec = CampaignSpec {
        name: "claim bench".into(),
        trial: "repose".into(),
        preset: "tiny".into(),
        fixed: BTreeMap::new(),
        fixed_from: None,
        factors: vec![],
        design: DesignSpec::Verification { seeds: 1 },
        replicates: 1,
        seed: 1,
        targets: vec![],
    };
    let new_runs = (0..runs)
        .map(|k| NewRun {
            run_order: k as u32 + 1,
            std_order: k as u32 + 1,
            point_type: "replicate".into(),
            factors: BTreeMap::new(),
            parameters: BTreeMap::new(),
            seed: k as u64 + 1,
        })
        .collect();
    state.store.create_campaign(NewCampaign { spec, stage_of: None, verifies: None, runs: new_runs }).await.unwrap();
    let (stop_tx, stop_rx) = tokio::sync::oneshot::channel::<()>();
    let serving = tokio::spawn(bound.serve(async move {
        let _ = stop_rx.await;
    }));

    let claimed = Arc::new(Mutex::new(Vec::<Uuid>::with_capacity(runs)));
    let errors = Arc::new(Mutex::new(Vec::<String>::new()));
    let t0 = Instant::now();
    let tasks: Vec<_> = (0..clients)
        .map(|c| {
            let (url, token, claimed, errors) = (url.clone(), token.clone(), claimed.clone(), errors.clone());
            tokio::spawn(async move {
                let http = reqwest::Client::new();
                let worker = wire::Claim { worker_id: Uuid::now_v7(), worker_name: format!("bench-{c}") };
                loop {
                    let r =
                        http.post(format!("{url}/api/v1/jobs/claim")).bearer_auth(&token).json(&worker).send().await;
                    let r = match r {
                        Ok(r) => r,
                        Err(e) => {
                            errors.lock().await.push(format!("claim: {e}"));
                            return;
                        }
                    };
                    if r.status() == 204 {
                        return;
                    }
                    if !r.status().is_success() {
                        let s = r.status();
                        errors.lock().await.push(format!("claim {s}: {}", r.text().await.unwrap_or_default()));
                        return;
                    }
                    let job: wire::Job = r.json().await.unwrap();
                    claimed.lock().await.push(job.run_id);
                    let done = wire::Completion { attempt: job.attempt, report: serde_json::json!({"response": 1.0}) };
                    let r = http
                        .post(format!("{url}/api/v1/jobs/{}/complete", job.run_id))
                        .bearer_auth(&token)
                        .json(&done)
                        .send()
                        .await;
                    match r {
                        Ok(r) if r.status().is_success() => {}
                        Ok(r) => {
                            let s = r.status();
                            errors.lock().await.push(format!("complete {s}: {}", r.text().await.unwrap_or_default()));
                        }
                        Err(e) => errors.lock().await.push(format!("complete: {e}")),
                    }
                }
            })
        })
        .collect();
    for t in tasks {
        t.await.unwrap();
    }
    let elapsed = t0.elapsed().as_secs_f64();
    let _ = stop_tx.send(());
    serving.await.unwrap().unwrap();

    let claimed = claimed.lock().await;
    let mut unique = claimed.clone();
    unique.sort();
    unique.dedup();
    let errors = errors.lock().await;
    println!(
        "clients {clients}, runs {runs}: {} claims in {elapsed:.2} s = {:.0} claims/s (each with its completion)",
        claimed.len(),
        claimed.len() as f64 / elapsed
    );
    println!("claimed twice: {}; errors: {}", claimed.len() - unique.len(), errors.len());
    for e in errors.iter().take(5) {
        println!("  {e}");
    }
    assert_eq!(claimed.len(), unique.len(), "a run was claimed twice");
    assert_eq!(claimed.len(), runs, "every run was claimed");
    assert!(errors.is_empty(), "requests failed");
}
