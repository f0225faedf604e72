//! The orchestration service end to end: real `demcal server` and `demcal worker` processes on
//! 127.0.0.1 with ephemeral ports and temporary databases, killed with SIGKILL where a test says
//! so, talking HTTP.

use demcal_tests::service::{Client, Server, Worker, token};
use demcal_tests::temp_dir;
use serde_json::{Value, json};
use std::collections::BTreeSet;
use std::time::Duration;

fn tiny_bbd() -> Value {
    json!({
        "name": "tiny repose BBD",
        "trial": "repose",
        "preset": "tiny",
        "factors": [
            {"name": "soil_soil.surface_energy", "low": 0.1, "high": 0.3},
            {"name": "soil_soil.static_friction", "low": 0.3, "high": 0.9},
            {"name": "soil_soil.rolling_friction", "low": 0.01, "high": 0.3}
        ],
        "design": {"kind": "box_behnken", "center_points": 2},
        "targets": [{"value": 28.0}]
    })
}

fn verification(seeds: u32) -> Value {
    json!({
        "name": "three piles",
        "trial": "repose",
        "preset": "tiny",
        "fixed": {"soil_soil.rolling_friction": 0.05},
        "design": {"kind": "verification", "seeds": seeds}
    })
}

fn finished(c: &Value) -> bool {
    c["counts"]["queued"] == 0 && c["counts"]["running"] == 0
}

#[test]
fn a_box_behnken_campaign_completes_on_two_workers_with_one_result_per_run_and_an_analysis() {
    let dir = temp_dir("bbd");
    let server = Server::start(&dir.join("demcal.sqlite"), "127.0.0.1:0", &[]);
    let submit = Client::new(&server.url, Some(&token(&server.db, "submit")));
    let wt = token(&server.db, "worker");
    let (status, c) = submit.send("POST", "/api/v1/campaigns", Some(tiny_bbd()));
    assert_eq!(status, 201, "{c}");
    assert_eq!(c["counts"]["total"], 14);
    let id = c["id"].as_str().unwrap().to_string();
    let _a = Worker::start(&server.url, &wt, "node-a", &dir);
    let _b = Worker::start(&server.url, &wt, "node-b", &dir);
    let c = submit.wait_for(&format!("/api/v1/campaigns/{id}"), Duration::from_secs(600), |c| c["analysed"] == true);
    assert_eq!(c["state"], "done", "{c}");
    assert_eq!(c["counts"]["done"], 14);
    let runs = submit.get(&format!("/api/v1/campaigns/{id}/runs"));
    let runs = runs.as_array().unwrap();
    let workers: BTreeSet<&str> = runs.iter().map(|r| r["worker"].as_str().unwrap()).collect();
    assert_eq!(workers, BTreeSet::from(["node-a", "node-b"]), "both workers took runs");
    assert!(runs.iter().all(|r| r["attempt"] == 1 && r["state"] == "done"), "one attempt, one result per run");
    let measured = runs.iter().filter(|r| r["response"].is_number()).count();
    assert!(measured >= 11, "only {measured} of 14 piles measured: the quadratic needs 10");
    assert!(runs.iter().all(|r| r["files"].as_array().unwrap().iter().any(|f| f == "result.json")));
    // The uploaded result is served back.
    let (s, _) =
        submit.send("GET", &format!("/api/v1/runs/{}/files/result.json", runs[0]["id"].as_str().unwrap()), None);
    assert_eq!(s, 200);
    let a = submit.get(&format!("/api/v1/campaigns/{id}/analysis"));
    assert_eq!(a["kind"], "fit");
    assert!(a["analysis"]["anova"]["rows"].is_array() || a["analysis"]["anova"].is_object(), "{a}");
    // The optimum and a verification of it.
    let (s, o) = submit.send("POST", &format!("/api/v1/campaigns/{id}/optimum"), Some(json!({})));
    assert_eq!(s, 200, "{o}");
    assert!(!o["optimum"]["solutions"].as_array().unwrap().is_empty());
    let workers = submit.get("/api/v1/workers");
    assert!(workers.as_array().unwrap().iter().map(|w| w["runs_done"].as_u64().unwrap()).sum::<u64>() == 14);
    let metrics = reqwest_text(&format!("{}/metrics", server.url));
    assert!(metrics.contains("demcal_jobs{state=\"done\"} 14"), "{metrics}");
}

