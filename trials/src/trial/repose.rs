//! The cylinder-lift angle of repose (paper §2.3 (1), §4.1 (1)).
//!
//! An open Q235 cylinder stands on a Q235 plate with its lower rim half a particle radius above
//! it; a factory fills it with soil clumps to the preset's mass; they fall and settle. The
//! cylinder is then lifted at 0.1 m/s until its rim is a few particle diameters above the top of
//! the column, and stops; the run goes on until the pile is still (the RMS speed of the particles
//! below 0.5 % of √(g·d), checked every 10 ms) or a time cap. The angle is measured from the final
//! pile by [`crate::measure::repose`]: four flank fits in vertical slices along ±X and ±Y.
//!
//! | preset | sphere radius | cylinder Ø × height | soil mass | particles |
//! |---|---|---|---|---|
//! | paper | 1 mm | 70 × 220 mm | 700 g (the paper's) | ~50,000 clumps |
//! | quick | 2 mm | 40 × 160 mm | 90 g | ~1,000 clumps |
//! | tiny | 2 mm | 25 × 100 mm | 25 g | ~290 clumps |
//!
//! The quick cylinder is narrow and tall so that its column keeps a height of about twice its
//! diameter, as the paper's does: a squat column (50 mm wide, 45 mm tall) slumps only at its
//! edge and leaves a flat-topped mesa whose flanks are too short to measure.
//!
//! At the paper's scale the particle density (1061.4 kg/m³, the paper's bulk value) and the
//! factory's loose random packing need a column taller than the 220 mm cylinder for 700 g; the
//! cylinder wall is extended upward as far as the fill needs (the paper's factory also filled from
//! above the cylinder), and the lift runs until its rim clears the settled column.

use super::{TrialConfig, combine, finish, new_report, until_still};
use crate::error::TrialError;
use crate::measure::{ReposeParams, measure_repose, surface_profiles};
use crate::picture::repose_svg;
use crate::preset::{Preset, cohesion_scale};
use crate::report::{Measurement, TrialKind, TrialReport};
use crate::setup::{self, STEEL, add_soil, usable};
use dem_core::World;
use dem_core::factory::Region;
use dem_core::math::Vec3;
use dem_core::wall::{Motion, Wall, WallShape};
use serde::{Deserialize, Serialize};

/// The geometry and schedule of a repose trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReposeSetup {
    /// Sphere radius of the soil clumps, m.
    pub radius: f64,
    /// Cylinder inner diameter, m (the paper's 70 mm).
    pub cylinder_diameter: f64,
    /// Cylinder height, m (the paper's 220 mm).
    pub cylinder_height: f64,
    /// Soil mass, kg (the paper's 700 g).
    pub mass: f64,
    /// Lift speed, m/s (the paper's 0.1 m/s).
    pub lift_speed: f64,
    /// Longest settling time before the lift, s.
    pub settle_cap: f64,
    /// Longest time after the lift for the pile to come to rest, s.
    pub rest_cap: f64,
    /// Width of the measurement's radial bins, in mean diameters
    /// ([`ReposeParams::bin_width_d`]): the default 1 at the paper's scale, where a flank is
    /// ~45 d long; 0.5 for the coarse presets, whose piles are ~13 d in base radius and whose
    /// flanks would otherwise hold only 5-7 surface points in the fitting band (a third of the
    /// quick piles were refused for a flank with 4).
    pub bin_width_d: f64,
    /// Lowest pile measured, in mean diameters ([`ReposeParams::min_height_d`]): the default 5,
    /// and 4 for the tiny preset, whose 300-clump piles stand about 4.5 d high (plumbing, not
    /// physics).
    pub min_height_d: f64,
    /// Fewest surface points per flank fit ([`ReposeParams::min_flank_points`]): the default 5,
    /// and 4 for the tiny preset's small piles.
    pub min_flank_points: usize,
}

impl ReposeSetup {
    /// The preset's set-up (see the module table).
    pub fn for_preset(preset: Preset) -> Self {
        match preset {
            Preset::Paper => ReposeSetup {
                radius: 1e-3,
                cylinder_diameter: 0.07,
                cylinder_height: 0.22,
                mass: 0.7,
                lift_speed: 0.1,
                settle_cap: 1.5,
                rest_cap: 3.0,
                bin_width_d: 1.0,
                min_height_d: 5.0,
                min_flank_points: 5,
            },
            Preset::Quick => ReposeSetup {
                radius: 2e-3,
                cylinder_diameter: 0.04,
                cylinder_height: 0.16,
                mass: 0.09,
                lift_speed: 0.1,
                settle_cap: 0.6,
                rest_cap: 1.0,
                bin_width_d: 0.5,
                min_height_d: 5.0,
                min_flank_points: 5,
            },
            Preset::Tiny => ReposeSetup {
                radius: 2e-3,
                cylinder_diameter: 0.025,
                cylinder_height: 0.1,
                mass: 0.025,
                lift_speed: 0.1,
                settle_cap: 0.4,
                rest_cap: 0.6,
                bin_width_d: 0.5,
                min_height_d: 4.0,
                min_flank_points: 4,
            },
        }
    }
}

