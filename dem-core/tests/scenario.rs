//! Scenario files end to end: every example builds, the drop example gives its restitution back,
//! bad input names its field, runs are reproducible, and the outputs have the documented shape.

use dem_core::RunOutcome;
use dem_core::output::{RunSummary, run_scenario};
use dem_core::scenario::{Scenario, ScenarioError};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenarios")
}

fn example(name: &str) -> Scenario {
    Scenario::from_path(examples().join(name)).unwrap()
}

fn example_text(name: &str) -> String {
    std::fs::read_to_string(examples().join(name)).unwrap()
}

/// A fresh, empty folder under the system's temporary folder, removed when dropped.
fn temp_dir(name: &str) -> tempfile::TempDir {
    tempfile::Builder::new().prefix(&format!("demcal-scenario-test-{name}-")).tempdir().unwrap()
}

fn run(s: &Scenario, out: &Path) -> RunSummary {
    let mut world = s.build(&examples()).unwrap();
    run_scenario(&mut world, s, out, |_| ControlFlow::Continue(())).unwrap()
}

/// `series.csv` as a header and rows of numbers.
fn read_series(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    parse_series(&std::fs::read_to_string(path).unwrap())
}

fn parse_series(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(str::to_owned).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect()).collect();
    (header, rows)
}

fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let k = header.iter().position(|h| h == name).unwrap_or_else(|| panic!("no column {name}"));
    rows.iter().map(|r| r[k]).collect()
}

#[test]
fn every_example_scenario_parses_and_builds() {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(examples()).unwrap() {
        let path = entry.unwrap().path();
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ext != "toml" && ext != "json" {
            continue;
        }
        let s = Scenario::from_path(&path).unwrap_or_else(|e| panic!("{e}"));
        let w = s.build(Scenario::base_dir(&path)).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!w.bodies.is_empty(), "{}", path.display());
        names.push(path.file_name().unwrap().to_string_lossy().into_owned());
    }
    names.sort();
    for want in ["collide.json", "drop.toml", "pour.toml", "tilt.toml"] {
        assert!(names.iter().any(|n| n == want), "{want} missing from {names:?}");
    }
}

/// The sphere falls 0.1 m onto the floor and rises to e² of that: √(rebound / drop) is the
/// restitution of the soil–steel pair.
#[test]
fn drop_example_rebounds_at_its_restitution() {
    let mut s = example("drop.toml");
    s.simulation.duration = 0.25; // past the first rebound's apex at ≈ 0.215 s
    s.output.vtk = false;
    let out = temp_dir("drop");
    let summary = run(&s, out.path());
    assert!(matches!(summary.outcome, RunOutcome::Finished { .. }), "{:?}", summary.outcome);
    let (h, rows) = read_series(&out.path().join("series.csv"));
    let (z, vz) = (column(&h, &rows, "ball.z"), column(&h, &rows, "ball.vz"));
    let radius = s.particles[0].radius.unwrap();
    let drop = z[0] - radius;
    let bounce = (1..vz.len()).find(|&k| vz[k - 1] < 0.0 && vz[k] > 0.0).expect("a rebound");
    let apex = z[bounce..].iter().copied().fold(f64::NEG_INFINITY, f64::max) - radius;
    let e = (apex / drop).sqrt();
    let want = s.pairs.iter().find(|p| p.materials.contains(&"steel".to_string())).unwrap().restitution;
    // Hertzian damping maps e exactly (contact/restitution.rs); what is left is the time step
    // (≈ 70 steps per impact), the 1 ms sampling of the apex and the overlap at rest: 2 %.
    assert!((e - want).abs() < 0.02 * want, "rebound gives e = {e}, the pair says {want}");
}

fn drop_with(from: &str, to: &str) -> String {
    let text = example_text("drop.toml");
    assert!(text.contains(from), "{from:?} is not in drop.toml");
    text.replacen(from, to, 1)
}

fn build_error(text: &str) -> ScenarioError {
    match Scenario::from_toml_str(text) {
        Err(e) => e,
        Ok(s) => s.build(&examples()).unwrap_err(),
    }
}

