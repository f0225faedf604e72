//! `demcal calibrate`: the paper's whole calibration in one command. It starts the server
//! in-process on an SQLite file in the data folder (or uses a running one), starts local workers,
//! runs each stage's Box–Behnken campaign, prints its fit as Design-Expert does, finds and
//! verifies the optimum, runs the field check and writes the report. A second invocation finds its
//! campaigns by name in the database and continues them.

mod follow;
mod plots;
mod report;
mod spec;

use super::campaign::Api;
use anyhow::{Context, Result};
use clap::Args;
use follow::{follow, wait_analysis};
use report::{FieldReport, Report, StageReport};
use reqwest::Method;
use serde_json::{Value, json};
use spec::Calibration;
use std::path::PathBuf;
use std::time::Duration;
use uuid::Uuid;
use wire::{CampaignSpec, CampaignView, DesignSpec, FixedFrom, RunView, Target};

/// Arguments of `demcal calibrate`.
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// A calibration file (TOML, as examples/calibrations/paper.toml); default: the paper's.
    pub file: Option<PathBuf>,
    /// Folder of the database, the report and the local workers' runs (`work/`).
    #[arg(long, default_value = "demcal-data")]
    pub data_dir: PathBuf,
    /// Scale of every run: `quick` (default of the paper file), `paper`, `tiny`.
    #[arg(long)]
    pub preset: Option<String>,
    /// Local workers (default: one per core for quick and tiny runs, one for paper-scale runs).
    #[arg(long)]
    pub workers: Option<usize>,
    /// Threads per local worker (default: the cores divided among the workers).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Centre points of every stage's design (default: the file's).
    #[arg(long)]
    pub center_points: Option<usize>,
    /// Seeds of each verification (default: the file's).
    #[arg(long)]
    pub verify_seeds: Option<u32>,
    /// Use this running server and its workers instead of local ones.
    #[arg(long, requires = "token")]
    pub server: Option<String>,
    /// A `submit` token of that server.
    #[arg(long, env = "DEMCAL_TOKEN", hide_env_values = true)]
    pub token: Option<String>,
    /// Where the report goes (default: DATA_DIR/report).
    #[arg(long)]
    pub report: Option<PathBuf>,
}

/// A local server and workers, stopped on drop of the handles.
struct Local {
    stop: tokio::sync::watch::Sender<bool>,
    tasks: Vec<tokio::task::JoinHandle<()>>,
}

impl Local {
    async fn stop(self) {
        let _ = self.stop.send(true);
        for t in self.tasks {
            let _ = tokio::time::timeout(Duration::from_secs(60), t).await;
        }
    }
}

/// Resolves once `true` is sent (or the sender is gone).
async fn stopped(mut rx: tokio::sync::watch::Receiver<bool>) {
    while !*rx.borrow() {
        if rx.changed().await.is_err() {
            return;
        }
    }
}

