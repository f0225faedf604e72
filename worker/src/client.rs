//! The server's job API over HTTP, with the contract's retries.
//!
//! Every call classifies its answer ([`crate::status`]): transient errors are retried with
//! [`Backoff`] until the call's deadline (claims: none, or the idle limit; results: `--give-up`),
//! a lost lease and a too-large file are told to the caller, anything else is fatal and carries
//! the server's `ApiError` for the log. Heartbeats are single attempts: the heartbeat loop itself
//! is the retry, at the heartbeat cadence.

use crate::backoff::Backoff;
use crate::status::{Class, classify, transport_is_transient};
use crate::stop::Stop;
use reqwest::{RequestBuilder, Response, StatusCode};
use serde::de::DeserializeOwned;
use std::time::Duration;
use tokio::time::Instant;
use uuid::Uuid;
use wire::{ApiError, Claim, Completion, Failure, HeartbeatReply, Job, Progress, Release};

/// Longest wait for a connection: a server that does not accept within this is down or
/// unreachable, and the backoff takes over.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(10);
/// Longest wait for a JSON call's answer (claims and results are small and quick to store).
const JSON_TIMEOUT: Duration = Duration::from_secs(30);
/// Longest wait for one file upload: 16 MiB at a slow 1 Mbit/s takes about two minutes.
const UPLOAD_TIMEOUT: Duration = Duration::from_secs(300);

/// Why a call did not succeed.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum CallError {
    /// 409: the lease passed to another attempt.
    LeaseLost,
    /// 413: the upload is over the server's limit.
    TooLarge,
    /// An answer that retrying cannot change: the status and the server's error.
    Fatal(String),
    /// Transient errors until the deadline: the last one.
    GaveUp(String),
    /// A stop was asked for while waiting to retry.
    Stopped,
}

impl std::fmt::Display for CallError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CallError::LeaseLost => f.write_str("lease lost (409)"),
            CallError::TooLarge => f.write_str("too large (413)"),
            CallError::Fatal(e) => f.write_str(e),
            CallError::GaveUp(e) => write!(f, "gave up retrying: {e}"),
            CallError::Stopped => f.write_str("stopped"),
        }
    }
}

/// How long a call keeps retrying transient errors.
#[derive(Debug, Clone, Default)]
pub(crate) struct Retry {
    /// Give up after the first failed attempt at or after this (`None`: never).
    pub(crate) until: Option<Instant>,
    /// Stop waiting when a stop is asked for (an attempt under way is let finish).
    pub(crate) stop: Option<Stop>,
}

impl Retry {
    /// Retry for `give_up` from now.
    pub(crate) fn within(give_up: Duration) -> Retry {
        Retry { until: Some(Instant::now() + give_up), stop: None }
    }
}

/// One failed attempt.
enum Attempt {
    Transient(String),
    Final(CallError),
}

/// The job API of one server, for one token.
#[derive(Clone)]
pub(crate) struct Client {
    http: reqwest::Client,
    /// `{server}/api/v1`.
    base: String,
    token: String,
}

// The token is a secret: never in a log line.
impl std::fmt::Debug for Client {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Client").field("base", &self.base).finish_non_exhaustive()
    }
}

impl Client {
    /// A client of `server` (`http://host:port`, with or without a trailing `/`).
    pub(crate) fn new(server: &str, token: &str) -> anyhow::Result<Client> {
        let http = reqwest::Client::builder()
            .connect_timeout(CONNECT_TIMEOUT)
            .user_agent(concat!("demcal-worker/", env!("CARGO_PKG_VERSION")))
            .build()?;
        Ok(Client { http, base: format!("{}{}", server.trim_end_matches('/'), wire::API), token: token.to_string() })
    }

    fn job_url(&self, run_id: Uuid, action: &str) -> String {
        format!("{}/jobs/{run_id}/{action}", self.base)
    }

    /// `POST /jobs/claim`: a job, or `None` when there is nothing to do (204).
    pub(crate) async fn claim(&self, claim: &Claim, retry: Retry) -> Result<Option<Job>, CallError> {
        let url = format!("{}/jobs/claim", self.base);
        let resp = self.call("claim", || self.http.post(&url).json(claim).timeout(JSON_TIMEOUT), retry).await?;
        if resp.status() == StatusCode::NO_CONTENT {
            return Ok(None);
        }
        json(resp).await.map(Some)
    }

    /// `POST /jobs/{run}/heartbeat`, once: the heartbeat loop retries at its own cadence. A
    /// transient error comes back as `GaveUp`.
    pub(crate) async fn heartbeat(
        &self,
        run_id: Uuid,
        progress: &Progress,
        timeout: Duration,
    ) -> Result<HeartbeatReply, CallError> {
        let url = self.job_url(run_id, "heartbeat");
        match self.attempt(self.http.post(&url).json(progress).timeout(timeout)).await {
            Ok(resp) => json(resp).await,
            Err(Attempt::Transient(e)) => Err(CallError::GaveUp(e)),
            Err(Attempt::Final(e)) => Err(e),
        }
    }