/// Sends a POST with a `len`-byte body of spaces over a raw socket and returns the answer.
fn declare_body(addr: &str, token: &str, path: &str, len: usize) -> String {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(s, "POST {path} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/json\r\nAuthorization: Bearer {token}\r\nContent-Length: {len}\r\n\r\n").unwrap();
    // The server stops reading past its limit and answers; writing the rest may then fail.
    let chunk = vec![b' '; 64 << 10];
    for _ in 0..len / chunk.len() {
        if s.write_all(&chunk).is_err() {
            break;
        }
    }
    let mut buf = vec![0u8; 4096];
    let n = s.read(&mut buf).unwrap_or(0);
    String::from_utf8_lossy(&buf[..n]).into_owned()
}

fn reqwest_text(url: &str) -> String {
    let c = Client::new("", None);
    match c.send("GET", url, None).1 {
        Value::String(s) => s,
        other => other.to_string(),
    }
}

#[test]
fn a_killed_workers_job_is_reclaimed_and_finished_by_another_and_its_late_result_refused() {
    let dir = temp_dir("kill-worker");
    let server = Server::start(&dir.join("demcal.sqlite"), "127.0.0.1:0", &[]);
    let submit = Client::new(&server.url, Some(&token(&server.db, "submit")));
    let wt = token(&server.db, "worker");
    let (_, c) = submit.send("POST", "/api/v1/campaigns", Some(verification(1)));
    let id = c["id"].as_str().unwrap().to_string();
    let mut a = Worker::start(&server.url, &wt, "doomed", &dir);
    let runs = submit
        .wait_for(&format!("/api/v1/campaigns/{id}/runs"), Duration::from_secs(60), |r| r[0]["state"] == "running");
    let run = runs[0]["id"].as_str().unwrap().to_string();
    assert_eq!(runs[0]["worker"], "doomed");
    a.kill();
    let _b = Worker::start(&server.url, &wt, "survivor", &dir);
    let c = submit.wait_for(&format!("/api/v1/campaigns/{id}"), Duration::from_secs(120), finished);
    assert_eq!(c["state"], "done", "{c}");
    let r = submit.get(&format!("/api/v1/runs/{run}"));
    assert_eq!((r["worker"].as_str(), r["attempt"].as_u64()), (Some("survivor"), Some(2)), "{r}");
    // The killed attempt's result, arriving late, is fenced out.
    let worker = Client::new(&server.url, Some(&wt));
    let late = json!({"attempt": 1, "report": {"response": 1.0}});
    let (s, body) = worker.send("POST", &format!("/api/v1/jobs/{run}/complete"), Some(late));
    assert_eq!(s, 409, "{body}");
    assert_ne!(submit.get(&format!("/api/v1/runs/{run}"))["response"], 1.0);
}

