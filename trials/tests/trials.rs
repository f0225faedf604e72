//! The trials end to end: real DEM runs, measured automatically.
//!
//! The default suite runs the tiny preset (seconds per run). The trend checks run the quick
//! preset with replicate seeds and take several minutes in a release build:
//! `cargo test --release -p demcal-trials --test trials -- --ignored`.

use std::ops::ControlFlow;
use std::path::PathBuf;
use trials::trial::slide::{SlideSetup, run_with};
use trials::{Measurement, Preset, SoilParams, TrialConfig, TrialKind, TrialReport, run_trial};

/// A trial's output folder (not yet made: the trial makes it), in a fresh temporary folder that
/// is removed when the value is dropped.
struct Out {
    _root: tempfile::TempDir,
    path: PathBuf,
}

fn out_dir(name: &str) -> Out {
    let root = tempfile::Builder::new().prefix(&format!("demcal-trials-{name}-")).tempdir().unwrap();
    Out { path: root.path().join("out"), _root: root }
}

/// The trial's report and its output folder.
fn run(
    kind: TrialKind,
    preset: Preset,
    params: SoilParams,
    seed: u64,
    threads: usize,
    name: &str,
) -> (TrialReport, Out) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let mut reports = 0;
    let mut progress = |_: &trials::Progress| {
        reports += 1;
        ControlFlow::Continue(())
    };
    let out = out_dir(name);
    let report = pool.install(|| {
        let mut cfg =
            TrialConfig { preset, params, seed, out_dir: out.path.clone(), vtk: false, progress: &mut progress };
        run_trial(kind, &mut cfg).unwrap()
    });
    assert!(reports > 0, "progress was reported");
    (report, out)
}