    /// `PUT /jobs/{run}/files/{name}?attempt=N`.
    pub(crate) async fn upload(
        &self,
        run_id: Uuid,
        attempt: u32,
        name: &str,
        body: &[u8],
        retry: Retry,
    ) -> Result<(), CallError> {
        let url = format!("{}?attempt={attempt}", self.job_url(run_id, &format!("files/{name}")));
        self.call(
            "upload",
            || {
                self.http
                    .put(&url)
                    .header(reqwest::header::CONTENT_TYPE, "application/octet-stream")
                    .body(body.to_vec())
                    .timeout(UPLOAD_TIMEOUT)
            },
            retry,
        )
        .await
        .map(drop)
    }

    /// `POST /jobs/{run}/complete`.
    pub(crate) async fn complete(&self, run_id: Uuid, body: &Completion, retry: Retry) -> Result<(), CallError> {
        self.post("complete", run_id, body, retry).await
    }

    /// `POST /jobs/{run}/fail`.
    pub(crate) async fn fail(&self, run_id: Uuid, body: &Failure, retry: Retry) -> Result<(), CallError> {
        self.post("fail", run_id, body, retry).await
    }

    /// `POST /jobs/{run}/release`.
    pub(crate) async fn release(&self, run_id: Uuid, body: &Release, retry: Retry) -> Result<(), CallError> {
        self.post("release", run_id, body, retry).await
    }

    async fn post(
        &self,
        action: &'static str,
        run_id: Uuid,
        body: &impl serde::Serialize,
        retry: Retry,
    ) -> Result<(), CallError> {
        let url = self.job_url(run_id, action);
        self.call(action, || self.http.post(&url).json(body).timeout(JSON_TIMEOUT), retry).await.map(drop)
    }

    /// Sends the request `make` builds until it succeeds, fails for good or runs out of retries.
    async fn call(
        &self,
        what: &'static str,
        make: impl Fn() -> RequestBuilder,
        mut retry: Retry,
    ) -> Result<Response, CallError> {
        let mut backoff = Backoff::new();
        loop {
            let error = match self.attempt(make()).await {
                Ok(resp) => return Ok(resp),
                Err(Attempt::Final(e)) => return Err(e),
                Err(Attempt::Transient(e)) => e,
            };
            let mut wait = backoff.next_wait();
            if let Some(until) = retry.until {
                // The last attempt is made at the deadline, not a backoff before it.
                let left = until.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    return Err(CallError::GaveUp(error));
                }
                wait = wait.min(left);
            }
            tracing::warn!(call = what, error = %error, retry_in_s = wait.as_secs_f64(), "server unreachable; retrying");
            match &mut retry.stop {
                Some(stop) => tokio::select! {
                    () = tokio::time::sleep(wait) => {}
                    () = stop.requested() => return Err(CallError::Stopped),
                },
                None => tokio::time::sleep(wait).await,
            }
        }
    }

    /// One attempt, with the token.
    async fn attempt(&self, req: RequestBuilder) -> Result<Response, Attempt> {
        let resp = match req.bearer_auth(&self.token).send().await {
            Ok(resp) => resp,
            Err(e) if transport_is_transient(&e) => return Err(Attempt::Transient(error_chain(&e))),
            Err(e) => return Err(Attempt::Final(CallError::Fatal(error_chain(&e)))),
        };
        let status = resp.status();
        match classify(status) {
            Class::Success => Ok(resp),
            Class::LeaseLost => Err(Attempt::Final(CallError::LeaseLost)),
            Class::TooLarge => Err(Attempt::Final(CallError::TooLarge)),
            Class::Transient => Err(Attempt::Transient(describe(status, resp).await)),
            Class::Fatal => Err(Attempt::Final(CallError::Fatal(describe(status, resp).await))),
        }
    }
}

/// The answer's JSON body; an answer that is not what the contract promises is fatal.
async fn json<T: DeserializeOwned>(resp: Response) -> Result<T, CallError> {
    resp.json().await.map_err(|e| CallError::Fatal(format!("unexpected answer: {}", error_chain(&e))))
}

/// `status: error` from an error answer's `ApiError`, or its text when it has none (a proxy's
/// page), shortened.
async fn describe(status: StatusCode, resp: Response) -> String {
    let text = resp.text().await.unwrap_or_default();
    match serde_json::from_str::<ApiError>(&text) {
        Ok(api) if api.fields.is_empty() => format!("{status}: {}", api.error),
        Ok(api) => {
            let fields: Vec<String> = api.fields.iter().map(|f| format!("{}: {}", f.field, f.reason)).collect();
            format!("{status}: {} ({})", api.error, fields.join("; "))
        }
        Err(_) => {
            let text: String = text.trim().chars().take(200).collect();
            if text.is_empty() { status.to_string() } else { format!("{status}: {text}") }
        }
    }
}

/// An error with its causes, `a: b: c` (reqwest's own message hides the interesting part).
fn error_chain(err: &(dyn std::error::Error + 'static)) -> String {
    let mut out = err.to_string();
    let mut source = err.source();
    while let Some(s) = source {
        out.push_str(": ");
        out.push_str(&s.to_string());
        source = s.source();
    }
    out
}
