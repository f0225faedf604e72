//! Simulation outputs and the run loop that writes them.
//!
//! [`run_scenario`] steps a world to the scenario's duration and writes into one folder:
//!
//! - `series.csv`: one row every `series_interval` (columns in [`series`]);
//! - `particles_NNNNNN.vtk` and, when there are walls, `walls_NNNNNN.vtk`: legacy VTK snapshots
//!   every `vtk_interval`, numbered by frame from 0 (contents in [`vtk`]), and
//!   `particles.vtk.series`, `walls.vtk.series`: ParaView's JSON index of each series with the
//!   simulated time of every frame;
//! - `summary.json`: the [`RunSummary`].
//!
//! Rows and frames are due at multiples of their interval from the start; each is written at the
//! first step that reaches its time (within half a step), so the `time` column gives the exact
//! time. The state at time 0 and the final state are always written. A run that diverges stops at
//! once: the outcome says so with its step, and no row or frame of the broken state is written.

pub mod series;
pub mod vtk;

use crate::outcome::RunOutcome;
use crate::scenario::Scenario;
use crate::world::World;
use serde::{Deserialize, Serialize};
use series::{Probe, SeriesWriter};
use std::io::{BufWriter, Write};
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A number in its shortest round-trip form: plain for magnitudes from 1e-5 to 1e16, scientific
/// otherwise (Rust's plain form of 1e-300 would be 300 digits long).
pub fn fmt_f64(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".into()
    } else if (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Why outputs could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// A file or folder could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A probe names a body the world does not have.
    #[error("{field}: {reason}")]
    Invalid {
        /// The field path, `output.probes[0].body`.
        field: String,
        /// What is wrong.
        reason: String,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io { path: path.display().to_string(), source }
}

/// How a run went.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Bodies (single spheres and clumps) at the end.
    pub particles: usize,
    /// Bodies deleted for leaving the scenario's `domain` during the run.
    #[serde(default)]
    pub lost_particles: u64,
    /// Spheres making up the bodies.
    pub spheres: usize,
    /// Walls.
    pub walls: usize,
    /// Steps taken in this run.
    pub steps: u64,
    /// Simulated time reached, s.
    pub simulated_time: f64,
    /// Time step, s.
    pub time_step: f64,
    /// Wall-clock time of the run loop, s.
    pub wall_time_s: f64,
    /// How it ended.
    pub outcome: RunOutcome,
    /// Rows in `series.csv`.
    pub series_rows: usize,
    /// VTK frames written (each a particles file and, with walls, a walls file).
    pub vtk_frames: usize,
    /// Files written, relative to the output folder.
    pub files: Vec<String>,
}

/// What a progress callback sees after each step.
#[derive(Debug)]
pub struct RunProgress<'a> {
    /// The world after the step.
    pub world: &'a World,
    /// The duration being run to, s.
    pub duration: f64,
    /// Wall-clock time since the run began.
    pub elapsed: Duration,
}

impl RunProgress<'_> {
    /// Fraction of the duration simulated, 0 to 1.
    pub fn fraction(&self) -> f64 {
        (self.world.time / self.duration).clamp(0.0, 1.0)
    }
}

/// Why a progress callback ends a run early.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The run has reached its goal (a pile at rest, a sample sliding): it ends as
    /// [`RunOutcome::Finished`].
    Done,
    /// The run was asked to stop: it ends as [`RunOutcome::Cancelled`].
    Cancel,
}

/// Body and field of the first body whose state is not finite.
fn non_finite(world: &World) -> Option<usize> {
    let b = &world.bodies;
    (0..b.len()).find(|&i| {
        !(b.position[i].iter().chain(b.velocity[i].iter()).chain(b.angular_velocity[i].iter()).all(|x| x.is_finite()))
    })
}

/// Intervals due at multiples of `every` from `t0`.
struct Schedule {
    t0: f64,
    every: f64,
    next: u64,
}

impl Schedule {
    fn due(&mut self, t: f64, half_step: f64) -> bool {
        if t + half_step < self.t0 + self.next as f64 * self.every {
            return false;
        }
        while self.t0 + self.next as f64 * self.every <= t + half_step {
            self.next += 1;
        }
        true
    }
}

