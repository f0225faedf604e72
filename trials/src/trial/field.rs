//! Rotary soil throwing in a soil bin (paper §5), coarse-grained.
//!
//! A bin is filled with soil clumps that settle into a bed; the particles whose centres lie 0–50,
//! 50–100 and 100–150 mm below the settled surface inside the worked strip are tagged as the
//! shallow, middle and deep layers (the paper's cyan, blue and purple). A rotor of two knives
//! (a parametric blade mesh from [`dem_core::mesh::blade`], turned to a horizontal shaft across the
//! bin) then turns at 250 r/min while moving forward at 1 km/h with its tips 160 mm below the
//! surface, through the bin; the soil settles for a while afterwards and each layer's mean
//! displacement along the machine direction and laterally, with spreads and the share thrown
//! onto the bed, is measured by [`crate::measure::field`].
//!
//! | preset | sphere radius | bin (length × width × bed depth) | clumps | rotor Ø × knife width | 2 cores |
//! |---|---|---|---|---|---|
//! | paper | 2 mm | 1.2 × 0.4 × 0.2 m | ~6·10⁵ | 0.45 × 0.12 m | cluster |
//! | quick | 12 mm | 1.2 × 0.3 × 0.3 m | ~3,100 | 0.45 × 0.12 m | ~2 min |
//! | tiny | 16 mm | 1.0 × 0.25 × 0.3 m | ~850 | 0.45 × 0.12 m | ~20 s |
//!
//! The rotor starts in a trench at working depth with room behind it and travels about 0.4 m
//! (quick); the layers are tagged over the stretch it works all the way through (about 80 clumps
//! a layer at the quick preset, 18 a layer at the tiny one: the paper buried 18 tracers a layer).
//! The machine's speeds and depth are the paper's at every preset; only the particles are
//! coarsened (cohesion by the rule of [`crate::preset`]). The paper's own field
//! simulation is larger still (20 s of travel); the displacement of each layer is set within the
//! one pass of the rotor the bin holds.

use super::{TrialConfig, new_report, until_still};
use super::{combine, finish};
use crate::error::TrialError;
use crate::measure::{FieldParams, UNTAGGED, depth_layers, measure_field};
use crate::picture::field_svg;
use crate::preset::{Preset, cohesion_scale};
use crate::report::{Measurement, TrialKind, TrialReport};
use crate::setup::{self, STEEL, Watch, add_soil, usable};
use dem_core::World;
use dem_core::factory::Region;
use dem_core::math::Vec3;
use dem_core::mesh::{BladeSpec, TriMesh, blade};
use dem_core::particle::IdIndex;
use dem_core::wall::{Motion, Wall, WallShape};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Knife-shaft speed, r/min (the paper's 250).
pub const SHAFT_RPM: f64 = 250.0;
/// Forward speed, m/s (the paper's 1 km/h).
pub const FORWARD_SPEED: f64 = 1.0 / 3.6;
/// Depth of the knife tips below the soil surface, m (the paper's 160 mm).
pub const WORKING_DEPTH: f64 = 0.16;
/// Time step of the throw as a fraction of the Rayleigh time step (see [`run`]).
pub const DT_FRACTION: f64 = 0.1;
/// Fill-and-settle passes that build the bed.
pub const FILL_PASSES: usize = 4;
/// Room between the back wall and the rotor's rear at the start, m: soil thrown back collects
/// there without being pinched between a knife and the wall.
pub const REAR_CLEARANCE: f64 = 0.06;
/// Layer boundaries below the surface, m (the paper's 0–50, 50–100, 100–150 mm).
pub const LAYERS: [f64; 4] = [0.0, 0.05, 0.10, 0.15];

/// The bin and rotor of a field trial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FieldSetup {
    /// Sphere radius of the soil clumps, m.
    pub radius: f64,
    /// Bin length along the machine direction, m.
    pub length: f64,
    /// Bin width, m.
    pub width: f64,
    /// Settled bed depth aimed at, m.
    pub bed_depth: f64,
    /// Rotor tip radius, m.
    pub rotor_radius: f64,
    /// Knife width along the shaft, m.
    pub knife_width: f64,
}

impl FieldSetup {
    /// The preset's set-up (see the module table).
    pub fn for_preset(preset: Preset) -> Self {
        let (radius, length, width, bed_depth) = match preset {
            Preset::Paper => (2e-3, 1.2, 0.4, 0.2),
            Preset::Quick => (12e-3, 1.2, 0.3, 0.3),
            Preset::Tiny => (16e-3, 1.0, 0.25, 0.3),
        };
        FieldSetup { radius, length, width, bed_depth, rotor_radius: 0.225, knife_width: 0.12 }
    }
}