/// Runs the repose trial; the report's response is the mean angle of the four flanks, degrees.
pub fn run(cfg: &mut TrialConfig<'_>) -> Result<TrialReport, TrialError> {
    let s = ReposeSetup::for_preset(cfg.preset);
    let scale = cohesion_scale(s.radius, s.cylinder_diameter, 0.07);
    let mut world = World::new(cfg.params.material_table(scale)?, Vec3::new(0.0, 0.0, -9.81));
    let d = 2.0 * s.radius;
    let r_cyl = 0.5 * s.cylinder_diameter;
    let rim = 0.5 * s.radius;
    // Fill: the cylinder's inside, a particle clear of the wall, up to the height the mass needs
    // at the factory's loose packing (about 0.2 for these clumps, to be safe), and at least the cylinder.
    let area = std::f64::consts::PI * (r_cyl - d).powi(2);
    let loose_height = s.mass / (cfg.params.soil.density * 0.2 * area);
    let fill_top = (rim + d + loose_height).max(s.cylinder_height - d);
    let wall_height = fill_top + d - rim;
    let region = Region::Cylinder { centre_x: 0.0, centre_y: 0.0, radius: r_cyl - d, z_min: d, z_max: fill_top };
    add_soil(&mut world, region, s.radius, s.mass, cfg.seed, 0)?;
    world.add_wall(Wall {
        name: "plate".into(),
        shape: WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() },
        material: STEEL as u16,
        motion: Motion::fixed(),
    })?;
    world.add_wall(Wall {
        name: "cylinder".into(),
        shape: WallShape::Cylinder {
            base: Vec3::new(0.0, 0.0, rim),
            axis: Vec3::z(),
            radius: r_cyl,
            height: wall_height,
        },
        material: STEEL as u16,
        motion: Motion::fixed(),
    })?;
    if let Some(r) = world.rayleigh_time_step() {
        world.set_time_step(cfg.preset.time_step_fraction() * r)?;
    }
    world.validate()?;
    let out = cfg.out_dir.clone();
    setup::create_dir(&out)?;
    let g_d = (9.81 * d).sqrt();
    let vtk_every = |cap: f64| cfg.vtk.then_some(cap / 20.0);

    // 1. Settle.
    let still = 0.005 * g_d;
    let settle = setup::run(
        &mut world,
        s.settle_cap,
        &out.join("settle"),
        vtk_every(s.settle_cap),
        0.01,
        0.02,
        until_still(still, 0.1, 0.01),
        cfg.progress,
    )?;
    let mut stats = vec![settle];
    if usable(&stats[0].outcome) {
        // 2. Lift until the rim is two diameters above the column, then stop and let the pile rest.
        let top = world.spheres.position.iter().zip(&world.spheres.radius).map(|(p, r)| p.z + r).fold(0.0, f64::max);
        let lift_time = (top + 2.0 * d - rim) / s.lift_speed;
        let t0 = world.time;
        world.walls[1].motion =
            Motion { velocity: Vec3::new(0.0, 0.0, s.lift_speed), start: t0, stop: t0 + lift_time, ..Motion::fixed() };
        let cap = lift_time + s.rest_cap;
        let lift = setup::run(
            &mut world,
            cap,
            &out.join("lift"),
            vtk_every(cap),
            0.01,
            0.02,
            until_still(still, t0 + lift_time + 0.05, 0.01),
            cfg.progress,
        )?;
        stats.push(lift);
    }
    let run = combine(&stats);
    let mut report = new_report(TrialKind::Repose, cfg, scale, run);
    if !usable(&report.run.outcome) || stats.len() < 2 {
        report.error = Some(format!("the run did not finish: {:?}", report.run.outcome));
        return finish(report, &world, &out);
    }
    let positions: Vec<nalgebra::Vector3<f64>> = world.spheres.position.clone();
    let params = ReposeParams {
        bin_width_d: s.bin_width_d,
        min_height_d: s.min_height_d,
        min_flank_points: s.min_flank_points,
        ..ReposeParams::on_floor(0.0).with_axis(0.0, 0.0)
    };
    match surface_profiles(&positions, &world.spheres.radius, &params) {
        Ok(profiles) => {
            let measured = measure_repose(&positions, &world.spheres.radius, &params);
            setup::write(&out, "pile.svg", &repose_svg(&profiles, measured.as_ref().ok()))?;
            report.files.push("pile.svg".into());
            match measured {
                Ok(m) => {
                    report.response = Some(m.mean_deg);
                    report.measurement = Some(Measurement::Repose(Box::new(m)));
                }
                Err(e) => report.error = Some(format!("the pile could not be measured: {e}")),
            }
        }
        Err(e) => report.error = Some(format!("the pile could not be measured: {e}")),
    }
    finish(report, &world, &out)
}
