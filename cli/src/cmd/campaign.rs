//! `demcal campaign`: submit and follow campaigns on a running server over its REST API.

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand};
use serde_json::{Value, json};
use std::path::PathBuf;
use uuid::Uuid;
use wire::{CampaignSpec, CampaignView, RunView};

/// Arguments of `demcal campaign`.
#[derive(Debug, Args)]
pub struct CampaignArgs {
    /// The server's URL.
    #[arg(long, env = "DEMCAL_SERVER", default_value = "http://127.0.0.1:8080", global = true)]
    pub server: String,
    /// A bearer token (`submit` to change things, `read` to look).
    #[arg(long, env = "DEMCAL_TOKEN", hide_env_values = true, global = true)]
    pub token: Option<String>,
    /// Print the server's JSON instead of tables.
    #[arg(long, global = true)]
    pub json: bool,
    #[command(subcommand)]
    pub action: CampaignAction,
}

/// What to do.
#[derive(Debug, Subcommand)]
pub enum CampaignAction {
    /// Submit a campaign spec (TOML or JSON; see examples/campaigns/).
    Submit {
        /// The spec file.
        file: PathBuf,
    },
    /// List campaigns.
    List,
    /// Show a campaign with its run counts.
    Show {
        /// Campaign id.
        id: Uuid,
    },
    /// List a campaign's runs.
    Runs {
        /// Campaign id.
        id: Uuid,
    },
    /// Cancel a campaign.
    Cancel {
        /// Campaign id.
        id: Uuid,
    },
    /// Delete a campaign with its runs and files.
    Delete {
        /// Campaign id.
        id: Uuid,
    },
    /// Print a finished campaign's analysis (JSON).
    Analysis {
        /// Campaign id.
        id: Uuid,
    },
    /// Find and store the optimum that hits the target.
    Optimum {
        /// Campaign id.
        id: Uuid,
        /// The value to hit (default: the campaign's target).
        #[arg(long, allow_hyphen_values = true)]
        target: Option<f64>,
        /// The solution to choose, by rank.
        #[arg(long)]
        choose: Option<usize>,
    },
    /// Queue verification runs at a solution.
    Verify {
        /// Campaign id.
        id: Uuid,
        /// The solution, by rank (default: the chosen one).
        #[arg(long)]
        rank: Option<usize>,
        /// Replicate seeds.
        #[arg(long, default_value_t = 3)]
        seeds: u32,
    },
}

/// A spec file as TOML or JSON (by extension, else by trying both).
pub fn read_spec(file: &std::path::Path) -> Result<CampaignSpec> {
    let text = std::fs::read_to_string(file).with_context(|| format!("read {}", file.display()))?;
    let json = file.extension().is_some_and(|e| e == "json");
    if json {
        serde_json::from_str(&text).with_context(|| format!("{}: not a campaign spec", file.display()))
    } else {
        toml::from_str(&text).with_context(|| format!("{}: not a campaign spec", file.display()))
    }
}

/// Runs `demcal campaign`.
pub fn run(args: CampaignArgs) -> Result<()> {
    let rt = tokio::runtime::Runtime::new()?;
    rt.block_on(async {
        let api = Api::new(&args.server, args.token.clone())?;
        let v = match &args.action {
            CampaignAction::Submit { file } => {
                let spec = read_spec(file)?;
                api.send(reqwest::Method::POST, "campaigns", Some(serde_json::to_value(spec)?)).await?
            }
            CampaignAction::List => api.send(reqwest::Method::GET, "campaigns", None).await?,
            CampaignAction::Show { id } => api.send(reqwest::Method::GET, &format!("campaigns/{id}"), None).await?,
            CampaignAction::Runs { id } => {
                api.send(reqwest::Method::GET, &format!("campaigns/{id}/runs"), None).await?
            }
            CampaignAction::Cancel { id } => {
                api.send(reqwest::Method::POST, &format!("campaigns/{id}/cancel"), Some(json!({}))).await?
            }
            CampaignAction::Delete { id } => {
                api.send(reqwest::Method::DELETE, &format!("campaigns/{id}"), None).await?
            }
            CampaignAction::Analysis { id } => {
                api.send(reqwest::Method::GET, &format!("campaigns/{id}/analysis"), None).await?
            }
            CampaignAction::Optimum { id, target, choose } => {
                let body = json!({"target": target, "choose": choose});
                api.send(reqwest::Method::POST, &format!("campaigns/{id}/optimum"), Some(body)).await?
            }
            CampaignAction::Verify { id, rank, seeds } => {
                let body = json!({"rank": rank, "seeds": seeds});
                api.send(reqwest::Method::POST, &format!("campaigns/{id}/verify"), Some(body)).await?
            }
        };
        print(&args, v)
    })
}

