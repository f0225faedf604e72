//! Following a campaign until its runs are done: a line per finished run, and a progress bar
//! with the ETA on a terminal.

use super::Api;
use anyhow::{Result, bail};
use reqwest::Method;
use serde_json::Value;
use std::collections::BTreeSet;
use std::io::{IsTerminal, Write};
use std::time::{Duration, Instant};
use uuid::Uuid;
use wire::{CampaignView, RunState, RunView};

fn bar(done: u32, total: u32, width: usize) -> String {
    let filled = if total == 0 { width } else { (done as usize * width) / total as usize };
    format!("{}{}", "█".repeat(filled), "░".repeat(width - filled))
}

fn minutes(s: f64) -> String {
    if s < 90.0 { format!("{s:.0} s") } else { format!("{:.1} min", s / 60.0) }
}

/// Waits for every run of the campaign to finish, printing each as it does.
pub async fn follow(api: &Api, id: Uuid, label: &str) -> Result<CampaignView> {
    let tty = std::io::stderr().is_terminal();
    let mut seen: BTreeSet<Uuid> = BTreeSet::new();
    let t0 = Instant::now();
    let mut first = true;
    loop {
        let c: CampaignView = api.get_json(&format!("campaigns/{id}")).await?;
        let runs: Vec<RunView> = api.get_json(&format!("campaigns/{id}/runs")).await?;
        let total = c.counts.total;
        for r in &runs {
            let over = matches!(r.state, RunState::Done | RunState::Failed | RunState::Cancelled);
            if over && seen.insert(r.id) && !first {
                if tty {
                    eprint!("\r\x1b[2K");
                }
                let response = match (r.response, &r.error) {
                    (Some(v), _) => format!("{v:.2}"),
                    (None, Some(e)) => format!("— ({})", e.chars().take(90).collect::<String>()),
                    (None, None) => "—".into(),
                };
                println!(
                    "  {label}: run {:>2}/{total} {:<9} {response:<12} seed {:<5} {:>6} {}",
                    r.run_order,
                    r.state.as_str(),
                    r.seed,
                    r.wall_time_s.map(minutes).unwrap_or_default(),
                    r.worker.clone().unwrap_or_default()
                );
            }
        }
        if first {
            let done = seen.len();
            if done > 0 {
                println!("  {label}: {done} of {total} runs already finished");
            }
            first = false;
        }
        let open = c.counts.queued + c.counts.running;
        if tty {
            let eta = c.eta_s.map(|s| format!(", ETA {}", minutes(s))).unwrap_or_default();
            eprint!(
                "\r\x1b[2K{label} {} {}/{total} done, {} running{eta}",
                bar(c.counts.done + c.counts.failed, total, 30),
                c.counts.done,
                c.counts.running
            );
            let _ = std::io::stderr().flush();
        }
        if open == 0 {
            if tty {
                eprintln!();
            }
            if c.state == wire::CampaignState::Cancelled {
                bail!("campaign {id} was cancelled");
            }
            println!(
                "  {label}: {} done, {} failed in {}",
                c.counts.done,
                c.counts.failed,
                minutes(t0.elapsed().as_secs_f64())
            );
            return Ok(c);
        }
        tokio::time::sleep(Duration::from_millis(700)).await;
    }
}

/// The stored analysis, once the server has made it.
pub async fn wait_analysis(api: &Api, id: Uuid) -> Result<Value> {
    let t0 = Instant::now();
    loop {
        match api.send(Method::GET, &format!("campaigns/{id}/analysis"), None).await {
            Ok(v) => return Ok(v),
            Err(e) if t0.elapsed() > Duration::from_secs(120) => return Err(e),
            Err(_) => tokio::time::sleep(Duration::from_millis(300)).await,
        }
    }
}