#[test]
fn a_server_killed_mid_campaign_restarts_on_its_file_and_the_campaign_completes_without_loss() {
    let dir = temp_dir("kill-server");
    let db = dir.join("demcal.sqlite");
    let mut server = Server::start(&db, "127.0.0.1:0", &[]);
    let addr = server.addr();
    let submit_token = token(&db, "submit");
    let wt = token(&db, "worker");
    let submit = Client::new(&server.url, Some(&submit_token));
    let (_, c) = submit.send("POST", "/api/v1/campaigns", Some(verification(4)));
    let id = c["id"].as_str().unwrap().to_string();
    let _w = Worker::start(&server.url, &wt, "steady", &dir);
    submit.wait_for(&format!("/api/v1/campaigns/{id}"), Duration::from_secs(120), |c| {
        c["counts"]["done"].as_u64() >= Some(1)
    });
    server.kill();
    std::thread::sleep(Duration::from_secs(1));
    let server = Server::start(&db, &addr, &[]);
    let submit = Client::new(&server.url, Some(&submit_token));
    let c = submit.wait_for(&format!("/api/v1/campaigns/{id}"), Duration::from_secs(300), finished);
    assert_eq!(c["state"], "done", "{c}");
    let runs = submit.get(&format!("/api/v1/campaigns/{id}/runs"));
    let runs = runs.as_array().unwrap();
    assert_eq!(runs.len(), 4, "nothing lost or duplicated");
    let seeds: BTreeSet<u64> = runs.iter().map(|r| r["seed"].as_u64().unwrap()).collect();
    assert_eq!(seeds.len(), 4);
    assert!(runs.iter().all(|r| r["state"] == "done"));
    let done_events = submit
        .wait_for(&format!("/api/v1/campaigns/{id}/analysis"), Duration::from_secs(30), |a| a["kind"] == "replicates");
    assert_eq!(
        done_events["replicates"]["n"].as_u64().unwrap()
            + done_events["replicates"]["excluded"].as_array().unwrap().len() as u64,
        4
    );
}

#[test]
fn requests_without_the_right_token_are_refused() {
    let dir = temp_dir("auth");
    let server = Server::start(&dir.join("demcal.sqlite"), "127.0.0.1:0", &[]);
    let anonymous = Client::new(&server.url, None);
    let stranger = Client::new(&server.url, Some("dmc_0123456789"));
    let read = Client::new(&server.url, Some(&token(&server.db, "read")));
    let worker = Client::new(&server.url, Some(&token(&server.db, "worker")));
    let submit = Client::new(&server.url, Some(&token(&server.db, "submit")));
    assert_eq!(anonymous.send("GET", "/api/v1/campaigns", None).0, 401);
    assert_eq!(stranger.send("GET", "/api/v1/campaigns", None).0, 401);
    assert_eq!(anonymous.send("POST", "/api/v1/campaigns", Some(verification(1))).0, 401);
    assert_eq!(read.send("GET", "/api/v1/campaigns", None).0, 200);
    assert_eq!(read.send("POST", "/api/v1/campaigns", Some(verification(1))).0, 403);
    assert_eq!(worker.send("POST", "/api/v1/campaigns", Some(verification(1))).0, 403);
    let claim = json!({"worker_id": "01a28170-0558-71f5-9628-9cdf3e576f51", "worker_name": "x"});
    assert_eq!(submit.send("POST", "/api/v1/jobs/claim", Some(claim.clone())).0, 403);
    assert_eq!(read.send("POST", "/api/v1/jobs/claim", Some(claim.clone())).0, 403);
    assert_eq!(worker.send("POST", "/api/v1/jobs/claim", Some(claim)).0, 204, "nothing queued");
    assert_eq!(submit.send("POST", "/api/v1/tokens", Some(json!({"role": "admin"}))).0, 403);
    let (s, body) = anonymous.send("GET", "/api/v1/campaigns", None);
    assert!(body["error"].as_str().unwrap().contains("token"), "{s} {body}");
    // With --open-read, reads pass and writes still need their role.
    let open = Server::start(&dir.join("open.sqlite"), "127.0.0.1:0", &["--open-read"]);
    let anonymous = Client::new(&open.url, None);
    assert_eq!(anonymous.send("GET", "/api/v1/campaigns", None).0, 200);
    assert_eq!(anonymous.send("POST", "/api/v1/campaigns", Some(verification(1))).0, 401);
}

