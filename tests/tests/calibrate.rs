//! `demcal calibrate` end to end on the tiny preset: both stages, fits, optimum, verification,
//! field check and the report; interrupted with SIGKILL and run again, it continues its campaigns
//! from the database instead of starting over.

use demcal_tests::{data, demcal_bin, temp_dir};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

#[test]
fn calibrate_runs_the_whole_pipeline_writes_every_report_section_and_resumes_after_a_kill() {
    let dir = temp_dir("calibrate");
    let file = data("calibration-tiny.toml");
    let args =
        ["calibrate", file.to_str().unwrap(), "--data-dir", dir.to_str().unwrap(), "--workers", "2", "--threads", "1"];
    // First invocation: killed once a few design runs have finished.
    let mut first = Command::new(demcal_bin()).args(args).stdout(Stdio::piped()).stderr(Stdio::null()).spawn().unwrap();
    let mut finished = 0;
    let t0 = Instant::now();
    for line in BufReader::new(first.stdout.take().unwrap()).lines().map_while(Result::ok) {
        if line.contains("stage 1: run") {
            finished += 1;
        }
        if finished == 4 || t0.elapsed() > Duration::from_secs(300) {
            break;
        }
    }
    first.kill().unwrap();
    first.wait().unwrap();
    assert_eq!(finished, 4, "the first invocation got going");

    // Second invocation: continues and finishes.
    let out = Command::new(demcal_bin()).args(args).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("continuing campaign"), "the stage-1 campaign was picked up again:\n{text}");
    assert!(text.contains("runs already finished"), "{text}");
    assert_eq!(text.matches("submitted campaign").count(), 2, "only stage 2 and the field check are new:\n{text}");
    // The local workers ran in the data folder, and the folders of the runs the kill cut short
    // were cleared: nothing is left there.
    let left: Vec<_> = std::fs::read_dir(dir.join("work"))
        .map(|d| d.flatten().flat_map(|w| std::fs::read_dir(w.path()).into_iter().flatten().flatten()).collect())
        .unwrap_or_default();
    assert!(left.is_empty(), "run folders left behind: {:?}", left.iter().map(|e| e.path()).collect::<Vec<_>>());

    // What a researcher reads, with numbers.
    for section in [
        "ANOVA for Quadratic model",
        "Fit statistics",
        "Final equation in terms of coded factors",
        "Final equation in terms of actual factors",
        "Optimum: settings whose predicted response",
        "Verification (the paper's Table 7)",
        "Field soil throwing at the calibrated set",
    ] {
        assert!(text.contains(section), "{section} missing from the output:\n{text}");
    }
    let report = dir.join("report");
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    let html = std::fs::read_to_string(report.join("report.html")).unwrap();
    let json: serde_json::Value = serde_json::from_slice(&std::fs::read(report.join("report.json")).unwrap()).unwrap();
    for section in [
        "## Verification (Table 7)",
        "## Stage 1",
        "## Stage 2",
        "### Fit",
        "### Optimum",
        "## Field check",
        "## Provenance",
    ] {
        assert!(md.contains(section), "{section} missing from report.md");
    }
    // Self-contained: no script, nothing fetched (the SVG namespace URI is a name, not a fetch).
    for fetch in ["<script", "src=\"http", "href=\"http", "url(http", "@import"] {
        assert!(!html.contains(fetch), "report.html contains {fetch}");
    }
    assert!(html.matches("<svg").count() >= 8, "contours, predicted vs actual, residuals, verification, pictures");
    assert!(report.join("stage1-predicted-vs-actual.svg").is_file());
    for st in json["stages"].as_array().unwrap() {
        let v = &st["verification"];
        assert!(v["predicted"].as_f64().unwrap().is_finite() && v["simulated"]["n"].as_u64().unwrap() >= 1, "{v}");
        assert!(st["runs"].as_array().unwrap().iter().all(|r| r["state"] == "done" && r["seed"].is_number()));
        assert_eq!(st["runs"].as_array().unwrap().len(), 13, "nothing run twice");
    }
    let layers = &json["field"]["reports"][0]["measurement"]["layers"];
    assert_eq!(layers.as_array().unwrap().len(), 3, "{layers}");

    // Third invocation: everything is done, nothing is submitted.
    let out = Command::new(demcal_bin()).args(args).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(!text.contains("submitted campaign"), "{text}");
}
