//! The dashboard's parts of the API over a real socket: the page and its files, `whoami`, the
//! token cookie for reads, the catalog, a run's time series and its final picture.

use crate::serve::{ServerConfig, bind};
use crate::store::QueuePolicy;
use reqwest::StatusCode;
use reqwest::header::{AUTHORIZATION, CONTENT_SECURITY_POLICY, CONTENT_TYPE, COOKIE, ETAG, IF_NONE_MATCH};
use serde_json::{Value, json};
use std::io::Write;
use wire::Role;

struct App {
    url: String,
    state: super::Shared,
    http: reqwest::Client,
    _dir: tempfile::TempDir,
    _task: tokio::task::JoinHandle<()>,
}

async fn start(open_read: bool) -> App {
    let dir = tempfile::tempdir().unwrap();
    let config = ServerConfig {
        db: dir.path().join("demcal.sqlite"),
        listen: "127.0.0.1:0".parse().unwrap(),
        policy: QueuePolicy::default(),
        open_read,
    };
    let bound = bind(&config).await.unwrap();
    let url = format!("http://{}", bound.addr);
    let state = bound.state();
    let task = tokio::spawn(async move {
        let _ = bound.serve(std::future::pending()).await;
    });
    App { url, state, http: reqwest::Client::new(), _dir: dir, _task: task }
}

impl App {
    async fn token(&self, role: Role) -> String {
        self.state.store.create_token(role, None).await.unwrap().1
    }

    async fn get(&self, path: &str, headers: &[(reqwest::header::HeaderName, String)]) -> reqwest::Response {
        let mut req = self.http.get(format!("{}{path}", self.url));
        for (k, v) in headers {
            req = req.header(k, v);
        }
        req.send().await.unwrap()
    }
}

fn bearer(t: &str) -> (reqwest::header::HeaderName, String) {
    (AUTHORIZATION, format!("Bearer {t}"))
}

fn cookie(t: &str) -> (reqwest::header::HeaderName, String) {
    (COOKIE, format!("other=1; {}={t}", super::COOKIE))
}

#[tokio::test]
async fn the_page_and_its_files_are_served_from_the_binary_with_their_types_and_policy() {
    let app = start(false).await;
    let page = app.get("/", &[]).await;
    assert_eq!(page.status(), StatusCode::OK, "the page itself needs no token");
    assert!(page.headers()[CONTENT_TYPE].to_str().unwrap().starts_with("text/html"));
    assert!(page.headers()[CONTENT_SECURITY_POLICY].to_str().unwrap().contains("script-src 'self'"));
    assert!(page.text().await.unwrap().contains("/ui/app.js"));
    for asset in crate::dashboard::ASSETS {
        let r = app.get(&format!("/ui/{}", asset.path), &[]).await;
        assert_eq!(r.status(), StatusCode::OK, "{}", asset.path);
        assert_eq!(r.headers()[CONTENT_TYPE], asset.content_type, "{}", asset.path);
        assert_eq!(r.text().await.unwrap(), asset.body);
    }
    let js = app.get("/ui/app.js", &[]).await;
    let tag = js.headers()[ETAG].to_str().unwrap().to_string();
    let again = app.get("/ui/app.js", &[(IF_NONE_MATCH, tag)]).await;
    assert_eq!(again.status(), StatusCode::NOT_MODIFIED, "revalidated, not sent again");
    assert_eq!(app.get("/ui/nothing.js", &[]).await.status(), StatusCode::NOT_FOUND);
    assert_eq!(app.get("/ui/../Cargo.toml", &[]).await.status(), StatusCode::NOT_FOUND);
}

#[tokio::test]
async fn whoami_names_the_role_of_a_token_and_is_public() {
    let app = start(false).await;
    let submit = app.token(Role::Submit).await;
    let me: Value = app.get("/api/v1/whoami", &[bearer(&submit)]).await.json().await.unwrap();
    assert_eq!(me, json!({"role": "submit", "open_read": false}));
    let me: Value = app.get("/api/v1/whoami", &[]).await.json().await.unwrap();
    assert_eq!(me, json!({"role": null, "open_read": false}), "a page learns it must log in");
    assert_eq!(app.get("/api/v1/whoami", &[bearer("dmc_nope")]).await.status(), StatusCode::UNAUTHORIZED);
    let read = app.token(Role::Read).await;
    let me: Value = app.get("/api/v1/whoami", &[cookie(&read)]).await.json().await.unwrap();
    assert_eq!(me["role"], "read", "the dashboard's cookie names the token too");
    let open = start(true).await;
    let me: Value = open.get("/api/v1/whoami", &[]).await.json().await.unwrap();
    assert_eq!(me, json!({"role": null, "open_read": true}));
    assert_eq!(open.get("/api/v1/whoami", &[bearer("dmc_nope")]).await.status(), StatusCode::UNAUTHORIZED);
}

