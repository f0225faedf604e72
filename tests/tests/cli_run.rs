//! `demcal run` as a user runs it: an example scenario to files and a JSON summary, and bad
//! scenarios that end with a message naming the field.

use demcal_tests::{Scratch, demcal, stderr, stdout, temp_dir, temp_file};
use std::path::PathBuf;

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/scenarios").join(name)
}

fn path(p: &std::path::Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// An output folder that `demcal run` is to make.
fn out_dir(name: &str) -> Scratch {
    temp_dir(&format!("run-{name}")).within("out")
}

#[test]
fn run_writes_series_snapshots_and_a_json_summary() {
    let out = out_dir("drop");
    let drop = example("drop.toml");
    let o = demcal(&["run", path(&drop), "--out", path(&out), "--json", "--threads", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON summary on stdout");
    assert_eq!(v["outcome"]["outcome"], "finished");
    assert_eq!(v["particles"], 1);
    assert_eq!(v["walls"], 1);
    assert!((v["simulated_time"].as_f64().expect("time") - 0.5).abs() < 1e-9, "{v}");
    assert_eq!(v["steps"], 50_000); // 0.5 s at dt = 1e-5 s
    let files = v["files"].as_array().expect("files");
    for f in ["series.csv", "summary.json", "particles_000000.vtk", "walls_000020.vtk", "particles.vtk.series"] {
        assert!(files.iter().any(|n| n == f), "{f} not listed in {v}");
        assert!(out.join(f).exists(), "{f} not written");
    }
    let on_disk: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary.json")).expect("JSON");
    assert_eq!(on_disk["steps"], v["steps"]);
    let series = std::fs::read_to_string(out.join("series.csv")).expect("series");
    assert!(series.starts_with("time,step,kinetic_energy,potential_energy,elastic_energy,contacts,floor.fx,"));
    assert_eq!(series.lines().count(), 1 + 501, "a header and a row per millisecond");
    // Progress goes to stderr, so stdout stays pure JSON.
    assert!(stderr(&o).contains("100%"), "{}", stderr(&o));
}

#[test]
fn run_prints_a_readable_summary() {
    let out = out_dir("collide");
    let o = demcal(&["run", path(&example("collide.json")), "--out", path(&out), "--threads", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for needle in ["particles   3 (4 spheres), 1 walls", "steps       25000", "outcome     finished", "series.csv"] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
}

#[test]
fn a_bad_scenario_exits_1_with_the_field_named() {
    let text = std::fs::read_to_string(example("drop.toml")).expect("drop.toml");
    let cases = [
        (
            text.replacen("[\"soil\", \"steel\"]", "[\"soil\", \"stel\"]", 1),
            "pairs[1].materials: unknown material \"stel\"",
        ),
        (text.replacen("radius = 0.005", "radius = -0.005", 1), "particles[0].radius: must be positive, got -0.005"),
        (text.replacen("dt = 1e-5", "dt = 1e-2", 1), "simulation.dt: time step 1e-2 s exceeds the Rayleigh time step"),
        (text.replacen("[output]", "[output]\nvtk_frames = 3", 1), "unknown field `vtk_frames`"),
    ];
    for (bad, want) in cases {
        let f = temp_file("bad.toml", &bad);
        let o = demcal(&["run", path(&f), "--out", path(&out_dir("bad"))]);
        assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
        let err = stderr(&o);
        assert!(!err.contains("panicked"), "{err}");
        assert!(err.contains(want), "expected {want:?} in {err}");
    }
    let o = demcal(&["run", "no-such-scenario.toml"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("cannot read no-such-scenario.toml"), "{}", stderr(&o));
}

#[test]
fn a_diverged_run_exits_1_and_says_where() {
    let text = std::fs::read_to_string(example("drop.toml")).expect("drop.toml");
    // A second sphere created 1 mm from the first: they overlap by 9 mm and blow apart.
    let bad = text + "\n[[particles]]\nradius = 0.005\nposition = [0.001, 0, 0.105]\nmaterial = \"soil\"\n";
    let f = temp_file("diverge.toml", &bad);
    let out = out_dir("diverge");
    let o = demcal(&["run", path(&f), "--out", path(&out), "--json"]);
    assert_eq!(o.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON summary even when diverged");
    assert_eq!(v["outcome"]["outcome"], "diverged");
    assert!(stderr(&o).contains("diverged at step 1"), "{}", stderr(&o));
}
