//! The trials as library calls: each builds its DEM world from a preset and the parameters, runs
//! it with outputs, measures the result and draws a picture of it.

pub mod field;
pub mod repose;
pub mod slide;

use crate::params::SoilParams;
use crate::preset::Preset;
use crate::report::Progress;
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
