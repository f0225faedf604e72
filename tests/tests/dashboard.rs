//! The dashboard in a real browser: Debian's `chromium`, headless, driven through `chromedriver`
//! (both installed by `scripts/test.sh`). A real `demcal server` and `demcal worker` run a tiny
//! Box–Behnken campaign submitted through the page's form; the test watches its rows go from
//! queued to running to done without a reload, opens the analysis (ANOVA table, contour plot),
//! a run and the workers, and checks that the browser logged no error. A screenshot of each page
//! goes to `$DEMCAL_ARTIFACTS`, or `target/dashboard-screenshots/` by default.

use demcal_tests::service::{Server, Worker, token};
use demcal_tests::temp_dir;
use fantoccini::wd::WebDriverCompatibleCommand;
use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const CHROMEDRIVER: &str = "/usr/bin/chromedriver";
const CHROMIUM: &str = "/usr/bin/chromium";
/// The browser window: wide enough for the run table without scrolling sideways.
const WINDOW: (u32, u32) = (1400, 1000);
/// Longest wait for the campaign (14 tiny runs on one worker take about 4 minutes on 2 cores).
const CAMPAIGN_TIMEOUT: Duration = Duration::from_secs(900);

/// A chromedriver process on a free loopback port, in a process group of its own with the
/// browsers it starts; the whole group is killed when dropped, so a failing test leaves no
/// chromium behind.
struct Chromedriver {
    child: Child,
    url: String,
}

impl Chromedriver {
    fn start(log: &Path) -> Chromedriver {
        assert!(
            Path::new(CHROMEDRIVER).exists() && Path::new(CHROMIUM).exists(),
            "the dashboard test needs Debian's chromium and chromedriver ({CHROMIUM}, {CHROMEDRIVER}): \
             run ./scripts/test.sh, which installs them, or apt-get install chromium chromium-driver"
        );
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let child = Command::new(CHROMEDRIVER)
            .args([format!("--port={port}"), format!("--log-path={}", log.display())])
            .process_group(0)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start chromedriver");
        let url = format!("http://127.0.0.1:{port}");
        let t = Instant::now();
        while std::net::TcpStream::connect(("127.0.0.1", port)).is_err() {
            assert!(t.elapsed() < Duration::from_secs(30), "chromedriver did not listen on {url}");
            std::thread::sleep(Duration::from_millis(100));
        }
        Chromedriver { child, url }
    }
}