fn print(args: &CampaignArgs, v: Value) -> Result<()> {
    if args.json {
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    match &args.action {
        CampaignAction::List => {
            let list: Vec<CampaignView> = serde_json::from_value(v)?;
            println!("{:<36}  {:<9}  {:>5} {:>5} {:>5} {:>5}  name", "id", "state", "done", "run", "queue", "fail");
            for c in list {
                println!(
                    "{:<36}  {:<9}  {:>5} {:>5} {:>5} {:>5}  {}",
                    c.id,
                    c.state.as_str(),
                    c.counts.done,
                    c.counts.running,
                    c.counts.queued,
                    c.counts.failed,
                    c.name
                );
            }
        }
        CampaignAction::Runs { .. } => {
            let runs: Vec<RunView> = serde_json::from_value(v)?;
            println!("{:>4}  {:<9} {:>3}  {:>10}  {:<16} factors", "run", "state", "try", "response", "worker");
            for r in runs {
                let factors: Vec<String> = r.factors.iter().map(|(k, v)| format!("{k}={v}")).collect();
                println!(
                    "{:>4}  {:<9} {:>3}  {:>10}  {:<16} {}",
                    r.run_order,
                    r.state.as_str(),
                    r.attempt,
                    r.response.map(|x| format!("{x:.3}")).unwrap_or_else(|| "-".into()),
                    r.worker.unwrap_or_default(),
                    factors.join(" ")
                );
            }
        }
        CampaignAction::Delete { .. } => println!("deleted"),
        CampaignAction::Submit { .. }
        | CampaignAction::Show { .. }
        | CampaignAction::Cancel { .. }
        | CampaignAction::Verify { .. } => {
            let c: CampaignView = serde_json::from_value(v)?;
            println!(
                "{}  {}  {} runs: {} done, {} running, {} queued, {} failed  {}",
                c.id,
                c.state.as_str(),
                c.counts.total,
                c.counts.done,
                c.counts.running,
                c.counts.queued,
                c.counts.failed,
                c.name
            );
        }
        _ => println!("{}", serde_json::to_string_pretty(&v)?),
    }
    Ok(())
}

/// A small client of the REST API.
#[derive(Debug, Clone)]
pub struct Api {
    base: String,
    token: Option<String>,
    http: reqwest::Client,
}

impl Api {
    /// A client of the server at `server`.
    pub fn new(server: &str, token: Option<String>) -> Result<Api> {
        let base = format!("{}{}", server.trim_end_matches('/'), wire::API);
        let http = reqwest::Client::builder().timeout(std::time::Duration::from_secs(60)).build()?;
        Ok(Api { base, token, http })
    }

    /// GET a JSON answer into a type.
    pub async fn get_json<T: serde::de::DeserializeOwned>(&self, path: &str) -> Result<T> {
        Ok(serde_json::from_value(self.send(reqwest::Method::GET, path, None).await?)?)
    }

    /// GET raw bytes (a run's file).
    pub async fn bytes(&self, path: &str) -> Result<Vec<u8>> {
        let mut req = self.http.get(format!("{}/{path}", self.base));
        if let Some(t) = &self.token {
            req = req.bearer_auth(t);
        }
        let resp = req.send().await.with_context(|| format!("reach {}", self.base))?;
        if !resp.status().is_success() {
            bail!("GET {path}: the server answered {}", resp.status());
        }
        Ok(resp.bytes().await?.to_vec())
    }

    /// Sends a request; a refusal becomes an error with the server's message and fields.
    pub async fn send(&self, method: reqwest::Method, path: &str, body: Option<Value>) -> Result<Value> {
        let mut req = self.http.request(method, format!("{}/{path}", self.base));
        if let Some(t) = &self.token {
            req = req.bearer_auth(t);
        }
        if let Some(b) = body {
            req = req.json(&b);
        }
        let resp = req.send().await.with_context(|| format!("reach {}", self.base))?;
        let status = resp.status();
        let text = resp.text().await?;
        if !status.is_success() {
            let detail = match serde_json::from_str::<wire::ApiError>(&text) {
                Ok(e) => {
                    let fields: Vec<String> =
                        e.fields.iter().map(|f| format!("\n  {}: {}", f.field, f.reason)).collect();
                    format!("{}{}", e.error, fields.concat())
                }
                Err(_) => text,
            };
            bail!("the server answered {status}: {detail}");
        }
        if text.is_empty() { Ok(Value::Null) } else { Ok(serde_json::from_str(&text)?) }
    }
}