#[test]
fn bad_input_is_refused_with_the_field_named() {
    let e = build_error(&drop_with("materials = [\"soil\", \"steel\"]", "materials = [\"soil\", \"stel\"]"));
    assert_eq!(e.to_string(), "pairs[1].materials: unknown material \"stel\" (known: soil, steel)");

    let e = build_error(&drop_with("radius = 0.005", "radius = -1"));
    assert_eq!(e.to_string(), "particles[0].radius: must be positive, got -1");

    let e = build_error(&drop_with("dt = 1e-5", "dt = 1e-3"));
    assert_eq!(e.field(), Some("simulation.dt"));
    assert!(e.to_string().contains("exceeds the Rayleigh time step"), "{e}");

    let text = drop_with("series_interval = 0.001", "series_interval = 0.001\nvtk_every = 3");
    let line = text.lines().position(|l| l.starts_with("vtk_every")).unwrap() + 1;
    let e = build_error(&text);
    let ScenarioError::Parse { line: Some(got), .. } = e else { panic!("not a parse error with a line: {e}") };
    assert_eq!(got, line);
    assert!(e.to_string().contains("unknown field `vtk_every`"), "{e}");
    assert!(e.to_string().contains(&format!("line {line}")), "{e}");
}

/// The same scenario gives the same bytes, and the thread count does not change them.
#[test]
fn a_scenario_run_twice_writes_identical_series() {
    let mut s = example("pour.toml");
    s.simulation.duration = 0.05; // falling and the first impacts on the plate
    s.factories[0].count = Some(150);
    s.output.vtk = false;
    s.output.series_interval = Some(0.002);
    let mut files = Vec::new();
    for (k, threads) in [1, 2, 2].into_iter().enumerate() {
        let out = temp_dir(&format!("repeat{k}"));
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let summary = pool.install(|| run(&s, out.path()));
        assert!(matches!(summary.outcome, RunOutcome::Finished { .. }));
        files.push(std::fs::read(out.path().join("series.csv")).unwrap());
    }
    let (h, rows) = parse_series(std::str::from_utf8(&files[0]).unwrap());
    assert!(column(&h, &rows, "contacts").iter().any(|&c| c > 0.0), "the run never reached a contact");
    assert!(files[0] == files[1] && files[1] == files[2], "series differ between runs");
}

/// The legacy VTK files hold one point per sphere with the documented fields, walls as triangles.
#[test]
fn vtk_snapshots_have_a_point_per_sphere_and_the_documented_fields() {
    let mut s = example("collide.json");
    s.simulation.duration = 0.004;
    s.output.vtk_interval = Some(0.002);
    let out = temp_dir("vtk");
    let summary = run(&s, out.path());
    assert_eq!(summary.vtk_frames, 3);
    for f in ["particles_000002.vtk", "walls_000002.vtk", "particles.vtk.series", "series.csv", "summary.json"] {
        assert!(out.path().join(f).exists(), "{f} missing");
        assert!(summary.files.iter().any(|n| n == f), "{f} not in the summary");
    }
    let text = std::fs::read_to_string(out.path().join("particles_000001.vtk")).unwrap();
    assert!(text.starts_with("# vtk DataFile Version 3.0\n"));
    assert!(text.contains("\nASCII\nDATASET POLYDATA\n"));
    let spheres = summary.spheres;
    assert_eq!(spheres, 4); // two spheres and a two-sphere dumbbell
    assert!(text.contains(&format!("\nPOINTS {spheres} double\n")), "{text}");
    assert!(text.contains(&format!("\nVERTICES {spheres} {}\n", 2 * spheres)));
    assert!(text.contains(&format!("\nPOINT_DATA {spheres}\n")));
    for field in [
        "SCALARS id int 1",
        "SCALARS sphere int 1",
        "SCALARS radius double 1",
        "VECTORS velocity double",
        "VECTORS angular_velocity double",
        "SCALARS tag unsigned_int 1",
        "SCALARS material int 1",
    ] {
        assert!(text.contains(field), "no {field:?}");
    }
    // Every point line has three numbers.
    let lines: Vec<&str> = text.lines().collect();
    let at = lines.iter().position(|l| l.starts_with("POINTS")).unwrap();
    for l in &lines[at + 1..at + 1 + spheres] {
        assert_eq!(l.split(' ').filter(|v| v.parse::<f64>().is_ok()).count(), 3, "{l}");
    }
    let walls = std::fs::read_to_string(out.path().join("walls_000000.vtk")).unwrap();
    // The closed box: 8 corners, 12 triangles.
    assert!(walls.contains("\nPOINTS 8 double\n") && walls.contains("\nPOLYGONS 12 48\n"), "{walls}");
    assert!(walls.contains("\nCELL_DATA 12\nSCALARS wall int 1\n"));
}

