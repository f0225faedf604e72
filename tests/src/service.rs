//! Real `demcal server` and `demcal worker` processes on 127.0.0.1, and a blocking client of
//! their API, for the service tests.

use crate::demcal_bin;
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A server process; killed (SIGKILL) when dropped.
#[derive(Debug)]
pub struct Server {
    child: Child,
    /// `http://127.0.0.1:PORT`.
    pub url: String,
    /// Its database file.
    pub db: PathBuf,
    /// Its stderr log.
    pub log: PathBuf,
}

impl Server {
    /// Starts `demcal server` on `db` at `listen` (`127.0.0.1:0` for a free port) with short
    /// leases, and waits until it listens.
    pub fn start(db: &Path, listen: &str, extra: &[&str]) -> Server {
        let log = db.with_extension(format!("server-{}.log", crate::unique()));
        let mut child = Command::new(demcal_bin())
            .args(["server", "--db", db.to_str().unwrap(), "--listen", listen, "--lease", "3", "--heartbeat", "0.5"])
            .args(extra)
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&log).unwrap())
            .spawn()
            .expect("start demcal server");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap()).read_line(&mut line).expect("server's first line");
        let url =
            line.trim().strip_prefix("listening on ").unwrap_or_else(|| panic!("server said {line:?}")).to_string();
        Server { child, url, db: db.to_path_buf(), log }
    }

    /// The port it listens on.
    pub fn addr(&self) -> String {
        self.url.trim_start_matches("http://").to_string()
    }

    /// SIGKILL, as a crash or an OOM kill.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.kill();
    }
}

/// Creates a token of `role` in the database.
pub fn token(db: &Path, role: &str) -> String {
    let o = Command::new(demcal_bin())
        .args(["token", "create", "--role", role, "--db", db.to_str().unwrap()])
        .output()
        .expect("demcal token create");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap().trim().to_string()
}

/// A worker process; killed when dropped.
#[derive(Debug)]
pub struct Worker {
    child: Child,
    /// Its stderr log.
    pub log: PathBuf,
}

impl Worker {
    /// Starts `demcal worker` with one thread.
    pub fn start(url: &str, token: &str, name: &str, dir: &Path) -> Worker {
        Worker::start_with(url, token, name, dir, &[])
    }

    /// Starts `demcal worker` with one thread and `extra` flags.
    pub fn start_with(url: &str, token: &str, name: &str, dir: &Path, extra: &[&str]) -> Worker {
        let log = dir.join(format!("{name}.log"));
        let child = Command::new(demcal_bin())
            .args(["worker", "--server", url, "--token", token, "--threads", "1", "--name", name, "--poll", "0.2"])
            .args(["--work-dir", dir.join(name).to_str().unwrap()])
            .args(extra)
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).unwrap())
            .spawn()
            .expect("start demcal worker");
        Worker { child, log }
    }

    /// The process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// SIGKILL.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// Sends SIGTERM and waits for the exit status.
    pub fn terminate(&mut self, within: Duration) -> Option<std::process::ExitStatus> {
        crate::signal::terminate(&self.child);
        let t = Instant::now();
        while t.elapsed() < within {
            if let Ok(Some(s)) = self.child.try_wait() {
                return Some(s);
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        None
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.kill();
    }
}

/// An answer: status and JSON body (`Null` when empty).
pub type Answer = (u16, Value);

/// A blocking client of the API.
#[derive(Debug)]
pub struct Client {
    rt: tokio::runtime::Runtime,
    http: reqwest::Client,
    base: String,
    token: Option<String>,
}

impl Client {
    /// A client of `url` with `token`.
    pub fn new(url: &str, token: Option<&str>) -> Client {
        let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
        Client { rt, http: reqwest::Client::new(), base: url.to_string(), token: token.map(str::to_string) }
    }

    /// Sends `method path` with an optional JSON body (or raw bytes).
    pub fn send(&self, method: &str, path: &str, body: Option<Value>) -> Answer {
        self.raw(method, path, body.map(|b| serde_json::to_vec(&b).unwrap()), "application/json")
    }

    /// Sends raw bytes.
    pub fn raw(&self, method: &str, path: &str, body: Option<Vec<u8>>, content_type: &str) -> Answer {
        self.rt.block_on(async {
            let m = reqwest::Method::from_bytes(method.as_bytes()).unwrap();
            let mut req = self.http.request(m, format!("{}{path}", self.base));
            if let Some(t) = &self.token {
                req = req.bearer_auth(t);
            }
            if let Some(b) = body {
                req = req.header("content-type", content_type).body(b);
            }
            let resp = req.send().await.expect("request");
            let status = resp.status().as_u16();
            let text = resp.text().await.unwrap();
            let v =
                if text.is_empty() { Value::Null } else { serde_json::from_str(&text).unwrap_or(Value::String(text)) };
            (status, v)
        })
    }

    /// GET, expecting 200.
    pub fn get(&self, path: &str) -> Value {
        let (s, v) = self.send("GET", path, None);
        assert_eq!(s, 200, "GET {path}: {v}");
        v
    }

    /// Polls `GET path` until `done` holds, or panics after `timeout`.
    pub fn wait_for(&self, path: &str, timeout: Duration, done: impl Fn(&Value) -> bool) -> Value {
        let t = Instant::now();
        loop {
            let (s, v) = self.send("GET", path, None);
            if s == 200 && done(&v) {
                return v;
            }
            assert!(t.elapsed() < timeout, "timed out waiting on {path}: last answer {s} {v}");
            std::thread::sleep(Duration::from_millis(200));
        }
    }
}
