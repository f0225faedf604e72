//! `demcal run`: build a DEM scenario file (TOML or JSON, `docs/scenario.md`), run it on a rayon
//! pool, and write VTK snapshots, the CSV time series and `summary.json` into one folder.

use anyhow::{Context, Result, bail};
use clap::Args;
use dem_core::RunOutcome;
use dem_core::output::{RunProgress, RunSummary, run_scenario};
use dem_core::scenario::Scenario;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// Arguments of `demcal run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// Scenario file: TOML, or JSON when its name ends in `.json`.
    pub scenario: PathBuf,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Output folder, created when missing (default: `<scenario name>_out` in the current folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON on stdout (progress still goes to stderr).
    #[arg(long)]
    pub json: bool,
}

/// The default output folder: `<file stem>_out` in the current folder.
fn default_out(scenario: &Path) -> PathBuf {
    let stem = scenario.file_stem().map_or("scenario".into(), |s| s.to_string_lossy().into_owned());
    PathBuf::from(format!("{stem}_out"))
}

fn outcome_text(o: &RunOutcome) -> String {
    match o {
        RunOutcome::Finished { .. } => "finished".into(),
        RunOutcome::Cancelled { at_step } => format!("cancelled at step {at_step}"),
        RunOutcome::Diverged { at_step, particle, reason } => {
            format!("diverged at step {at_step} (body {particle}): {reason}")
        }
    }
}

/// The file list in a few words: VTK frames are counted, not listed.
fn files_text(s: &RunSummary, out: &Path) -> String {
    let mut parts = vec!["series.csv".to_string(), "summary.json".to_string()];
    if s.vtk_frames > 0 {
        parts.push(format!("{} × particles_NNNNNN.vtk", s.vtk_frames));
        if s.walls > 0 {
            parts.push(format!("{} × walls_NNNNNN.vtk", s.vtk_frames));
        }
    }
    format!("{} in {}", parts.join(", "), out.display())
}

/// Runs `demcal run`.
pub fn run(args: RunArgs) -> Result<()> {
    let scenario = Scenario::from_path(&args.scenario)?;
    let base = Scenario::base_dir(&args.scenario);
    let out = args.out.clone().unwrap_or_else(|| default_out(&args.scenario));
    let threads = args.threads.map_or(0, usize::from); // 0: rayon's default, one per core
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("cannot start the thread pool")?;
    let summary = pool.install(|| -> Result<RunSummary> {
        let mut world = scenario.build(base)?;
        eprintln!(
            "{}: {} particles ({} spheres), {} walls, dt {:.3e} s, {} s simulated, {} threads",
            args.scenario.display(),
            world.bodies.len(),
            world.spheres.len(),
            world.walls.len(),
            world.time_step(),
            scenario.simulation.duration,
            rayon::current_num_threads()
        );
        let mut next_tenth = 1;
        let progress = |p: &RunProgress<'_>| {
            if p.fraction() * 10.0 >= next_tenth as f64 - 1e-9 {
                next_tenth = (p.fraction() * 10.0 + 1e-9).floor() as u32 + 1;
                eprintln!(
                    "{:>4.0}%  t = {:.4} s  step {}  contacts {}  KE {:.4e} J  {:.1} s",
                    p.fraction() * 100.0,
                    p.world.time,
                    p.world.step,
                    p.world.contact_count(),
                    p.world.kinetic_energy(),
                    p.elapsed.as_secs_f64()
                );
            }
            ControlFlow::Continue(())
        };
        Ok(run_scenario(&mut world, &scenario, &out, progress)?)
    })?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        println!("particles   {} ({} spheres), {} walls", summary.particles, summary.spheres, summary.walls);
        if summary.lost_particles > 0 {
            println!("lost        {} left the domain and were deleted", summary.lost_particles);
        }
        println!("steps       {} (dt {:.4e} s)", summary.steps, summary.time_step);
        println!("simulated   {:.6} s", summary.simulated_time);
        println!("wall time   {:.2} s", summary.wall_time_s);
        println!("outcome     {}", outcome_text(&summary.outcome));
        println!("files       {}", files_text(&summary, &out));
    }
    if let RunOutcome::Diverged { .. } = summary.outcome {
        bail!("the run {}; outputs up to it are in {}", outcome_text(&summary.outcome), out.display());
    }
    Ok(())
}