/// Two knives 180° apart on a shaft along y through the origin.
fn rotor(s: &FieldSetup) -> Result<TriMesh, TrialError> {
    let one = blade(&BladeSpec {
        hub_radius: 0.04,
        radius: s.rotor_radius,
        width: s.knife_width,
        bend_angle: 0.5,
        radial_segments: 8,
        width_segments: 2,
    })?;
    let mut vertices = Vec::new();
    let mut triangles = Vec::new();
    for k in 0..2 {
        let (c, sn) = ((k as f64) * std::f64::consts::PI).sin_cos();
        let base = vertices.len() as u32;
        // Turn the blade about z by k·180°, then its z (width) axis onto y: (x, y, z) → (x, −z, y)
        // is the rotation by 90° about x, so the blade sweeps the x–z plane about the y axis.
        for v in one.vertices() {
            let (x, y) = (v.x * sn - v.y * c, v.x * c + v.y * sn);
            vertices.push(Vec3::new(x, -v.z, y));
        }
        triangles.extend(one.triangles().iter().map(|t| t.map(|i| i + base)));
    }
    Ok(TriMesh::new(vertices, triangles)?)
}

/// Runs the field trial; the report's response is the deep layer's mean forward displacement
/// magnitude, mm.
pub fn run(cfg: &mut TrialConfig<'_>) -> Result<TrialReport, TrialError> {
    let s = FieldSetup::for_preset(cfg.preset);
    // The machine is at the paper's size.
    let scale = cohesion_scale(s.radius, 1.0, 1.0);
    let mut world = World::new(cfg.params.material_table(scale)?, Vec3::new(0.0, 0.0, -9.81));
    let d = 2.0 * s.radius;
    let (hw, len) = (0.5 * s.width, s.length);
    let plane = |name: &str, point: Vec3, normal: Vec3| Wall {
        name: name.into(),
        shape: WallShape::Plane { point, normal },
        material: STEEL as u16,
        motion: Motion::fixed(),
    };
    world.add_wall(plane("floor", Vec3::zeros(), Vec3::z()))?;
    world.add_wall(plane("back", Vec3::zeros(), Vec3::x()))?;
    world.add_wall(plane("front", Vec3::new(len, 0.0, 0.0), -Vec3::x()))?;
    world.add_wall(plane("left", Vec3::new(0.0, -hw, 0.0), Vec3::y()))?;
    world.add_wall(plane("right", Vec3::new(0.0, hw, 0.0), -Vec3::y()))?;
    // The knife rams a clump into the soil ahead of it at up to the tip speed, 5.9 m/s: with the
    // paper's soft soil (G = 2.73 MPa) Hertz theory puts that overlap near half a radius at any
    // particle size (δ/R ∝ (ρv²/E*)^⅖), and the runs show 0.5 R. Deep overlaps here are the
    // soil's softness, as in EDEM with these parameters, not a diverging integration, which
    // non-finite values and overlaps past one radius still catch.
    world.set_overlap_limit(1.0)?;
    let out = cfg.out_dir.clone();
    setup::create_dir(&out)?;
    let still = 0.01 * (9.81 * d).sqrt();
    let vtk = cfg.vtk;
    // The bed is built in passes, each a loose fill (the factory's random packing is about
    // 0.2–0.3; a settled bed about 0.55) just above the last, settled before the next: one fill
    // of the whole bed would fall half a metre and crash into the floor at 3 m/s.
    let mass = cfg.params.soil.density * 0.55 * s.bed_depth * len * s.width / FILL_PASSES as f64;
    let loose = s.bed_depth / FILL_PASSES as f64 * 0.55 / 0.2;
    let mut stats = Vec::new();
    for pass in 0..FILL_PASSES {
        let top = world.spheres.position.iter().zip(&world.spheres.radius).map(|(p, r)| p.z + r).fold(0.0, f64::max);
        let region =
            Region::Box { min: Vec3::new(d, -hw + d, top + d), max: Vec3::new(len - d, hw - d, top + d + loose) };
        add_soil(&mut world, region, s.radius, mass, cfg.seed.wrapping_add(pass as u64), UNTAGGED)?;
        world.validate()?;
        let settle_cap = 0.6;
        let first_check = world.time + 0.15;
        let settle = setup::run(
            &mut world,
            settle_cap,
            &out.join(format!("settle-{}", pass + 1)),
            vtk.then_some(settle_cap / 6.0),
            0.02,
            0.02,
            until_still(still, first_check, 0.02),
            cfg.progress,
        )?;
        let ok = usable(&settle.outcome);
        stats.push(settle);
        if !ok {
            break;
        }
    }
    let mut report = new_report(TrialKind::Field, cfg, scale, combine(&stats));
    if !usable(&report.run.outcome) {
        report.error = Some(format!("the run did not finish: {:?}", report.run.outcome));
        return finish(report, &world, &out);
    }
    // The settled surface: the 95th percentile of the sphere tops, robust to a few loose grains.
    let mut tops: Vec<f64> = world.bodies.position.iter().map(|p| p.z).collect();
    tops.sort_by(f64::total_cmp);
    let surface = tops[((tops.len() - 1) as f64 * 0.95) as usize] + s.radius;
    let strip = [-0.5 * s.knife_width, 0.5 * s.knife_width];
    let params = FieldParams::new(Vec3::x(), Vec3::y(), surface, strip);

    // The rotor starts inside the bin, at working depth, in a trench as a rotor part-way along a
    // field works in: the clumps its knives would sweep are removed. Started behind the back
    // wall, its knives swept through the wall's plane and pinched the soil they threw back
    // against it (a kinematic squeeze that no time step resolves); here the back wall stays
    // `REAR_CLEARANCE` behind the rotor and falls further behind as it advances. It runs forward
    // until its tips are 50 mm short of the front wall.
    let x0 = s.rotor_radius + REAR_CLEARANCE;
    let shaft = Vec3::new(x0, 0.0, surface - WORKING_DEPTH + s.rotor_radius);
    let travel = len - s.rotor_radius - 0.05 - x0;
    if travel < 2.0 * d {
        return Err(TrialError::Parameter {
            name: "field bin length".into(),
            reason: format!("{len} m leaves the rotor no room to travel"),
        });
    }
    let in_trench: Vec<bool> = (0..world.bodies.len())
        .map(|b| {
            world.body_sphere_range(b).any(|k| {
                let (p, r) = (world.spheres.position[k], world.spheres.radius[k]);
                let (dx, dz) = (p.x - shaft.x, p.z - shaft.z);
                p.y.abs() < 0.5 * s.knife_width + r && dx.hypot(dz) < s.rotor_radius + r
            })
        })
        .collect();
    world.remove_bodies(&in_trench)?;
    // The layers are tagged where the rotor works all the way through them: from the face of the
    // trench to the shaft's last position, the paper's tracers buried in the machine's path.
    let initial = world.bodies.position.clone();
    // The world re-sorts its bodies in memory as it runs; they are followed by id.
    let ids = world.bodies.id.clone();
    let mut tags = depth_layers(&initial, &params, &LAYERS).map_err(measure_err)?;
    let worked = [x0 + s.rotor_radius, x0 + travel];
    for (tag, p) in tags.iter_mut().zip(&initial) {
        if !(worked[0] <= p.x && p.x <= worked[1]) {
            *tag = UNTAGGED;
        }
    }
    world.bodies.tag.clone_from(&tags);
    let t0 = world.time;
    let omega = SHAFT_RPM * std::f64::consts::TAU / 60.0;
    let mesh = rotor(&s)?;
    let vertices: Vec<Vec3> = mesh.vertices().iter().map(|v| v + shaft).collect();
    let mesh = TriMesh::new(vertices, mesh.triangles().to_vec())?;
    world.add_wall(Wall {
        name: "rotor".into(),
        shape: WallShape::Mesh(Arc::new(mesh)),
        material: STEEL as u16,
        motion: Motion {
            velocity: Vec3::new(FORWARD_SPEED, 0.0, 0.0),
            // Turning so that the knives cut upward at the front of the rotor and throw the soil
            // back over it, as a soil-throwing rotor does.
            angular_velocity: Vec3::new(0.0, -omega, 0.0),
            pivot: shaft,
            start: t0,
            stop: t0 + travel / FORWARD_SPEED,
        },
    })?;
    // The knife tips move at 5.9 m/s, fast against the soft soil: a clump rammed at that speed
    // stays in contact for about 2.94·δ/v ≈ 3 ms, which this fraction of the Rayleigh time step
    // resolves in some 35 steps at every preset (the bed settles at the default, a larger one).
    if let Some(r) = world.rayleigh_time_step() {
        world.set_time_step(DT_FRACTION * r)?;
    }
    let cap = travel / FORWARD_SPEED + 0.3;
    let throw = setup::run(
        &mut world,
        cap,
        &out.join("throw"),
        vtk.then_some(cap / 40.0),
        0.02,
        0.02,
        |_| (Watch::Continue, None),
        cfg.progress,
    )?;
    stats.push(throw);
    report.run = combine(&stats);
    if !usable(&report.run.outcome) {
        report.error = Some(format!("the run did not finish: {:?}", report.run.outcome));
        return finish(report, &world, &out);
    }
    let index = IdIndex::new(&world.bodies.id);
    let now = |id: &u64| index.get(*id).map(|k| world.bodies.position[k]);
    let Some(final_positions) = ids.iter().map(now).collect::<Option<Vec<_>>>() else {
        report.error = Some("a tracked body was deleted during the throw".into());
        return finish(report, &world, &out);
    };
    match measure_field(&initial, &final_positions, &tags, &params) {
        Ok(m) => {
            report.response = m.layers.iter().find(|l| l.tag == 2).map(|l| l.mean_abs_forward_m * 1e3);
            setup::write(&out, "layers.svg", &field_svg(&m))?;
            report.files.push("layers.svg".into());
            report.measurement = Some(Measurement::Field(m));
        }
        Err(e) => report.error = Some(format!("the layers could not be measured: {e}")),
    }
    finish(report, &world, &out)
}

fn measure_err(e: crate::measure::MeasureError) -> TrialError {
    TrialError::Parameter { name: "field measurement".into(), reason: e.to_string() }
}
