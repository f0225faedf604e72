//! The trials as library calls: each builds its DEM world from a preset and the parameters, runs
//! it with outputs, measures the result and draws a picture of it.

pub mod field;
pub mod repose;
pub mod slide;

use crate::error::TrialError;
use crate::params::SoilParams;
use crate::preset::Preset;
use crate::report::{Progress, RunStats, TrialReport};
use crate::setup::{self, usable};
use dem_core::World;
use std::ops::ControlFlow;
use std::path::PathBuf;

/// What every trial takes.
pub struct TrialConfig<'a> {
    /// Scale.
    pub preset: Preset,
    /// Material and contact parameters (surface energies at the paper's scale).
    pub params: SoilParams,
    /// Seed of the particle factory: the same seed and parameters give the same result, whatever
    /// the thread count.
    pub seed: u64,
    /// Folder for the outputs (created when missing).
    pub out_dir: PathBuf,
    /// Whether to write VTK snapshots (the picture and the result are always written).
    pub vtk: bool,
    /// Called with progress every few hundredths of a simulated second; `Break` cancels the run.
    pub progress: &'a mut dyn FnMut(&Progress) -> ControlFlow<()>,
}

impl std::fmt::Debug for TrialConfig<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TrialConfig")
            .field("preset", &self.preset)
            .field("params", &self.params)
            .field("seed", &self.seed)
            .field("out_dir", &self.out_dir)
            .field("vtk", &self.vtk)
            .finish_non_exhaustive()
    }
}

/// A report of a trial run with no measurement yet.
pub(crate) fn new_report(
    trial: crate::report::TrialKind,
    cfg: &TrialConfig<'_>,
    cohesion_scale: f64,
    run: crate::report::RunStats,
) -> crate::report::TrialReport {
    crate::report::TrialReport {
        trial,
        preset: cfg.preset,
        seed: cfg.seed,
        params: cfg.params,
        cohesion_scale,
        response: None,
        measurement: None,
        error: None,
        run,
        files: Vec::new(),
    }
}

/// A monitor that ends a phase once the bodies are still: from `first_check` (s of simulated
/// time) on, every `every` s, it checks whether their RMS speed is below `still` (m/s).
pub(crate) fn until_still(
    still: f64,
    first_check: f64,
    every: f64,
) -> impl FnMut(&dem_core::World) -> (crate::setup::Watch, Option<f64>) {
    let mut next_check = first_check;
    move |w| {
        if w.time >= next_check {
            next_check = w.time + every;
            if rms_speed(w) < still {
                return (crate::setup::Watch::Done, None);
            }
        }
        (crate::setup::Watch::Continue, None)
    }
}

/// Root-mean-square speed of the bodies, m/s: √(2·KE / M), rotation included.
pub(crate) fn rms_speed(world: &dem_core::World) -> f64 {
    let m: f64 = world.bodies.mass.iter().sum();
    if m > 0.0 { (2.0 * world.kinetic_energy() / m).sqrt() } else { 0.0 }
}

/// One set of run statistics for the phases of a trial, in order: counts from the last, sums of
/// steps and wall time, the first outcome that is not a finish (or the last).
pub(crate) fn combine(stats: &[RunStats]) -> RunStats {
    let last = stats.last().expect("at least one phase");
    RunStats {
        particles: last.particles,
        lost_particles: stats.iter().map(|s| s.lost_particles).sum(),
        spheres: last.spheres,
        steps: stats.iter().map(|s| s.steps).sum(),
        simulated_time_s: last.simulated_time_s,
        time_step_s: last.time_step_s,
        wall_time_s: stats.iter().map(|s| s.wall_time_s).sum(),
        outcome: stats.iter().find(|s| !usable(&s.outcome)).unwrap_or(last).outcome.clone(),
    }
}

/// Writes the particles' final state as `final.vtk` (what a worker uploads as the run's snapshot,
/// and what a user opens to see why a measurement was refused) and `result.json`, and lists the
/// phase folders' files.
pub(crate) fn finish(mut report: TrialReport, world: &World, out: &std::path::Path) -> Result<TrialReport, TrialError> {
    let mut vtk = Vec::new();
    dem_core::output::vtk::write_particles(world, &mut vtk).expect("writing to memory cannot fail");
    setup::write(out, "final.vtk", &String::from_utf8(vtk).expect("VTK text is UTF-8"))?;
    report.files.push("final.vtk".into());
    let mut phases: Vec<String> = std::fs::read_dir(out)
        .map(|d| {
            d.flatten().filter(|e| e.path().is_dir()).map(|e| e.file_name().to_string_lossy().into_owned()).collect()
        })
        .unwrap_or_default();
    phases.sort();
    report.files.extend(phases.into_iter().map(|p| format!("{p}/")));
    report.files.push("result.json".into());
    let json = serde_json::to_string_pretty(&report).expect("a report serialises");
    setup::write(out, "result.json", &(json + "\n"))?;
    Ok(report)
}