impl Drop for Chromedriver {
    fn drop(&mut self) {
        // The group's id is chromedriver's pid.
        demcal_tests::signal::kill_group(&self.child);
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// chromedriver's `POST /session/{id}/se/log`: the browser's console and network log since the
/// last call.
#[derive(Debug)]
struct BrowserLog;

impl WebDriverCompatibleCommand for BrowserLog {
    fn endpoint(&self, base: &url::Url, session: Option<&str>) -> Result<url::Url, url::ParseError> {
        base.join(&format!("session/{}/se/log", session.unwrap_or_default()))
    }

    fn method_and_body(&self, _: &url::Url) -> (http::Method, Option<String>) {
        (http::Method::POST, Some(json!({"type": "browser"}).to_string()))
    }
}

/// Where the screenshots go.
fn artifacts() -> PathBuf {
    let dir = match std::env::var_os("DEMCAL_ARTIFACTS") {
        Some(d) => PathBuf::from(d),
        None => {
            // target/<profile>/deps/<test> → target/dashboard-screenshots
            let exe = std::env::current_exe().unwrap();
            exe.ancestors().nth(3).expect("the target folder").join("dashboard-screenshots")
        }
    };
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Errors the page caught itself (uncaught exceptions, rejected promises, console.error), kept
/// in the window so they survive until the test reads them; installed once the page is up.
const CATCH_ERRORS: &str = "
    if (!window.__errors) {
        window.__errors = [];
        window.addEventListener('error', (e) => window.__errors.push('error: ' + e.message));
        window.addEventListener('unhandledrejection', (e) => window.__errors.push('rejection: ' + e.reason));
        const original = console.error;
        console.error = (...args) => { window.__errors.push('console.error: ' + args.join(' ')); original(...args); };
        window.__loaded = 'the page never reloaded';
    }";

struct Browser {
    c: Client,
    dir: PathBuf,
    log: Vec<Value>,
}

impl Browser {
    async fn js(&self, script: &str) -> Value {
        self.c.execute(script, vec![]).await.unwrap_or_else(|e| panic!("script failed: {e}\n{script}"))
    }

    /// Polls `script` (which returns a value) until `ok` holds, or panics after `timeout`.
    async fn until(&self, what: &str, timeout: Duration, script: &str, ok: impl Fn(&Value) -> bool) -> Value {
        let t = Instant::now();
        loop {
            let v = self.js(script).await;
            if ok(&v) {
                return v;
            }
            if t.elapsed() > timeout {
                self.shot("timeout").await;
                panic!("timed out after {timeout:?} waiting for {what}; last: {v}");
            }
            tokio::time::sleep(Duration::from_millis(250)).await;
        }
    }

    /// Waits until `css` is shown, then scrolls it to the middle of the window (clear of the
    /// form's sticky buttons), as a person would before clicking it.
    async fn visible(&self, css: &str) {
        let script = format!(
            "const e = document.querySelector({css:?}); \
             if (!e || e.offsetParent === null) return false; e.scrollIntoView({{block: 'center'}}); return true;"
        );
        self.until(css, Duration::from_secs(30), &script, |v| v == true).await;
    }

    async fn click(&self, css: &str) {
        self.visible(css).await;
        self.c.find(Locator::Css(css)).await.unwrap().click().await.unwrap_or_else(|e| panic!("click {css}: {e}"));
    }

    async fn type_into(&self, css: &str, text: &str) {
        self.visible(css).await;
        let e = self.c.find(Locator::Css(css)).await.unwrap();
        e.clear().await.unwrap();
        e.send_keys(text).await.unwrap();
    }

    async fn select(&self, css: &str, value: &str) {
        self.visible(css).await;
        self.c.find(Locator::Css(css)).await.unwrap().select_by_value(value).await.unwrap();
    }

    /// A screenshot of the whole page: the window is stretched to the page's height first.
    async fn shot(&self, name: &str) {
        let height = self.js("return document.documentElement.scrollHeight").await.as_u64().unwrap_or(1000);
        let _ = self.c.set_window_size(WINDOW.0, (height as u32 + 140).clamp(WINDOW.1, 6000)).await;
        tokio::time::sleep(Duration::from_millis(300)).await;
        let png = self.c.screenshot().await.unwrap();
        std::fs::write(self.dir.join(format!("{name}.png")), png).unwrap();
        let _ = self.c.set_window_size(WINDOW.0, WINDOW.1).await;
    }

    async fn hash(&self) -> String {
        self.js("return location.hash").await.as_str().unwrap_or_default().to_string()
    }

    /// Collects the browser's log so far.
    async fn drain_log(&mut self) {
        let entries = self.c.issue_cmd(BrowserLog).await.expect("chromedriver's browser log");
        self.log.extend(entries.as_array().cloned().unwrap_or_default());
    }
}

/// The ranges of the service tests' tiny campaign, whose piles measure.
const FACTORS: [(&str, &str, &str); 3] = [
    ("soil_soil.surface_energy", "0.1", "0.3"),
    ("soil_soil.static_friction", "0.3", "0.9"),
    ("soil_soil.rolling_friction", "0.01", "0.3"),
];

#[test]
fn the_dashboard_submits_a_campaign_shows_its_runs_live_and_its_analysis_in_a_real_browser() {
    let dir = temp_dir("dashboard");
    let shots = artifacts();
    let server = Server::start(&dir.join("demcal.sqlite"), "127.0.0.1:0", &[]);
    let submit_token = token(&server.db, "submit");
    let worker_token = token(&server.db, "worker");
    let driver = Chromedriver::start(&dir.join("chromedriver.log"));
    let rt = tokio::runtime::Builder::new_current_thread().enable_all().build().unwrap();
    rt.block_on(async {
        let mut caps = serde_json::Map::new();
        caps.insert(
            "goog:chromeOptions".into(),
            json!({
                "binary": CHROMIUM,
                "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                         format!("--window-size={},{}", WINDOW.0, WINDOW.1),
                         format!("--user-data-dir={}", dir.join("chromium-profile").display())]
            }),
        );
        caps.insert("goog:loggingPrefs".into(), json!({"browser": "ALL"}));
        let c = ClientBuilder::new(hyper_util::client::legacy::connect::HttpConnector::new())
            .capabilities(caps)
            .connect(&driver.url)
            .await
            .expect("a chromium session through chromedriver");
        let mut b = Browser { c, dir: shots.clone(), log: Vec::new() };
        let outcome = journey(&mut b, &server, &submit_token, &worker_token, &dir).await;
        b.drain_log().await;
        let _ = b.c.clone().close().await;
        // Every error the browser logged: console errors, uncaught exceptions, failed loads.
        let errors: Vec<&Value> = b.log.iter().filter(|e| e["level"] == "SEVERE").collect();
        outcome.unwrap_or_else(|e| panic!("{e}"));
        assert!(errors.is_empty(), "the browser logged errors: {errors:#?}");
    });
    eprintln!("screenshots in {}", shots.display());
}

async fn journey(
    b: &mut Browser,
    server: &Server,
    submit_token: &str,
    worker_token: &str,
    dir: &Path,
) -> Result<(), String> {
    // Without a token the page asks for one.
    b.c.goto(&format!("{}/", server.url)).await.unwrap();
    b.visible("#login-form").await;
    b.js(CATCH_ERRORS).await;
    b.shot("01-login").await;
    b.type_into("#token", submit_token).await;
    b.click("#login-form button[type=submit]").await;
    b.visible("#new-campaign").await;
    let role = b.js("return document.querySelector('.role').textContent").await;
    assert_eq!(role, "submit", "the page shows the token's role");

    // The form: the paper's four soil–soil factors are offered; make it the tiny three-factor
    // design with two centre points, and first a range the server refuses.
    b.click("#new-campaign").await;
    b.visible("#submit-form").await;
    b.type_into("#f-name", "dashboard: tiny repose BBD").await;
    b.select("#f-preset", "tiny").await;
    b.type_into("#f-design-center_points", "2").await;
    b.click("#factors tbody tr:nth-child(4) [data-action=remove-factor]").await;
    for (i, (name, low, high)) in FACTORS.iter().enumerate() {
        let row = format!("#factors tbody tr:nth-child({})", i + 1);
        b.select(&format!("{row} select"), name).await;
        b.type_into(&format!("{row} [data-role=low]"), low).await;
        b.type_into(&format!("{row} [data-role=high]"), high).await;
    }
    b.type_into("#f-target", "28").await;
    b.type_into("#factors tbody tr:nth-child(1) [data-role=low]", "0.5").await;
    b.click("#submit-campaign").await;
    let refusal = b
        .until(
            "the server's refusal beside factors[0].high",
            Duration::from_secs(20),
            "const e = document.querySelector('.field[data-field=\"factors[0].high\"] .field-error'); return e ? e.textContent : '';",
            |v| v.as_str().is_some_and(|s| !s.is_empty()),
        )
        .await;
    assert!(refusal.as_str().unwrap().contains("must be above low"), "{refusal}");
    let summary = b.js("return document.getElementById('form-errors').textContent").await;
    assert!(summary.as_str().unwrap().contains("refused 1 field"), "{summary}");
    assert_eq!(b.hash().await, "#/submit", "a refused campaign stays on the form");
    // The browser logs the refusal's 422 as a failed load: the one error this test provokes.
    b.drain_log().await;
    let before = b.log.len();
    b.log.retain(|e| {
        !(e["source"] == "network"
            && e["message"].as_str().is_some_and(|m| m.contains("/api/v1/campaigns - ") && m.contains("422")))
    });
    assert_eq!(before - b.log.len(), 1, "the refusal was the server's 422: {:#?}", b.log);
    b.shot("02-submit-refused").await;
    b.type_into("#factors tbody tr:nth-child(1) [data-role=low]", "0.1").await;
    b.click("#submit-campaign").await;
    let hash = b
        .until("the new campaign's page", Duration::from_secs(20), "return location.hash", |v| {
            v.as_str().is_some_and(|h| h.starts_with("#/campaigns/") && h.len() > 40)
        })
        .await;
    let id = hash.as_str().unwrap().trim_start_matches("#/campaigns/").to_string();
    b.visible("#runs").await;
    let n = b.js("return document.querySelectorAll('#runs tr[data-run-id]').length").await;
    assert_eq!(n, 14, "12 edge runs and 2 centre points");

    // A worker starts only now, so the page sees every run queued first.
    let _worker = Worker::start(&server.url, worker_token, "node-a", dir);
    let mut seen: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let mut running_shot = false;
    let t = Instant::now();
    loop {
        let states = b
            .js("return [...document.querySelectorAll('#runs tr[data-run-id]')].map(tr => [tr.dataset.runId, tr.dataset.state])")
            .await;
        for pair in states.as_array().unwrap() {
            let (run, state) = (pair[0].as_str().unwrap(), pair[1].as_str().unwrap());
            let history = seen.entry(run.to_string()).or_default();
            if history.last().map(String::as_str) != Some(state) {
                history.push(state.to_string());
            }
        }
        let done = seen.values().filter(|h| h.last().map(String::as_str) == Some("done")).count();
        if !running_shot && done >= 2 && seen.values().any(|h| h.last().map(String::as_str) == Some("running")) {
            b.shot("03-campaign-running").await;
            running_shot = true;
        }
        if done == 14 {
            break;
        }
        if t.elapsed() > CAMPAIGN_TIMEOUT {
            b.shot("timeout").await;
            return Err(format!("the campaign did not finish in {CAMPAIGN_TIMEOUT:?}: {seen:?}"));
        }
        tokio::time::sleep(Duration::from_millis(250)).await;
    }
    let watched = seen.values().filter(|h| h.iter().map(String::as_str).eq(["queued", "running", "done"])).count();
    assert!(watched >= 10, "most rows were seen queued, then running, then done: {seen:?}");
    assert!(seen.values().all(|h| h[0] == "queued"), "every row started queued: {seen:?}");
    assert_eq!(b.hash().await, format!("#/campaigns/{id}"));
    let marker = b.js("return window.__loaded || null").await;
    assert_eq!(marker, "the page never reloaded", "the rows changed without a reload");
    b.visible("#open-analysis").await;
    b.shot("04-campaign-done").await;

    // The analysis: the ANOVA table and a contour plot, which follows the pair selector.
    b.click("#open-analysis").await;
    b.until("the ANOVA table", Duration::from_secs(60), "return !!document.querySelector('#anova')", |v| v == true)
        .await;
    let sources =
        b.js("return [...document.querySelectorAll('#anova tbody tr td:first-child')].map(td => td.textContent)").await;
    let sources: Vec<&str> = sources.as_array().unwrap().iter().filter_map(Value::as_str).collect();
    for want in ["Model", "Residual", "Cor Total", "A-soil_soil.surface_energy"] {
        assert!(sources.contains(&want), "{want} missing from the ANOVA table: {sources:?}");
    }
    let contours = b.js("return document.querySelectorAll('#contour-plot svg path.contour').length").await;
    assert!(contours.as_u64().unwrap() >= 2, "contour lines are drawn: {contours}");
    let cells = b.js("return document.querySelectorAll('#contour-plot svg .cells rect').length").await;
    assert_eq!(cells, 40 * 40, "the filled surface");
    let title = "return document.querySelector('#contour-plot .chart-title').textContent";
    let before = b.js(title).await;
    b.select("#contour-x", "1").await;
    let after = b.until("the contour to redraw", Duration::from_secs(10), title, |v| *v != before).await;
    assert_ne!(before, after, "the pair selector redraws the plot");
    b.visible("#predicted-actual svg").await;
    b.shot("05-analysis").await;

    // A run: its charts, final picture and files.
    b.click(&format!(".crumbs a[href='#/campaigns/{id}']")).await;
    b.click("#runs tr[data-run-id] td a").await;
    b.visible("#chart-energy svg").await;
    b.until(
        "the final picture",
        Duration::from_secs(30),
        "const i = document.querySelector('#final-picture img'); return !!i && i.complete && i.naturalWidth > 0;",
        |v| v == true,
    )
    .await;
    let files = b.js("return [...document.querySelectorAll('#files a')].map(a => a.textContent)").await;
    assert!(files.as_array().unwrap().iter().any(|f| f == "result.json"), "{files}");
    let points =
        b.js("return document.querySelector('#chart-energy path.series').getAttribute('d').split('L').length").await;
    assert!(points.as_u64().unwrap() > 10, "the kinetic energy series has its points: {points}");
    b.shot("06-run").await;

    // The workers.
    b.click("[data-nav=workers]").await;
    b.visible("#workers tr[data-worker=node-a]").await;
    let done =
        b.js("return document.querySelector('#workers tr[data-worker=node-a] td:nth-child(5)').textContent").await;
    assert_eq!(done, "14");
    b.shot("07-workers").await;
    b.click("[data-nav=campaigns]").await;
    b.visible(&format!("#campaigns tr[data-campaign-id='{id}']")).await;
    b.shot("08-campaigns").await;

    let caught = b.js("return window.__errors || []").await;
    if caught.as_array().is_some_and(|a| !a.is_empty()) {
        return Err(format!("the page caught errors: {caught}"));
    }
    Ok(())
}