#[test]
fn bad_specs_are_refused_naming_each_field_and_nothing_is_stored() {
    let dir = temp_dir("bad");
    let server = Server::start(&dir.join("demcal.sqlite"), "127.0.0.1:0", &[]);
    let submit_token = token(&server.db, "submit");
    let submit = Client::new(&server.url, Some(&submit_token));
    let (s, _) = submit.send("POST", "/api/v1/campaigns", Some(verification(2)));
    assert_eq!(s, 201);
    let mut bad = tiny_bbd();
    bad["trial"] = json!("drop-test");
    bad["factors"][0]["low"] = json!(0.5);
    bad["factors"][1]["name"] = json!("soil_soil.glue");
    bad["design"]["center_points"] = json!(10_000);
    let (s, body) = submit.send("POST", "/api/v1/campaigns", Some(bad));
    assert_eq!(s, 422, "{body}");
    let fields: Vec<&str> = body["fields"].as_array().unwrap().iter().map(|f| f["field"].as_str().unwrap()).collect();
    for want in ["trial", "factors[0].high", "factors[1].name"] {
        assert!(fields.contains(&want), "{want} missing from {body}");
    }
    let mut few = tiny_bbd();
    few["factors"].as_array_mut().unwrap().truncate(2);
    let (s, body) = submit.send("POST", "/api/v1/campaigns", Some(few));
    assert_eq!((s, body["fields"][0]["field"].as_str()), (422, Some("factors")), "{body}");
    let mut none = tiny_bbd();
    none["factors"] = json!([]);
    assert_eq!(submit.send("POST", "/api/v1/campaigns", Some(none)).0, 422);
    let mut centre = tiny_bbd();
    centre["design"]["center_points"] = json!(10_000);
    let (s, body) = submit.send("POST", "/api/v1/campaigns", Some(centre));
    assert_eq!((s, body["fields"][0]["field"].as_str()), (422, Some("design.center_points")), "{body}");
    let mut unknown = tiny_bbd();
    unknown["colour"] = json!("red");
    let (s, body) = submit.send("POST", "/api/v1/campaigns", Some(unknown));
    assert_eq!(s, 422, "{body}");
    assert!(body["fields"][0]["reason"].as_str().unwrap().contains("colour"), "{body}");
    let (s, _) = submit.raw("POST", "/api/v1/campaigns", Some(b"{not json".to_vec()), "application/json");
    assert_eq!(s, 400);
    // An oversized body is refused once it passes the limit.
    let answer = declare_body(&server.addr(), &submit_token, "/api/v1/campaigns", 2 << 20);
    assert!(answer.starts_with("HTTP/1.1 413"), "{answer}");
    let list = submit.get("/api/v1/campaigns");
    assert_eq!(list.as_array().unwrap().len(), 1, "only the good campaign is stored");
    assert_eq!(list[0]["counts"]["total"], 2);
}

#[test]
fn the_openapi_document_lists_every_route() {
    let dir = temp_dir("openapi");
    let server = Server::start(&dir.join("demcal.sqlite"), "127.0.0.1:0", &[]);
    let doc = Client::new(&server.url, None).get("/api/v1/openapi.json");
    assert!(doc["openapi"].as_str().unwrap().starts_with("3."));
    for path in [
        "/api/v1/campaigns",
        "/api/v1/campaigns/{id}",
        "/api/v1/campaigns/{id}/runs",
        "/api/v1/campaigns/{id}/analysis",
        "/api/v1/campaigns/{id}/optimum",
        "/api/v1/campaigns/{id}/verify",
        "/api/v1/jobs/claim",
        "/api/v1/jobs/{id}/heartbeat",
        "/api/v1/jobs/{id}/complete",
        "/api/v1/events",
        "/metrics",
        "/healthz",
    ] {
        assert!(doc["paths"][path].is_object(), "{path} missing");
    }
    assert!(doc["components"]["schemas"]["CampaignSpec"].is_object());
}

fn quick_pile() -> Value {
    json!({
        "name": "one quick pile",
        "trial": "repose",
        "preset": "quick",
        "design": {"kind": "verification", "seeds": 1}
    })
}

