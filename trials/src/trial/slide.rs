//! The tilting-plate sliding angle (paper §2.3 (2), §4.1 (2)).
//!
//! A square Q235 plate lies horizontal, its tilt axis the y axis through its centre. A factory
//! drops the preset's soil mass onto its middle from a box above it; once the sample is still (RMS
//! speed below 0.5 % of √(g·d), or a cap), the plate turns about y at the preset's rate, so that
//! +x goes down. Every 5 ms the particle centres, taken in the plate's frame, go to a
//! [`SlideDetector`]: sliding is declared when the median particle has moved one diameter down the
//! slope, and the onset angle is back-dated to the start of the accelerating motion that got it
//! there (see [`crate::measure::OnsetRule::Acceleration`]). The run stops there, or at 60°.
//! Clumps that fall off the plate leave the trial's domain and are deleted.
//!
//! | preset | sphere radius | plate | soil mass | tilt rate |
//! |---|---|---|---|---|
//! | paper | 1 mm | 200 × 200 mm | 200 g (the paper's) | 2°/s (the paper's) |
//! | quick | 2 mm | 120 × 120 mm | 20 g | 5°/s |
//! | tiny | 2 mm | 80 × 80 mm | 4 g | 10°/s |
//!
//! A faster tilt is a coarse-graining of time: at 5°/s the plate turns 0.1° in the 20 ms a sliding
//! sample takes to move 1 % of a diameter, below the detector's resolution at the paper's rate.

use super::{TrialConfig, new_report, until_still};
use super::{combine, finish};
use crate::error::TrialError;
use crate::measure::{SlideDetector, SlideParams, SlideSample, TiltingPlate};
use crate::picture::slide_svg;
use crate::preset::{Preset, cohesion_scale};
use crate::report::{Measurement, TrialKind, TrialReport};
use crate::setup::{self, STEEL, Watch, add_soil, usable};
use dem_core::World;
use dem_core::domain::Domain;
use dem_core::factory::Region;
use dem_core::math::Vec3;
use dem_core::particle::IdIndex;
use dem_core::wall::{Motion, Wall, WallShape};
use serde::{Deserialize, Serialize};

/// The onset level of the down-slope displacement, in particle diameters, where the
/// acceleration fit has too few samples (see [`run`]).
pub const ONSET_FRACTION: f64 = 0.1;

/// The largest tilt, degrees: a sample still at rest there reports no slide.
pub const MAX_ANGLE_DEG: f64 = 60.0;

/// The geometry and schedule of a slide trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlideSetup {
    /// Sphere radius of the soil clumps, m.
    pub radius: f64,
    /// Side of the square plate, m.
    pub plate_size: f64,
    /// Soil mass, kg.
    pub mass: f64,
    /// Tilt rate, degrees per second.
    pub tilt_rate_deg_s: f64,
    /// Longest settling time, s.
    pub settle_cap: f64,
}

impl SlideSetup {
    /// The preset's set-up (see the module table).
    pub fn for_preset(preset: Preset) -> Self {
        match preset {
            Preset::Paper => {
                SlideSetup { radius: 1e-3, plate_size: 0.2, mass: 0.2, tilt_rate_deg_s: 2.0, settle_cap: 1.0 }
            }
            Preset::Quick => {
                SlideSetup { radius: 2e-3, plate_size: 0.12, mass: 0.02, tilt_rate_deg_s: 5.0, settle_cap: 0.5 }
            }
            Preset::Tiny => {
                SlideSetup { radius: 2e-3, plate_size: 0.08, mass: 0.004, tilt_rate_deg_s: 10.0, settle_cap: 0.4 }
            }
        }
    }
}

/// Runs the slide trial; the report's response is the onset angle, degrees.
pub fn run(cfg: &mut TrialConfig<'_>) -> Result<TrialReport, TrialError> {
    run_with(cfg, SlideSetup::for_preset(cfg.preset))
}