#[tokio::test]
async fn the_token_cookie_opens_reads_and_event_streams_but_never_writes() {
    let app = start(false).await;
    let submit = app.token(Role::Submit).await;
    assert_eq!(app.get("/api/v1/campaigns", &[]).await.status(), StatusCode::UNAUTHORIZED);
    assert_eq!(app.get("/api/v1/campaigns", &[cookie(&submit)]).await.status(), StatusCode::OK);
    assert_eq!(app.get("/api/v1/campaigns", &[cookie("dmc_unknown")]).await.status(), StatusCode::UNAUTHORIZED);
    let events = app.get("/api/v1/events", &[cookie(&submit)]).await;
    assert_eq!(events.status(), StatusCode::OK, "an EventSource sends the cookie");
    assert!(events.headers()[CONTENT_TYPE].to_str().unwrap().starts_with("text/event-stream"));
    drop(events);
    let spec =
        json!({"name": "x", "trial": "repose", "preset": "tiny", "design": {"kind": "verification", "seeds": 1}});
    let post = |headers: Vec<(reqwest::header::HeaderName, String)>| {
        let mut req = app.http.post(format!("{}/api/v1/campaigns", app.url)).json(&spec);
        for (k, v) in headers {
            req = req.header(k, v);
        }
        req.send()
    };
    assert_eq!(
        post(vec![cookie(&submit)]).await.unwrap().status(),
        StatusCode::UNAUTHORIZED,
        "a cookie is no write token"
    );
    assert_eq!(post(vec![bearer(&submit)]).await.unwrap().status(), StatusCode::CREATED);
}

#[tokio::test]
async fn the_catalog_offers_what_the_planner_accepts() {
    let app = start(true).await;
    let c: Value = app.get("/api/v1/catalog", &[]).await.json().await.unwrap();
    let names: Vec<&str> = c["parameters"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap()).collect();
    for n in &names {
        assert!(trials::SoilParams::default().get(n).is_ok(), "{n}");
    }
    assert_eq!(c["trials"].as_array().unwrap().len(), 3);
    assert!(c["presets"].as_array().unwrap().iter().any(|p| p["name"] == "tiny"));
    let doc: Value = app.get("/api/v1/openapi.json", &[]).await.json().await.unwrap();
    for path in ["/api/v1/catalog", "/api/v1/whoami", "/api/v1/runs/{id}/progress", "/api/v1/runs/{id}/picture.svg"] {
        assert!(doc["paths"][path].is_object(), "{path} missing from the OpenAPI document");
    }
}

fn gz(text: &str) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(text.as_bytes()).unwrap();
    e.finish().unwrap()
}

#[tokio::test]
async fn a_runs_time_series_and_final_picture_are_served() {
    let app = start(true).await;
    let spec: wire::CampaignSpec = serde_json::from_value(json!({
        "name": "one pile", "trial": "repose", "preset": "tiny", "design": {"kind": "verification", "seeds": 1}
    }))
    .unwrap();
    let view = super::campaigns::submit(&app.state, spec, None).await.unwrap();
    let store = &app.state.store;
    let policy = QueuePolicy::default();
    let crate::store::ClaimOutcome::Job(job) = store.claim(uuid::Uuid::now_v7(), "w", &policy).await.unwrap() else {
        panic!("a job")
    };
    let run = job.run_id;
    assert_eq!(app.get(&format!("/api/v1/runs/{run}/picture.svg"), &[]).await.status(), StatusCode::NOT_FOUND);
    let beat: wire::Progress = serde_json::from_value(json!({
        "attempt": job.attempt, "fraction": 0.2, "sim_time_s": 0.2, "kinetic_energy_j": 1e-3, "elapsed_s": 1.0,
        "samples": [
            {"fraction": 0.1, "sim_time_s": 0.1, "kinetic_energy_j": 2e-3, "elapsed_s": 0.5},
            {"fraction": 0.2, "sim_time_s": 0.2, "kinetic_energy_j": 1e-3, "angle_deg": 31.0, "elapsed_s": 1.0}
        ]
    }))
    .unwrap();
    store.heartbeat(run, &beat, &policy).await.unwrap();
    let series: Value = app.get(&format!("/api/v1/runs/{run}/progress"), &[]).await.json().await.unwrap();
    assert_eq!(series.as_array().unwrap().len(), 2);
    assert_eq!(series[1]["angle_deg"], 31.0);
    let vtk = "# vtk DataFile Version 3.0\ndemcal particles t=1.0 step=1\nASCII\nDATASET POLYDATA\nPOINTS 2 double\n\
               0 0 0.002\n0.004 0 0.002\nPOINT_DATA 2\nSCALARS radius double 1\nLOOKUP_TABLE default\n0.002\n0.002\n";
    store.put_file(run, job.attempt, "final.vtk.gz", &gz(vtk)).await.unwrap();
    store.complete(run, job.attempt, &json!({"response": 30.0, "measurement": null})).await.unwrap();
    let pic = app.get(&format!("/api/v1/runs/{run}/picture.svg"), &[]).await;
    assert_eq!(pic.status(), StatusCode::OK);
    assert_eq!(pic.headers()[CONTENT_TYPE], "image/svg+xml");
    let svg = pic.text().await.unwrap();
    assert_eq!(svg.matches("<circle").count(), 4, "two spheres in each of two views: {svg}");
    assert!(svg.contains("not measured"), "a report without a measurement says so");
    assert_eq!(view.counts.total, 1);
}

#[tokio::test]
async fn an_open_event_stream_does_not_hold_the_shutdown() {
    let dir = tempfile::tempdir().unwrap();
    let config = ServerConfig {
        db: dir.path().join("demcal.sqlite"),
        listen: "127.0.0.1:0".parse().unwrap(),
        policy: QueuePolicy::default(),
        open_read: true,
    };
    let bound = bind(&config).await.unwrap();
    let url = format!("http://{}/api/v1/events", bound.addr);
    let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
    let server = tokio::spawn(bound.serve(async move {
        let _ = stopped.await;
    }));
    // A dashboard's stream, open and idle.
    let stream = reqwest::get(&url).await.unwrap();
    assert_eq!(stream.status(), StatusCode::OK);
    stop.send(()).unwrap();
    let ended = tokio::time::timeout(std::time::Duration::from_secs(5), server).await;
    assert!(ended.is_ok(), "the server still waits on the open stream");
    drop(stream);
}