/// Starts the server on the data folder's database and the local workers.
async fn start_local(args: &CalibrateArgs, preset: &str) -> Result<(Api, Local)> {
    std::fs::create_dir_all(&args.data_dir).with_context(|| format!("create {}", args.data_dir.display()))?;
    let db = args.data_dir.join("demcal.sqlite");
    // Short leases: a run interrupted by a stopped `demcal calibrate` is taken up again soon
    // after the next one starts.
    let policy = server::QueuePolicy { lease_s: 20.0, heartbeat_s: 4.0, ..server::QueuePolicy::default() };
    let config = server::ServerConfig { db: db.clone(), listen: "127.0.0.1:0".parse()?, policy, open_read: false };
    let bound = server::bind(&config).await.with_context(|| format!("open {}", db.display()))?;
    let state = bound.state();
    let (_, submit) = state.store.create_token(wire::Role::Submit, Some("demcal calibrate")).await?;
    let (_, work) = state.store.create_token(wire::Role::Worker, Some("demcal calibrate workers")).await?;
    let url = format!("http://{}", bound.addr);
    let (tx, rx) = tokio::sync::watch::channel(false);
    let mut tasks = Vec::new();
    let serve_rx = rx.clone();
    tasks.push(tokio::spawn(async move {
        if let Err(e) = bound.serve(stopped(serve_rx)).await {
            tracing::error!("server: {e}");
        }
    }));
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let workers = args.workers.unwrap_or(if preset == "paper" { 1 } else { cores }).max(1);
    let threads = args.threads.unwrap_or((cores / workers).max(1));
    // The local workers run in the data folder, not in the system's temporary one: a run cut
    // short when `demcal calibrate` was stopped leaves its folder there, and this start, the only
    // user of `work/`, clears it (the run itself is leased again from the database).
    let work_root = args.data_dir.join("work");
    if work_root.exists() {
        std::fs::remove_dir_all(&work_root).with_context(|| format!("clear {}", work_root.display()))?;
    }
    for k in 0..workers {
        let mut c = worker::WorkerConfig::new(url.clone(), work.clone());
        c.threads = threads;
        c.name = format!("local-{}", k + 1);
        c.work_dir = work_root.join(&c.name);
        c.poll = Duration::from_millis(300);
        let rx = rx.clone();
        tasks.push(tokio::spawn(async move {
            if let Err(e) = worker::run(c, stopped(rx)).await {
                tracing::error!("worker: {e:#}");
            }
        }));
    }
    println!("server on {url} ({}), {workers} local worker(s) × {threads} thread(s)", db.display());
    Ok((Api::new(&url, Some(submit))?, Local { stop: tx, tasks }))
}

/// The campaign of this name, or a new one from `spec`.
async fn find_or_submit(api: &Api, spec: &CampaignSpec) -> Result<CampaignView> {
    let list: Vec<CampaignView> = serde_json::from_value(api.send(Method::GET, "campaigns", None).await?)?;
    if let Some(c) = list
        .into_iter()
        .filter(|c| c.name == spec.name && c.state != wire::CampaignState::Cancelled)
        .min_by_key(|c| c.id)
    {
        println!("continuing campaign {} ({}: {} of {} runs done)", c.id, c.name, c.counts.done, c.counts.total);
        return Ok(c);
    }
    let c: CampaignView =
        serde_json::from_value(api.send(Method::POST, "campaigns", Some(serde_json::to_value(spec)?)).await?)?;
    println!("submitted campaign {} ({}: {} runs)", c.id, c.name, c.counts.total);
    Ok(c)
}

async fn runs(api: &Api, id: Uuid) -> Result<Vec<RunView>> {
    Ok(serde_json::from_value(api.send(Method::GET, &format!("campaigns/{id}/runs"), None).await?)?)
}

/// A stage run to its optimum, its verification submitted but not yet followed: the workers run
/// the verification beside the next stage's campaign (which needs the optimum, not the
/// verification), so no worker idles while the last verification runs finish.
struct Started {
    index: usize,
    campaign: Uuid,
    fit: Option<rsm::Analysis>,
    analysis_error: Option<String>,
    optimum: rsm::optimize::Optimum,
    chosen: usize,
    verification: Uuid,
}

