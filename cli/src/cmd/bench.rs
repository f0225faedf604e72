//! `demcal bench`: particle-steps per second and memory per particle of the DEM engine on the peer
//! benchmark of `shared/bench/peers` (the same geometry, lattice, time step and step counts), at
//! each size and thread count, each in a fresh process so that peak memory is its own.

use anyhow::{Context, Result, bail};
use clap::Args;
use dem_core::bench::{PeerCase, read_lammps_data};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `demcal bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Numbers of spheres (the peers use 5000, 20000, 80000).
    #[arg(long, value_delimiter = ',', default_values_t = [5000usize, 20000, 80000])]
    pub sizes: Vec<usize>,
    /// Thread counts.
    #[arg(long, value_delimiter = ',', default_values_t = [1usize, 2])]
    pub threads: Vec<usize>,
    /// Settle and lift steps, `S1,S2` (default as the peers: 4000,2000 up to 20000 spheres, 3000,1000 above).
    #[arg(long, value_delimiter = ',')]
    pub steps: Option<Vec<u64>>,
    /// Folder holding the peers' `case_N/data.lmp` files, to start from their exact packing.
    #[arg(long)]
    pub cases: Option<PathBuf>,
    /// Steps between re-sorts of the running world along a Morton curve (0: sorted once, before
    /// the first step). The default is the engine's, that of LAMMPS' `atom_modify sort`.
    #[arg(long, default_value_t = dem_core::DEFAULT_SORT_INTERVAL)]
    pub sort_interval: u64,
    /// Also write the rows as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Run one measurement in this process (used by the parent run): `N,THREADS`.
    #[arg(long, hide = true, value_delimiter = ',')]
    pub child: Option<Vec<usize>>,
}

/// One measurement.
#[derive(Debug, Serialize, Deserialize)]
struct Row {
    n: usize,
    threads: usize,
    settle_steps: u64,
    lift_steps: u64,
    settle_s: f64,
    lift_s: f64,
    settle_psteps: f64,
    lift_psteps: f64,
    total_psteps: f64,
    bytes_per_particle: f64,
    contacts_end: usize,
    /// Sphere pairs in the neighbour list at the end (touching or within the skin).
    #[serde(default)]
    pairs_end: usize,
    neighbor_builds: u64,
    /// Seconds per phase of the step over the settle and lift (see `dem_core::PhaseTimes`):
    /// flat fields, so that a CSV row holds them.
    #[serde(default)]
    integrate_s: f64,
    #[serde(default)]
    neighbor_s: f64,
    #[serde(default)]
    pairs_s: f64,
    #[serde(default)]
    bodies_s: f64,
    #[serde(default)]
    other_s: f64,
    outcome: String,
}

fn steps_for(n: usize, given: &Option<Vec<u64>>) -> Result<(u64, u64)> {
    match given {
        Some(v) if v.len() == 2 => Ok((v[0], v[1])),
        Some(_) => bail!("--steps takes two numbers, settle and lift: --steps 4000,2000"),
        None => Ok(if n <= 20000 { (4000, 2000) } else { (3000, 1000) }),
    }
}

/// A memory figure of this process from /proc/self/status (`VmHWM` peak, `VmRSS` current),
/// bytes; 0 where /proc is not available.
fn proc_memory(field: &str) -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with(field))?.split_whitespace().nth(1)?.parse::<f64>().ok())
        .map_or(0.0, |kb| kb * 1024.0)
}

fn measure(n: usize, threads: usize, args: &BenchArgs) -> Result<Row> {
    let (s1, s2) = steps_for(n, &args.steps)?;
    let base = proc_memory("VmRSS:");
    let case = match &args.cases {
        Some(dir) => {
            let path = dir.join(format!("case_{n}")).join("data.lmp");
            let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
            let pts = read_lammps_data(&text);
            if pts.len() != n {
                bail!("{} holds {} spheres, expected {n}", path.display(), pts.len());
            }
            PeerCase::with_positions(pts, 0.035 * (n as f64 / 5000.0).powf(1.0 / 3.0))
        }
        None => PeerCase::generate(n),
    };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    pool.install(|| {
        let mut w = case.world(s1)?;
        w.set_sort_interval(args.sort_interval);
        w.validate()?;
        let mut outcome = "finished".to_string();
        let mut run = |steps: u64, w: &mut dem_core::World| -> f64 {
            let t = Instant::now();
            dem_core::keep_awake(|| {
                for _ in 0..steps {
                    if let Err(o) = w.step() {
                        outcome = format!("{o:?}");
                        break;
                    }
                }
            });
            t.elapsed().as_secs_f64()
        };
        let before = w.phase_times();
        let settle_s = run(s1, &mut w);
        let lift_s = run(s2, &mut w);
        let phases = w.phase_times().since(&before);
        let np = n as f64;
        Ok(Row {
            n,
            threads,
            settle_steps: s1,
            lift_steps: s2,
            settle_s,
            lift_s,
            settle_psteps: np * s1 as f64 / settle_s,
            lift_psteps: np * s2 as f64 / lift_s,
            total_psteps: np * (s1 + s2) as f64 / (settle_s + lift_s),
            bytes_per_particle: (proc_memory("VmHWM:") - base).max(0.0) / np,
            contacts_end: w.contact_count(),
            pairs_end: w.listed_pairs(),
            neighbor_builds: w.neighbor_builds(),
            integrate_s: phases.integrate,
            neighbor_s: phases.neighbor,
            pairs_s: phases.pairs,
            bodies_s: phases.bodies,
            other_s: phases.other,
            outcome,
        })
    })
}

/// Runs `demcal bench`.
pub fn run(args: BenchArgs) -> Result<()> {
    if let Some(c) = &args.child {
        let [n, t] = c.as_slice() else { bail!("--child N,THREADS") };
        println!("{}", serde_json::to_string(&measure(*n, *t, &args)?)?);
        return Ok(());
    }
    let exe = std::env::current_exe()?;
    let mut rows = Vec::new();
    println!(
        "{:>7} {:>7} {:>11} {:>14} {:>14} {:>14} {:>10} {:>9} {:>7}",
        "N", "threads", "steps", "settle p·s/s", "lift p·s/s", "total p·s/s", "B/particle", "contacts", "builds"
    );
    for &n in &args.sizes {
        for &t in &args.threads {
            let mut cmd = std::process::Command::new(&exe);
            cmd.args(["bench", "--child", &format!("{n},{t}")]);
            if let Some(s) = &args.steps {
                cmd.arg("--steps").arg(s.iter().map(u64::to_string).collect::<Vec<_>>().join(","));
            }
            if let Some(c) = &args.cases {
                cmd.arg("--cases").arg(c);
            }
            cmd.arg("--sort-interval").arg(args.sort_interval.to_string());
            let out = cmd.output().context("cannot run the benchmark child process")?;
            if !out.status.success() {
                bail!("benchmark N={n} threads={t} failed: {}", String::from_utf8_lossy(&out.stderr));
            }
            let row: Row = serde_json::from_slice(&out.stdout).context("benchmark child output")?;
            println!(
                "{:>7} {:>7} {:>11} {:>14.4e} {:>14.4e} {:>14.4e} {:>10.0} {:>9} {:>7}{}",
                row.n,
                row.threads,
                format!("{}+{}", row.settle_steps, row.lift_steps),
                row.settle_psteps,
                row.lift_psteps,
                row.total_psteps,
                row.bytes_per_particle,
                row.contacts_end,
                row.neighbor_builds,
                if row.outcome == "finished" { String::new() } else { format!("  {}", row.outcome) }
            );
            rows.push(row);
        }
    }
    // Where the time went, as LAMMPS prints it after a run: each phase's share of the loop.
    println!("\ntime per phase, % of the settle and lift loops (as LAMMPS' Pair/Neigh/Modify/Other)");
    println!(
        "{:>7} {:>7} {:>10} {:>10} {:>10} {:>10} {:>10}",
        "N", "threads", "integrate", "neighbor", "pairs", "bodies", "other"
    );
    for r in &rows {
        let share = |s: f64| 100.0 * s / (r.settle_s + r.lift_s);
        println!(
            "{:>7} {:>7} {:>10.1} {:>10.1} {:>10.1} {:>10.1} {:>10.1}",
            r.n,
            r.threads,
            share(r.integrate_s),
            share(r.neighbor_s),
            share(r.pairs_s),
            share(r.bodies_s),
            share(r.other_s)
        );
    }
    if let Some(path) = &args.csv {
        let mut w = csv::Writer::from_path(path)?;
        for r in &rows {
            w.serialize(r)?;
        }
        w.flush()?;
    }
    Ok(())
}