/// Runs the slide trial with an explicit set-up.
pub fn run_with(cfg: &mut TrialConfig<'_>, s: SlideSetup) -> Result<TrialReport, TrialError> {
    // The sample's size is set by its mass: L ∝ m^⅓.
    let scale = cohesion_scale(s.radius, s.mass.cbrt(), 0.2f64.cbrt());
    let mut world = World::new(cfg.params.material_table(scale)?, Vec3::new(0.0, 0.0, -9.81));
    let d = 2.0 * s.radius;
    let half = 0.5 * s.plate_size;
    // The sample falls from a box over the middle third of the plate, tall enough for the mass
    // at the factory's loose packing.
    let w = s.plate_size / 3.0;
    let height = s.mass / (cfg.params.soil.density * 0.2 * w * w);
    let region = Region::Box {
        min: Vec3::new(-0.5 * w, -0.5 * w, d),
        max: Vec3::new(0.5 * w, 0.5 * w, d + height.max(2.0 * d)),
    };
    add_soil(&mut world, region, s.radius, s.mass, cfg.seed, 0)?;
    world.add_wall(Wall {
        name: "plate".into(),
        shape: WallShape::Rectangle { centre: Vec3::zeros(), half_u: Vec3::x() * half, half_v: Vec3::y() * half },
        material: STEEL as u16,
        motion: Motion::fixed(),
    })?;
    // Clumps that leave the plate are deleted a few diameters past its edges, as EDEM deletes
    // particles that leave its domain: one falling for ever would force a neighbour-list build
    // every step. The box holds the plate at every tilt up to `MAX_ANGLE_DEG` and the sample's
    // drop.
    let margin = 3.0 * d;
    let top = d + height.max(2.0 * d) + s.plate_size;
    world.set_domain(Some(Domain::new(
        Vec3::new(-half - margin, -half - margin, -half - margin),
        Vec3::new(half + margin, half + margin, top),
    )?));
    if let Some(r) = world.rayleigh_time_step() {
        world.set_time_step(cfg.preset.time_step_fraction() * r)?;
    }
    world.validate()?;
    let out = cfg.out_dir.clone();
    setup::create_dir(&out)?;
    let still = 0.005 * (9.81 * d).sqrt();
    let vtk = cfg.vtk;

    let settle = setup::run(
        &mut world,
        s.settle_cap,
        &out.join("settle"),
        vtk.then_some(s.settle_cap / 10.0),
        0.01,
        0.02,
        until_still(still, 0.1, 0.01),
        cfg.progress,
    )?;
    let mut stats = vec![settle];
    let mut samples: Vec<(f64, f64, f64)> = Vec::new();
    let mut onset = None;
    let omega = s.tilt_rate_deg_s.to_radians();
    if usable(&stats[0].outcome) {
        let t0 = world.time;
        world.walls[0].motion = Motion { angular_velocity: Vec3::new(0.0, omega, 0.0), start: t0, ..Motion::fixed() };
        let plate = TiltingPlate::horizontal(Vec3::zeros(), Vec3::y()).expect("the y axis is a valid tilt axis");
        // The onset is the start of the accelerating slide; where that cannot be fitted, the
        // level is a tenth of a diameter rather than the detector's default hundredth: a heap of
        // cohesive clumps creeps by a few hundredths of a diameter as the plate tilts, long before
        // the sample slides, and the default would date the onset back into that creep.
        let mut params = SlideParams::new(plate.downslope(), d).expect("a positive diameter is valid");
        params.onset_m = ONSET_FRACTION * d;
        let mut detector = SlideDetector::new(params).expect("default slide parameters are valid");
        let cap = MAX_ANGLE_DEG / s.tilt_rate_deg_s;
        let mut next_sample = t0;
        let mut failure = None;
        // The detector follows the clumps present when the tilt starts, by id; one deleted for
        // leaving the domain (it fell off the plate) keeps its last position, far down-slope.
        // Each id's slot in `last` (the world re-sorts its bodies in memory as it runs).
        let slots = IdIndex::new(&world.bodies.id);
        let mut last = plate.positions_to_plate_frame(0.0, &world.bodies.position);
        let tilt = setup::run(
            &mut world,
            cap,
            &out.join("tilt"),
            vtk.then_some(cap / 40.0),
            0.02,
            0.02,
            |w| {
                let angle = omega * (w.time - t0);
                if w.time + 1e-12 >= next_sample {
                    next_sample += 0.005;
                    let local = plate.positions_to_plate_frame(angle, &w.bodies.position);
                    for (id, p) in w.bodies.id.iter().zip(local) {
                        if let Some(k) = slots.get(*id) {
                            last[k] = p;
                        }
                    }
                    match detector.push(&SlideSample { time_s: w.time, plate_angle_rad: angle, positions: &last }) {
                        Ok(found) => {
                            samples.push((w.time, angle.to_degrees(), detector.displacement_m().unwrap_or(0.0)));
                            if let Some(o) = found {
                                onset = Some(o);
                                return (Watch::Done, Some(angle.to_degrees()));
                            }
                        }
                        Err(e) => {
                            failure = Some(e.to_string());
                            return (Watch::Done, Some(angle.to_degrees()));
                        }
                    }
                }
                (Watch::Continue, Some(angle.to_degrees()))
            },
            cfg.progress,
        )?;
        stats.push(tilt);
        if let Some(e) = failure {
            return Err(TrialError::Parameter { name: "slide detector".into(), reason: e });
        }
    }
    let run = combine(&stats);
    let max_angle_deg = samples.last().map(|s| s.1).unwrap_or(0.0);
    let mut report = new_report(TrialKind::Slide, cfg, scale, run);
    report.response = onset.map(|o| o.angle_deg);
    if !usable(&report.run.outcome) || stats.len() < 2 {
        report.error = Some(format!("the run did not finish: {:?}", report.run.outcome));
        return finish(report, &world, &out);
    }
    if onset.is_none() {
        report.error = Some(format!("the sample did not slide up to {max_angle_deg:.1}°"));
    }
    setup::write(&out, "slide.svg", &slide_svg(&samples, onset.as_ref()))?;
    report.files.push("slide.svg".into());
    report.measurement = Some(Measurement::Slide { onset, max_angle_deg });
    finish(report, &world, &out)
}