/// Particles created overlapping by more than half a radius blow up: the run says it diverged,
/// with its step, and writes no row of the broken state.
#[test]
fn a_diverged_run_reports_its_step_and_writes_no_broken_rows() {
    let text = drop_with("position = [0, 0, 0.105]  # m: 0.1 m above touching the floor", "position = [0, 0, 0.105]")
        + "\n[[particles]]\nradius = 0.005\nposition = [0.001, 0, 0.105]\nmaterial = \"soil\"\n";
    let s = Scenario::from_toml_str(&text).unwrap();
    let out = temp_dir("diverged");
    let summary = run(&s, out.path());
    let RunOutcome::Diverged { at_step, .. } = summary.outcome else { panic!("{:?}", summary.outcome) };
    assert!(at_step >= 1 && summary.steps == at_step, "{summary:?}");
    let (_, rows) = read_series(&out.path().join("series.csv"));
    assert!(rows.iter().flatten().all(|v| v.is_finite()));
    assert!(rows.iter().all(|r| r[1] < at_step as f64), "a row of the diverged step was written");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["outcome"]["outcome"], "diverged");
}

#[test]
fn a_particle_leaving_the_domain_is_deleted_counted_and_its_probe_goes_blank() {
    // Two spheres in free fall, one already moving down fast; the domain's floor is 5 cm down.
    let s = example("leave.toml");
    let out = temp_dir("domain");
    let summary = run(&s, out.path());
    assert_eq!(summary.outcome, RunOutcome::Finished { steps: summary.steps });
    assert_eq!((summary.particles, summary.lost_particles), (1, 1));
    // The fast sphere leaves at t ≈ 0.024 s (z = −2t − g t²/2 = −0.05 m); the slow one falls
    // 4.9 cm in the 0.1 s and stays.
    let csv = std::fs::read_to_string(out.path().join("series.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (fast, slow, time) = (col("fast.z"), col("slow.z"), col("time"));
    let mut blank_from = None;
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let t: f64 = cells[time].parse().unwrap();
        let z: f64 = cells[slow].parse().unwrap();
        assert!((z - (-0.5 * 9.81 * t * t)).abs() < 1e-6, "the slow sphere falls freely: z = {z} at t = {t}");
        match cells[fast] {
            "" => blank_from = blank_from.or(Some(t)),
            v => {
                assert!(blank_from.is_none(), "a deleted body came back at t = {t}");
                let z: f64 = v.parse().unwrap();
                assert!(z >= -0.05 - 1e-3, "the fast sphere was kept at z = {z}");
            }
        }
    }
    let t = blank_from.expect("the fast sphere's probe goes blank once it is deleted");
    assert!((0.024..0.03).contains(&t), "deleted at t = {t}");
    // The last snapshot has one sphere, and it keeps its id.
    let vtk = std::fs::read_to_string(out.path().join("particles_000002.vtk")).unwrap();
    let ids = vtk.split("SCALARS id int 1\nLOOKUP_TABLE default\n").nth(1).unwrap();
    assert_eq!(ids.lines().next(), Some("1"), "{vtk}");
    assert!(vtk.contains("POINTS 1 double"), "{vtk}");
}