#[test]
fn slide_trial_is_reproducible_by_seed_whatever_the_thread_count_and_reports_its_cost() {
    let p = SoilParams::default();
    let (a, out) = run(TrialKind::Slide, Preset::Tiny, p, 3, 1, "slide-a");
    let (b, _) = run(TrialKind::Slide, Preset::Tiny, p, 3, 2, "slide-b");
    assert!(a.response.is_some(), "{:?}", a.error);
    assert_eq!(a.response, b.response);
    assert_eq!(a.run.steps, b.run.steps);
    assert!(a.run.particles > 10 && a.run.spheres > a.run.particles && a.run.wall_time_s > 0.0);
    let out = &out.path;
    assert!(out.join("slide.svg").is_file() && out.join("result.json").is_file());
    let svg = std::fs::read_to_string(out.join("slide.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("onset"));
}

#[test]
fn sticky_sample_slides_at_atan_mu_at_low_friction_and_never_holds_past_it() {
    // Soil–soil far stickier than soil–steel and no rolling: the sample slides as a block.
    let mut p = SoilParams::default();
    for (name, value) in [
        ("soil_soil.static_friction", 1.0),
        ("soil_soil.surface_energy", 1.0),
        ("soil_steel.rolling_friction", 0.0),
        ("soil_soil.rolling_friction", 0.3),
    ] {
        p.set(name, value).unwrap();
    }
    for mu in [0.3, 0.589] {
        p.set("soil_steel.static_friction", mu).unwrap();
        let out = out_dir(&format!("rigid-{mu}"));
        let mut progress = |_: &trials::Progress| ControlFlow::Continue(());
        let mut cfg = TrialConfig {
            preset: Preset::Tiny,
            params: p,
            seed: 5,
            out_dir: out.path.clone(),
            vtk: false,
            progress: &mut progress,
        };
        let setup = SlideSetup { tilt_rate_deg_s: 5.0, ..SlideSetup::for_preset(Preset::Tiny) };
        let r = run_with(&mut cfg, setup).unwrap();
        let angle = r.response.unwrap_or_else(|| panic!("no slide at μ = {mu}: {:?}", r.error));
        let want = mu.atan().to_degrees();
        let Some(Measurement::Slide { onset: Some(o), .. }) = &r.measurement else { panic!("{:?}", r.measurement) };
        // The trigger (one diameter down the plate) bounds the onset from above: it came 0.1°
        // below to 1.0° above atan μ = 30.5° over seeds 5–8 at μ = 0.589, this sample's base
        // clumps slipping and rolling before the block goes. The onset, the start of the
        // accelerating rise that got there, came 1.0–2.7° below atan μ over those seeds (dated
        // from the first tenth of a diameter instead, the creep before it gave 23–29°).
        assert!(angle <= o.trigger_angle_deg, "{o:?}");
        assert!((o.trigger_angle_deg - want).abs() < 1.5, "μ = {mu}: trigger at {:.2}°", o.trigger_angle_deg);
        assert!(angle > want - 1.5 && angle < want + 0.5, "μ = {mu}: slid at {angle:.2}°, atan μ = {want:.2}°");
    }
}

#[test]
fn repose_trial_is_reproducible_and_measures_a_pile_on_the_quick_preset() {
    let p = SoilParams::default();
    let (a, out) = run(TrialKind::Repose, Preset::Quick, p, 2, 2, "repose-a");
    let (b, _) = run(TrialKind::Repose, Preset::Quick, p, 2, 1, "repose-b");
    assert_eq!(a.response, b.response, "the same seed gives the same pile on 1 and 2 threads");
    let Some(Measurement::Repose(m)) = &a.measurement else { panic!("no pile measured: {:?}", a.error) };
    assert!((15.0..60.0).contains(&m.mean_deg), "{}", m.mean_deg);
    assert!(m.height_m > 0.01 && m.base_radius_m > m.height_m);
    let svg = std::fs::read_to_string(out.path.join("pile.svg")).unwrap();
    assert!(svg.starts_with("<svg") && !svg.contains("NaN"));
}

#[test]
fn field_trial_measures_three_tagged_layers_reproducibly_and_draws_them() {
    let (r, out) = run(TrialKind::Field, Preset::Tiny, SoilParams::default(), 1, 2, "field");
    let (again, _) = run(TrialKind::Field, Preset::Tiny, SoilParams::default(), 1, 1, "field-1");
    assert_eq!(r.response, again.response, "the same seed on 1 and 2 threads");
    assert_eq!(r.run.steps, again.run.steps);
    let Some(Measurement::Field(m)) = &r.measurement else { panic!("no field measurement: {:?}", r.error) };
    assert_eq!(m.layers.len(), 3);
    assert!(m.layers.iter().all(|l| l.count > 10 && l.share_displaced > 0.5), "{:?}", m.layers);
    assert!(r.response.is_some_and(|d| d > 0.0));
    assert!(out.path.join("layers.svg").is_file());
}

/// The paper's finding (§5.4): the deep layer is thrown farther along the machine direction than
/// the shallow one, and every layer moves farther along it than laterally.
#[test]
#[ignore = "quick preset: about two minutes in a release build"]
fn field_trial_moves_deeper_layers_farther_than_shallow_ones_beyond_their_scatter() {
    let (r, _) = run(TrialKind::Field, Preset::Quick, SoilParams::default(), 1, 2, "field-quick");
    let Some(Measurement::Field(m)) = &r.measurement else { panic!("no field measurement: {:?}", r.error) };
    let layer = |tag: u32| m.layers.iter().find(|l| l.tag == tag).expect("three layers");
    let (shallow, deep) = (layer(0), layer(2));
    let se =
        (shallow.sd_forward_m.powi(2) / shallow.count as f64 + deep.sd_forward_m.powi(2) / deep.count as f64).sqrt();
    let gain = deep.mean_abs_forward_m - shallow.mean_abs_forward_m;
    eprintln!(
        "shallow {:.3} m, deep {:.3} m, standard error of the difference {se:.3} m",
        shallow.mean_abs_forward_m, deep.mean_abs_forward_m
    );
    assert!(
        gain > 2.0 * se,
        "deep {:.3} m against shallow {:.3} m (SE {se:.3} m)",
        deep.mean_abs_forward_m,
        shallow.mean_abs_forward_m
    );
    assert!(m.layers.iter().all(|l| l.mean_abs_forward_m > l.mean_abs_lateral_m), "{:?}", m.layers);
}

/// The mean and the standard error of the repose angle at these parameters over `seeds`. A run
/// whose pile the measurement refuses (a flank too short to fit) is left out, as a researcher
/// would discard it; at least two must measure.
fn repose_angles(p: SoilParams, seeds: &[u64], name: &str) -> (f64, f64) {
    let a: Vec<f64> = seeds
        .iter()
        .filter_map(|&s| {
            let (r, _) = run(TrialKind::Repose, Preset::Quick, p, s, 2, &format!("{name}-{s}"));
            if r.response.is_none() {
                eprintln!("{name} seed {s}: {:?}", r.error);
            }
            r.response
        })
        .collect();
    assert!(a.len() >= 2, "{name}: only {} of {} piles measured", a.len(), seeds.len());
    let n = a.len() as f64;
    let mean = a.iter().sum::<f64>() / n;
    let sd = (a.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    (mean, sd / n.sqrt())
}

fn assert_rising(name: &str, levels: &[f64]) {
    let seeds = [1, 2, 3];
    let results: Vec<(f64, f64)> = levels
        .iter()
        .map(|&v| {
            let mut p = SoilParams::default();
            p.set(name, v).unwrap();
            repose_angles(p, &seeds, &format!("{name}-{v}"))
        })
        .collect();
    eprintln!("{name}: {results:?}");
    let (lo, hi) = (results[0], results[results.len() - 1]);
    // The rise from the lowest to the highest level beats twice the combined standard error.
    assert!(hi.0 - lo.0 > 2.0 * (lo.1.hypot(hi.1)), "{name}: {results:?}");
}

#[test]
#[ignore = "quick-preset trend with replicate seeds: minutes; run with --ignored in release"]
fn repose_angle_rises_with_rolling_friction() {
    assert_rising("soil_soil.rolling_friction", &[0.01, 0.155, 0.3]);
}

#[test]
#[ignore = "quick-preset trend with replicate seeds: minutes; run with --ignored in release"]
fn repose_angle_rises_with_surface_energy() {
    assert_rising("soil_soil.surface_energy", &[0.1, 0.2, 0.3]);
}