/// Runs one stage's campaign, fit and optimum, and submits its verification.
async fn stage(api: &Api, cal: &Calibration, i: usize, previous: Option<Uuid>) -> Result<Started> {
    let st = &cal.stages[i];
    let mut fixed = cal.fixed.clone();
    fixed.extend(st.fixed.clone());
    let spec = CampaignSpec {
        name: cal.stage_campaign(i),
        trial: st.trial.clone(),
        preset: cal.preset.clone(),
        fixed,
        fixed_from: previous.map(|campaign| FixedFrom { campaign, rank: None }),
        factors: st.factors.clone(),
        design: DesignSpec::BoxBehnken { center_points: st.center_points },
        replicates: 1,
        seed: cal.seed + 1000 * i as u64,
        targets: vec![Target { value: st.target, spread: st.spread }],
    };
    println!("\n== Stage {}: {} — {} trial, target {} ==", i + 1, st.name, st.trial, st.target);
    let c = find_or_submit(api, &spec).await?;
    follow(api, c.id, &format!("stage {}", i + 1)).await?;
    let analysis = wait_analysis(api, c.id).await?;
    let fit: Option<rsm::Analysis> = analysis.get("analysis").map(|a| serde_json::from_value(a.clone())).transpose()?;
    match &fit {
        Some(a) => print!("\n{}", super::fit::render(a, Some("Box–Behnken"))),
        None => println!("no fit: {}", analysis["error"].as_str().unwrap_or("?")),
    }
    let optimum = match api.send(Method::GET, &format!("campaigns/{}/optimum", c.id), None).await {
        Ok(o) => o,
        Err(_) => api.send(Method::POST, &format!("campaigns/{}/optimum", c.id), Some(json!({}))).await?,
    };
    let chosen = optimum["chosen_rank"].as_u64().unwrap_or(1) as usize;
    let opt: rsm::optimize::Optimum = serde_json::from_value(optimum["optimum"].clone())?;
    print!("{}", report::render_optimum(&opt, &st.factors, st.target, chosen));
    // Verification at the chosen solution.
    let rows =
        |v: Value| -> Result<Vec<crate::cmd::calibrate::report::VerificationRow>> { Ok(serde_json::from_value(v)?) };
    let mut verification = rows(api.send(Method::GET, &format!("campaigns/{}/verification", c.id), None).await?)?;
    if !verification.iter().any(|r| r.rank == chosen) {
        let body = json!({"rank": chosen, "seeds": st.verify_seeds});
        api.send(Method::POST, &format!("campaigns/{}/verify", c.id), Some(body)).await?;
        verification = rows(api.send(Method::GET, &format!("campaigns/{}/verification", c.id), None).await?)?;
    }
    let v = verification.iter().find(|r| r.rank == chosen).context("the verification campaign")?.campaign;
    println!("\nverification of solution {chosen} with {} seeds submitted (campaign {v})", st.verify_seeds);
    Ok(Started {
        index: i,
        campaign: c.id,
        fit,
        analysis_error: analysis["error"].as_str().map(str::to_string),
        optimum: opt,
        chosen,
        verification: v,
    })
}

/// Follows a started stage's verification to its end and gathers the stage's report.
async fn finish_stage(api: &Api, cal: &Calibration, s: Started) -> Result<StageReport> {
    let (i, chosen, v) = (s.index, s.chosen, s.verification);
    let st = &cal.stages[i];
    println!("\n== Stage {} verification: solution {chosen}, {} seeds ==", i + 1, st.verify_seeds);
    follow(api, v, &format!("stage {} verification", i + 1)).await?;
    let rows =
        |v: Value| -> Result<Vec<crate::cmd::calibrate::report::VerificationRow>> { Ok(serde_json::from_value(v)?) };
    let verification = rows(api.send(Method::GET, &format!("campaigns/{}/verification", s.campaign), None).await?)?;
    let row = verification.into_iter().find(|r| r.rank == chosen).context("the verification row")?;
    print!("{}", report::render_verification(&st.name, &row));
    let verification_runs = runs(api, v).await?;
    let picture = match verification_runs.iter().find(|r| r.files.iter().any(|f| f.ends_with(".svg"))) {
        Some(r) => {
            let name = r.files.iter().find(|f| f.ends_with(".svg")).cloned().unwrap_or_default();
            api.bytes(&format!("runs/{}/files/{name}", r.id))
                .await
                .ok()
                .map(|b| String::from_utf8_lossy(&b).into_owned())
        }
        None => None,
    };
    Ok(StageReport {
        index: i + 1,
        name: st.name.clone(),
        trial: st.trial.clone(),
        target: st.target,
        campaign: api.get_json(&format!("campaigns/{}", s.campaign)).await?,
        runs: runs(api, s.campaign).await?,
        analysis: s.fit,
        analysis_error: s.analysis_error,
        optimum: s.optimum,
        chosen_rank: chosen,
        verification: row,
        verification_runs,
        picture,
    })
}

