//! `demcal trial repose|slide|field`: one calibration trial at a preset scale with parameters set
//! by name, measured automatically; writes a picture, `result.json` and (optionally) VTK.

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use std::ops::ControlFlow;
use std::path::PathBuf;
use trials::{Measurement, Preset, SoilParams, TrialConfig, TrialKind, TrialReport, run_trial};

/// Which trial.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum Which {
    /// Cylinder-lift angle of repose (soil–soil parameters).
    Repose,
    /// Tilting-plate sliding angle (soil–steel parameters).
    Slide,
    /// Rotary soil throwing in a soil bin (per-layer displacements).
    Field,
}

/// Arguments of `demcal trial`.
#[derive(Debug, Args)]
pub struct TrialArgs {
    /// The trial.
    pub trial: Which,
    /// Scale: `paper` (the paper's 1 mm particles; for clusters), `quick` (coarse-grained, about
    /// half a minute on 2 cores), `tiny` (seconds; plumbing only).
    #[arg(long, default_value = "quick")]
    pub preset: String,
    /// A parameter by name, `--set soil_soil.rolling_friction=0.05`; repeatable. Defaults are the
    /// paper's calibrated set (Table 6).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Seed of the particle factory.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// Output folder (default `trial-<name>`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Also write VTK snapshots for ParaView.
    #[arg(long)]
    pub vtk: bool,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// List the parameter names and their defaults, and exit.
    #[arg(long)]
    pub list_params: bool,
}

fn print_summary(r: &TrialReport) {
    let run = &r.run;
    println!(
        "{} trial, preset {}: {} particles ({} spheres), {:.3} s simulated in {} steps of {:.3e} s, {:.1} s wall",
        r.trial.name(),
        r.preset.name(),
        run.particles,
        run.spheres,
        run.simulated_time_s,
        run.steps,
        run.time_step_s,
        run.wall_time_s
    );
    if run.lost_particles > 0 {
        println!("{} particles left the domain and were deleted", run.lost_particles);
    }
    match &r.measurement {
        Some(Measurement::Repose(m)) => {
            let flanks: Vec<String> = m.flanks.iter().map(|f| format!("{:.1}", f.angle_deg)).collect();
            println!(
                "angle of repose {:.2}° (flanks {}; spread {:.2}°), height {:.1} mm, base radius {:.1} mm",
                m.mean_deg,
                flanks.join(", "),
                m.spread_deg,
                m.height_m * 1e3,
                m.base_radius_m * 1e3
            );
        }
        Some(Measurement::Slide { onset: Some(o), .. }) => {
            println!(
                "sliding angle {:.2}° (triggered at {:.2}°, t = {:.3} s)",
                o.angle_deg, o.trigger_angle_deg, o.time_s
            )
        }
        Some(Measurement::Slide { onset: None, max_angle_deg }) => println!("no slide up to {max_angle_deg:.1}°"),
        Some(Measurement::Field(m)) => {
            println!("layer      n   forward mm (sd)    lateral mm (sd)");
            for l in &m.layers {
                println!(
                    "{:<6} {:>5}   {:>7.1} ({:>5.1})   {:>7.1} ({:>5.1})",
                    l.tag,
                    l.count,
                    l.mean_abs_forward_m * 1e3,
                    l.sd_forward_m * 1e3,
                    l.mean_abs_lateral_m * 1e3,
                    l.sd_lateral_m * 1e3
                );
            }
            println!("thrown onto the bed: {:.1} %", 100.0 * m.thrown_share);
        }
        None => {}
    }
    if let Some(e) = &r.error {
        println!("no measurement: {e}");
    }
}

/// Runs `demcal trial`.
pub fn run(args: TrialArgs) -> Result<()> {
    let mut params = SoilParams::default();
    if args.list_params {
        for (n, v) in params.to_named() {
            println!("{n:<28} {v}");
        }
        return Ok(());
    }
    let Some(preset) = Preset::parse(&args.preset) else {
        bail!("--preset: unknown preset {:?} (known: paper, quick, tiny)", args.preset);
    };
    params.apply(&args.set)?;
    let kind = match args.trial {
        Which::Repose => TrialKind::Repose,
        Which::Slide => TrialKind::Slide,
        Which::Field => TrialKind::Field,
    };
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(format!("trial-{}", kind.name())));
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = args.threads {
        builder = builder.num_threads(t as usize);
    }
    let pool = builder.build()?;
    let mut progress = |p: &trials::Progress| {
        let angle = p.angle_deg.map(|a| format!("  angle {a:.2}°")).unwrap_or_default();
        eprintln!(
            "t = {:.3} s  KE {:.3e} J{}  ({:.0} % of the cap, {:.1} s)",
            p.time_s,
            p.kinetic_energy_j,
            angle,
            100.0 * p.fraction,
            p.elapsed_s
        );
        ControlFlow::Continue(())
    };
    let report = pool.install(|| {
        let mut cfg = TrialConfig {
            preset,
            params,
            seed: args.seed,
            out_dir: out.clone(),
            vtk: args.vtk,
            progress: &mut progress,
        };
        run_trial(kind, &mut cfg)
    })?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_summary(&report);
        println!("files: {} in {}", report.files.join(", "), out.display());
    }
    Ok(())
}