/// A VTK writer of one kind of snapshot.
type SnapshotWriter = fn(&World, &mut BufWriter<std::fs::File>) -> std::io::Result<()>;

/// Writes snapshots of the world into `dir`.
struct Snapshots {
    dir: PathBuf,
    frames: usize,
    files: Vec<String>,
    /// Per kind (`particles`, `walls`): each frame's file and simulated time, for the `.series` file.
    series: Vec<(&'static str, Vec<(String, f64)>)>,
    last_step: Option<u64>,
}

impl Snapshots {
    fn write(&mut self, world: &World) -> Result<(), OutputError> {
        let mut kinds: Vec<(&'static str, SnapshotWriter)> = vec![("particles", |w, f| vtk::write_particles(w, f))];
        if !world.walls.is_empty() {
            kinds.push(("walls", |w, f| vtk::write_walls(w, f)));
        }
        for (kind, write) in kinds {
            let name = format!("{kind}_{:06}.vtk", self.frames);
            let path = self.dir.join(&name);
            let file = std::fs::File::create(&path).map_err(io_err(&path))?;
            let mut out = BufWriter::new(file);
            write(world, &mut out).and_then(|_| out.flush()).map_err(io_err(&path))?;
            match self.series.iter_mut().find(|(k, _)| *k == kind) {
                Some((_, list)) => list.push((name.clone(), world.time)),
                None => self.series.push((kind, vec![(name.clone(), world.time)])),
            }
            self.files.push(name);
        }
        self.frames += 1;
        self.last_step = Some(world.step);
        Ok(())
    }

    /// Writes `<kind>.vtk.series`, ParaView's JSON list of a series' files and their times (read
    /// since ParaView 5.5), so that its time axis is the simulated time.
    fn write_series_files(&mut self) -> Result<(), OutputError> {
        for (kind, list) in &self.series {
            let files: Vec<serde_json::Value> =
                list.iter().map(|(name, t)| serde_json::json!({ "name": name, "time": t })).collect();
            let json = serde_json::json!({ "file-series-version": "1.0", "files": files });
            let name = format!("{kind}.vtk.series");
            let path = self.dir.join(&name);
            let text = serde_json::to_string_pretty(&json).expect("JSON values serialise");
            std::fs::write(&path, text + "\n").map_err(io_err(&path))?;
            self.files.push(name);
        }
        Ok(())
    }
}

/// Runs `world` (built from `scenario`) to the scenario's duration, writing the outputs into
/// `out_dir` (created when missing; see the module doc). `progress` is called after every step
/// and may end the run with [`ControlFlow::Break`]: [`Stop::Done`] ends it as
/// [`RunOutcome::Finished`], [`Stop::Cancel`] as [`RunOutcome::Cancelled`]. A diverged run is not an error: its summary says
/// [`RunOutcome::Diverged`]. Errors are files that cannot be written and probes naming bodies
/// that do not exist.
pub fn run_scenario(
    world: &mut World,
    scenario: &Scenario,
    out_dir: &Path,
    mut progress: impl FnMut(&RunProgress<'_>) -> ControlFlow<Stop>,
) -> Result<RunSummary, OutputError> {
    let duration = scenario.simulation.duration;
    let out = &scenario.output;
    let probes: Vec<Probe> = out.probes.iter().map(Probe::from_spec).collect();
    for (i, p) in probes.iter().enumerate() {
        if let Some(b) = p.bodies().into_iter().find(|&b| b >= world.bodies.len()) {
            return Err(OutputError::Invalid {
                field: format!("output.probes[{i}]"),
                reason: format!("body {b} does not exist (the world has {} bodies)", world.bodies.len()),
            });
        }
    }
    if probes.iter().any(|p| matches!(p, Probe::Contact { .. })) {
        world.record_contacts(true);
    }
    std::fs::create_dir_all(out_dir).map_err(io_err(out_dir))?;
    let series_path = out_dir.join("series.csv");
    let file = std::fs::File::create(&series_path).map_err(io_err(&series_path))?;
    let mut series = SeriesWriter::new(BufWriter::new(file), world, probes).map_err(io_err(&series_path))?;
    let mut snapshots =
        Snapshots { dir: out_dir.to_path_buf(), frames: 0, files: Vec::new(), series: Vec::new(), last_step: None };

    let dt = world.time_step();
    let half = 0.5 * dt;
    let t0 = world.time;
    let start_step = world.step;
    let lost_before = world.lost_bodies();
    let mut rows = Schedule { t0, every: out.series_interval.unwrap_or(duration / 100.0), next: 0 };
    let mut frames = out.vtk.then(|| Schedule { t0, every: out.vtk_interval.unwrap_or(duration / 20.0), next: 0 });
    let clock = Instant::now();
    // The pool's other threads poll for the steps' work meanwhile (see `keep_awake`).
    let outcome = crate::keep_awake(|| -> Result<RunOutcome, OutputError> {
        Ok(loop {
            let row_due = rows.due(world.time, half);
            let frame_due = frames.as_mut().is_some_and(|f| f.due(world.time, half));
            // `step` reports divergence itself; this second look, only when something is to be
            // written, makes sure no output ever holds a NaN.
            if (row_due || frame_due)
                && let Some(particle) = non_finite(world)
            {
                break RunOutcome::Diverged {
                    at_step: world.step,
                    particle,
                    reason: "non-finite position or velocity".into(),
                };
            }
            if row_due {
                series.write_row(world).map_err(io_err(&series_path))?;
            }
            if frame_due {
                snapshots.write(world)?;
            }
            if world.time + half >= duration {
                break RunOutcome::Finished { steps: world.step - start_step };
            }
            if let Err(o) = world.step() {
                break o;
            }
            let p = RunProgress { world, duration, elapsed: clock.elapsed() };
            match progress(&p) {
                ControlFlow::Continue(()) => {}
                ControlFlow::Break(Stop::Done) => break RunOutcome::Finished { steps: world.step - start_step },
                ControlFlow::Break(Stop::Cancel) => break RunOutcome::Cancelled { at_step: world.step },
            }
        })
    })?;
    if !matches!(outcome, RunOutcome::Diverged { .. }) {
        // The final state, when its interval was not due.
        if series.last_step != Some(world.step) {
            series.write_row(world).map_err(io_err(&series_path))?;
        }
        if frames.is_some() && snapshots.last_step != Some(world.step) {
            snapshots.write(world)?;
        }
    }
    let wall_time_s = clock.elapsed().as_secs_f64();
    snapshots.write_series_files()?;
    let series_rows = series.rows;
    series.finish().map_err(io_err(&series_path))?;

    let mut files = vec!["series.csv".to_string()];
    files.append(&mut snapshots.files);
    files.push("summary.json".into());
    let summary = RunSummary {
        particles: world.bodies.len(),
        lost_particles: world.lost_bodies() - lost_before,
        spheres: world.spheres.len(),
        walls: world.walls.len(),
        steps: world.step - start_step,
        simulated_time: world.time,
        time_step: dt,
        wall_time_s,
        outcome,
        series_rows,
        vtk_frames: snapshots.frames,
        files,
    };
    let summary_path = out_dir.join("summary.json");
    let json = serde_json::to_string_pretty(&summary).expect("a summary serialises");
    std::fs::write(&summary_path, json + "\n").map_err(io_err(&summary_path))?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use crate::wall::{Motion, Wall, WallShape};

    #[test]
    fn numbers_are_short_and_round_trip() {
        for (x, s) in [(0.0, "0"), (-0.0, "0"), (0.5, "0.5"), (-9.81, "-9.81"), (1e-7, "1e-7"), (2.5e20, "2.5e20")] {
            assert_eq!(fmt_f64(x), s);
        }
        for x in [1.0 / 3.0, 6.02214076e23, -1.602e-19, 123456.789] {
            assert_eq!(fmt_f64(x).parse::<f64>().unwrap(), x);
        }
    }

    #[test]
    fn schedule_fires_once_per_interval_at_the_first_step_reaching_it() {
        let mut s = Schedule { t0: 0.0, every: 0.01, next: 0 };
        let dt = 0.003;
        let fired: Vec<u32> = (0..20).filter(|&k| s.due(k as f64 * dt, 0.5 * dt)).collect();
        // Due at 0, 0.01, 0.02, …: first reached (within half a step) at steps 0, 3, 7, 10, 13, 17.
        assert_eq!(fired, [0, 3, 7, 10, 13, 17]);
        // A step longer than the interval fires once and skips the intervals it jumped.
        let mut s = Schedule { t0: 0.0, every: 0.001, next: 0 };
        assert!(s.due(0.0, 0.0) && s.due(0.0105, 0.0) && !s.due(0.0108, 0.0) && s.next == 11);
    }

    fn world_with_walls() -> World {
        let mut t = crate::MaterialTable::new(vec![crate::material::paper_soil()]).unwrap();
        let p =
            crate::PairParams { restitution: 0.5, static_friction: 0.5, rolling_friction: 0.0, surface_energy: 0.0 };
        t.set_pair(0, 0, p).unwrap();
        let mut w = World::new(t, Vec3::new(0.0, 0.0, -9.81));
        w.add_sphere(Vec3::new(0.0, 0.0, 0.01), Vec3::zeros(), 0.002, 0, 0).unwrap();
        let lift = Motion { velocity: Vec3::new(0.0, 0.0, 0.1), ..Motion::fixed() };
        for (name, shape, motion) in [
            ("floor", WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() }, Motion::fixed()),
            (
                "plate",
                WallShape::Rectangle { centre: Vec3::zeros(), half_u: Vec3::x() * 0.1, half_v: Vec3::y() * 0.05 },
                Motion::fixed(),
            ),
            ("tube", WallShape::Cylinder { base: Vec3::zeros(), axis: Vec3::z(), radius: 0.02, height: 0.1 }, lift),
        ] {
            w.add_wall(Wall { name: name.into(), shape, material: 0, motion }).unwrap();
        }
        w
    }

    #[test]
    fn walls_are_triangulated_at_their_pose() {
        let mut w = world_with_walls();
        w.time = 0.5;
        let (verts, tris, owner) = vtk::wall_triangles(&w);
        assert_eq!(tris.len(), 2 + 2 + 2 * vtk::CYLINDER_SEGMENTS);
        assert_eq!(owner.iter().filter(|&&k| k == 2).count(), 2 * vtk::CYLINDER_SEGMENTS);
        // The lifted tube has moved 0.05 m up: its rims are at 0.05 and 0.15 m.
        let tube: Vec<&Vec3> =
            tris.iter().zip(&owner).filter(|(_, k)| **k == 2).flat_map(|(t, _)| t.map(|i| &verts[i])).collect();
        let (lo, hi) = tube.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.z), h.max(p.z)));
        assert!((lo - 0.05).abs() < 1e-12 && (hi - 0.15).abs() < 1e-12, "{lo} {hi}");
        // The plane patch lies in z = 0 under the sphere.
        assert!(tris[..2].iter().flatten().all(|&i| verts[i].z.abs() < 1e-15));
    }

    #[test]
    fn series_columns_name_walls_and_probes() {
        let w = world_with_walls();
        let probes = vec![
            Probe::Particle { name: "ball".into(), body: 0 },
            Probe::Contact { name: "pair".into(), bodies: [0, 0] },
        ];
        let c = SeriesWriter::<Vec<u8>>::columns(&w, &probes);
        assert_eq!(c.len(), 6 + 3 * 6 + 9 + 5);
        assert_eq!(
            &c[..7],
            ["time", "step", "kinetic_energy", "potential_energy", "elastic_energy", "contacts", "floor.fx"]
        );
        assert!(c.contains(&"tube.tz".to_string()) && c.contains(&"ball.wz".to_string()));
        assert_eq!(c.last().unwrap(), "pair.contacts");
        let mut s = SeriesWriter::new(Vec::new(), &w, probes.clone()).unwrap();
        s.write_row(&w).unwrap();
        let text = String::from_utf8(s.finish().unwrap()).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[1].split(',').count(), c.len());
        assert!(lines[1].starts_with("0,0,0,"));
    }
}