/// Submits the field check at the last stage's calibrated set (it needs the optimum only, so it
/// runs beside the last verification).
async fn submit_field(api: &Api, cal: &Calibration, last: Uuid) -> Result<Option<CampaignView>> {
    let Some(f) = &cal.field else { return Ok(None) };
    let spec = CampaignSpec {
        name: cal.field_campaign(),
        trial: "field".into(),
        preset: cal.preset.clone(),
        fixed: Default::default(),
        fixed_from: Some(FixedFrom { campaign: last, rank: None }),
        factors: vec![],
        design: DesignSpec::Verification { seeds: f.seeds },
        replicates: 1,
        seed: cal.seed + 50_000,
        targets: vec![],
    };
    let c = find_or_submit(api, &spec).await?;
    println!("\nfield check at the calibrated set submitted (campaign {})", c.id);
    Ok(Some(c))
}

/// Follows the field check to its end and gathers its report.
async fn field(api: &Api, c: Option<CampaignView>) -> Result<Option<FieldReport>> {
    let Some(c) = c else { return Ok(None) };
    println!("\n== Field check: rotary soil throwing at the calibrated set ==");
    follow(api, c.id, "field").await?;
    let runs = runs(api, c.id).await?;
    let mut reports = Vec::new();
    let mut picture = None;
    for r in &runs {
        if r.files.iter().any(|f| f == "result.json") {
            let bytes = api.bytes(&format!("runs/{}/files/result.json", r.id)).await?;
            reports.push(serde_json::from_slice::<Value>(&bytes)?);
        }
        if picture.is_none() && r.files.iter().any(|f| f == "layers.svg") {
            picture = api
                .bytes(&format!("runs/{}/files/layers.svg", r.id))
                .await
                .ok()
                .map(|b| String::from_utf8_lossy(&b).into_owned());
        }
    }
    let view: CampaignView = api.get_json(&format!("campaigns/{}", c.id)).await?;
    let report = FieldReport { campaign: view, runs, reports, picture };
    print!("{}", report::render_field(&report));
    Ok(Some(report))
}

/// Runs `demcal calibrate`.
pub fn run(args: CalibrateArgs) -> Result<()> {
    super::logging_quiet();
    let mut cal = Calibration::load(args.file.as_deref())?;
    if let Some(p) = &args.preset {
        cal.preset = p.clone();
    }
    for st in &mut cal.stages {
        if let Some(c) = args.center_points {
            st.center_points = Some(c);
        }
        if let Some(v) = args.verify_seeds {
            st.verify_seeds = v;
        }
    }
    let started = std::time::Instant::now();
    let rt = tokio::runtime::Runtime::new()?;
    rt.block_on(async {
        let (api, local) = match &args.server {
            Some(url) => (Api::new(url, args.token.clone())?, None),
            None => {
                let (api, local) = start_local(&args, &cal.preset).await?;
                (api, Some(local))
            }
        };
        let result = async {
            let mut pending = Vec::new();
            let mut previous = None;
            for i in 0..cal.stages.len() {
                let s = stage(&api, &cal, i, previous).await?;
                previous = Some(s.campaign);
                pending.push(s);
            }
            let field_campaign = submit_field(&api, &cal, previous.expect("a stage")).await?;
            let mut stages = Vec::new();
            for s in pending {
                stages.push(finish_stage(&api, &cal, s).await?);
            }
            let field = field(&api, field_campaign).await?;
            let report = Report::new(&cal, stages, field, started.elapsed().as_secs_f64());
            let dir = args.report.clone().unwrap_or_else(|| args.data_dir.join("report"));
            report.write(&dir)?;
            println!("\nreport: {}  ({:.0} s)", dir.join("report.html").display(), started.elapsed().as_secs_f64());
            Ok::<_, anyhow::Error>(())
        }
        .await;
        if let Some(l) = local {
            l.stop().await;
        }
        result
    })
}