#[test]
fn a_terminated_worker_gives_its_unfinished_job_back_after_the_grace() {
    let dir = temp_dir("sigterm");
    let server = Server::start(&dir.join("demcal.sqlite"), "127.0.0.1:0", &[]);
    let submit = Client::new(&server.url, Some(&token(&server.db, "submit")));
    let wt = token(&server.db, "worker");
    let (_, c) = submit.send("POST", "/api/v1/campaigns", Some(quick_pile()));
    let id = c["id"].as_str().unwrap().to_string();
    let mut w = Worker::start_with(&server.url, &wt, "leaving", &dir, &["--grace", "1"]);
    submit.wait_for(&format!("/api/v1/campaigns/{id}/runs"), Duration::from_secs(60), |r| r[0]["state"] == "running");
    let status = w.terminate(Duration::from_secs(30)).expect("the worker exits within the grace and a little");
    assert!(status.success(), "{status:?}");
    let runs = submit.get(&format!("/api/v1/campaigns/{id}/runs"));
    assert_eq!((runs[0]["state"].as_str(), runs[0]["attempt"].as_u64()), (Some("queued"), Some(1)), "{runs}");
    assert_eq!(runs[0]["error"], Value::Null, "a release is not a failure");
}

#[test]
fn a_cancelled_campaign_stops_its_running_job_at_the_next_heartbeat() {
    let dir = temp_dir("cancel");
    let server = Server::start(&dir.join("demcal.sqlite"), "127.0.0.1:0", &[]);
    let submit = Client::new(&server.url, Some(&token(&server.db, "submit")));
    let wt = token(&server.db, "worker");
    let mut spec = quick_pile();
    spec["design"]["seeds"] = json!(3);
    let (_, c) = submit.send("POST", "/api/v1/campaigns", Some(spec));
    let id = c["id"].as_str().unwrap().to_string();
    let _w = Worker::start(&server.url, &wt, "busy", &dir);
    submit.wait_for(&format!("/api/v1/campaigns/{id}/runs"), Duration::from_secs(60), |r| r[0]["state"] == "running");
    let (s, c) = submit.send("POST", &format!("/api/v1/campaigns/{id}/cancel"), Some(json!({})));
    assert_eq!((s, c["state"].as_str()), (200, Some("cancelled")), "{c}");
    let runs = submit.wait_for(&format!("/api/v1/campaigns/{id}/runs"), Duration::from_secs(20), |r| {
        r.as_array().unwrap().iter().all(|r| r["state"] == "cancelled")
    });
    assert_eq!(runs.as_array().unwrap().len(), 3);
    let workers = submit.get("/api/v1/workers");
    assert_eq!(workers[0]["current_run"], Value::Null, "the worker let go of it: {workers}");
    assert_eq!(submit.send("POST", &format!("/api/v1/campaigns/{id}/cancel"), Some(json!({}))).0, 409);
}

#[test]
fn events_stream_every_state_change_as_server_sent_events() {
    use std::io::{BufRead, BufReader, Write};
    let dir = temp_dir("sse");
    let server = Server::start(&dir.join("demcal.sqlite"), "127.0.0.1:0", &[]);
    let read = token(&server.db, "read");
    let submit = Client::new(&server.url, Some(&token(&server.db, "submit")));
    let (_, c) = submit.send("POST", "/api/v1/campaigns", Some(verification(2)));
    let id = c["id"].as_str().unwrap().to_string();
    let mut s = std::net::TcpStream::connect(server.addr()).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    write!(s, "GET /api/v1/campaigns/{id}/events?after=0 HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer {read}\r\n\r\n")
        .unwrap();
    let mut lines = BufReader::new(s).lines();
    let status = lines.next().unwrap().unwrap();
    assert!(status.contains("200"), "{status}");
    let mut events = Vec::new();
    // The stream starts with the campaign's creation; a cancel follows live.
    let _ = submit.send("POST", &format!("/api/v1/campaigns/{id}/cancel"), Some(json!({})));
    for line in lines.map_while(Result::ok) {
        if let Some(data) = line.strip_prefix("data: ") {
            let e: Value = serde_json::from_str(data).unwrap();
            assert_eq!(e["campaign_id"], id.as_str());
            events.push(e["data"]["state"].as_str().unwrap_or("").to_string());
            if events.len() == 2 {
                break;
            }
        }
    }
    assert_eq!(events, ["running", "cancelled"]);
}
