//! Shared set-up of the trials: soil particles from a factory, and the run loop with outputs.

use crate::error::TrialError;
use crate::report::{Progress, RunStats};
use dem_core::clump::ShapeMix;
use dem_core::factory::{Factory, Region, SizeDistribution, Target};
use dem_core::math::Vec3;
use dem_core::output::{RunProgress, Stop, run_scenario};
use dem_core::scenario::{OutputSpec, Scenario, Simulation};
use dem_core::{RunOutcome, World};
use std::ops::ControlFlow;
use std::path::Path;

/// Material index of the soil in every trial world.
pub const SOIL: usize = 0;
/// Material index of the steel.
pub const STEEL: usize = 1;

/// Fills `region` with the paper's soil clumps (its three shapes by its mass fractions, see
/// [`ShapeMix::paper_soil`]) of sphere radius `radius` up to `mass` kg, avoiding the spheres
/// already in the world; returns the number of bodies added.
pub fn add_soil(
    world: &mut World,
    region: Region,
    radius: f64,
    mass: f64,
    seed: u64,
    tag: u32,
) -> Result<usize, TrialError> {
    let mix = ShapeMix::paper_soil(radius).map_err(dem_core::factory::FactoryError::from)?;
    let density = world.materials().material(SOIL).density;
    let existing: Vec<(Vec3, f64)> =
        world.spheres.position.iter().copied().zip(world.spheres.radius.iter().copied()).collect();
    let factory = Factory::new(region, mix, SizeDistribution::Fixed(1.0), Target::Mass(mass), density)
        .with_seed(seed)
        .with_tag(tag)
        .with_existing(existing);
    let placed = factory.generate()?;
    // Placed bodies are in their templates' principal frames: add them as they are.
    let bodies = factory.body_templates();
    let mut unit_inertia = Vec::new();
    for (t, _) in factory.mix.entries() {
        unit_inertia.push(t.mass_properties(1.0).map_err(dem_core::factory::FactoryError::from)?.inertia_principal);
    }
    for p in &placed {
        let s = p.scale;
        let spheres: Vec<(Vec3, f64)> = bodies[p.template].spheres().iter().map(|(o, r)| (o * s, r * s)).collect();
        let inertia = unit_inertia[p.template] * density * s.powi(5);
        world.add_body(&spheres, p.mass, inertia, p.position, p.orientation, Vec3::zeros(), SOIL, p.tag)?;
    }
    // The factory places bodies in random order. Sorted along a space-filling curve, neighbours
    // share cache lines and most contacts fall inside one block of the pair pass (the peer
    // benchmark with its spheres shuffled took 13 % longer at 20,000 spheres on one thread, and
    // 20 % at 80,000 on two). A later fill of a running world is sorted in with the bodies already
    // there, whose contacts keep their state. Bodies keep their ids, by which trials follow them.
    world.sort_spatially();
    Ok(placed.len())
}

/// What a trial's monitor says after a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Watch {
    /// Go on.
    Continue,
    /// The trial has what it needs.
    Done,
}

/// Runs `world` for at most `cap` s of simulated time (from its current time), writing VTK
/// snapshots every `vtk_interval` s (none when `None`) and series rows every `series_interval`
/// s into `out_dir`. `monitor` is called after every step with the world and returns whether to
/// go on, and an angle estimate for progress reports; `progress` gets a report every
/// `report_every` s of simulated time. `cancel` is polled at each report.
#[allow(clippy::too_many_arguments)]
pub fn run(
    world: &mut World,
    cap: f64,
    out_dir: &Path,
    vtk_interval: Option<f64>,
    series_interval: f64,
    report_every: f64,
    mut monitor: impl FnMut(&World) -> (Watch, Option<f64>),
    progress: &mut dyn FnMut(&Progress) -> ControlFlow<()>,
) -> Result<RunStats, TrialError> {
    let start = world.time;
    let scenario = Scenario {
        simulation: Simulation {
            duration: start + cap,
            dt: None,
            gravity: [0.0, 0.0, -9.81],
            seed: 0,
            // Unused here: this scenario only drives the outputs of a world already built.
            sort_interval: dem_core::DEFAULT_SORT_INTERVAL,
        },
        materials: Vec::new(),
        pairs: Vec::new(),
        templates: Vec::new(),
        particles: Vec::new(),
        factories: Vec::new(),
        walls: Vec::new(),
        domain: None,
        output: OutputSpec {
            vtk: vtk_interval.is_some(),
            vtk_interval,
            series_interval: Some(series_interval),
            probes: Vec::new(),
        },
    };
    let mut next_report = start;
    let callback = |p: &RunProgress<'_>| {
        let (watch, angle) = monitor(p.world);
        let done = matches!(watch, Watch::Done);
        if p.world.time >= next_report || done {
            next_report = p.world.time + report_every;
            let report = Progress {
                fraction: ((p.world.time - start) / cap).clamp(0.0, 1.0),
                time_s: p.world.time,
                kinetic_energy_j: p.world.kinetic_energy(),
                angle_deg: angle,
                elapsed_s: p.elapsed.as_secs_f64(),
            };
            if progress(&report).is_break() {
                return ControlFlow::Break(Stop::Cancel);
            }
        }
        if done { ControlFlow::Break(Stop::Done) } else { ControlFlow::Continue(()) }
    };
    let summary = run_scenario(world, &scenario, out_dir, callback)?;
    Ok(RunStats {
        particles: summary.particles,
        lost_particles: summary.lost_particles,
        spheres: summary.spheres,
        steps: summary.steps,
        simulated_time_s: summary.simulated_time,
        time_step_s: summary.time_step,
        wall_time_s: summary.wall_time_s,
        outcome: summary.outcome,
    })
}

/// Whether a run ended usable: finished (at its goal or its time cap), not diverged or cancelled.
pub fn usable(outcome: &RunOutcome) -> bool {
    matches!(outcome, RunOutcome::Finished { .. })
}

/// Creates the output folder (and its parents) when missing.
pub fn create_dir(out_dir: &Path) -> Result<(), TrialError> {
    std::fs::create_dir_all(out_dir)
        .map_err(|e| TrialError::Io { path: out_dir.display().to_string(), reason: e.to_string() })
}

/// Writes a text file into the output folder.
pub fn write(out_dir: &Path, name: &str, text: &str) -> Result<(), TrialError> {
    let path = out_dir.join(name);
    std::fs::write(&path, text).map_err(|e| TrialError::Io { path: path.display().to_string(), reason: e.to_string() })
}
