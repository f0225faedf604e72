//! Building a [`World`] from a [`Scenario`], checking every value on the way.

use super::spec::*;
use super::{Scenario, ScenarioError};
use crate::clump::{ClumpTemplate, ShapeMix};
use crate::factory::{Factory, Region, SizeDistribution, Target};
use crate::material::{Material, MaterialTable, PairParams};
use crate::math::{Quat, Vec3};
use crate::mesh::{self, TriMesh};
use crate::wall::{Motion, Wall, WallShape};
use crate::world::World;
use std::path::Path;
use std::sync::Arc;

type Result<T> = std::result::Result<T, ScenarioError>;

fn invalid(field: impl Into<String>, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::invalid(field, reason)
}

fn positive(field: impl Into<String>, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(invalid(field, format!("must be positive, got {v}"))) }
}

fn non_negative(field: impl Into<String>, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 { Ok(v) } else { Err(invalid(field, format!("must be finite and ≥ 0, got {v}"))) }
}

fn finite(field: impl Into<String>, v: f64) -> Result<f64> {
    if v.is_finite() { Ok(v) } else { Err(invalid(field, format!("must be finite, got {v}"))) }
}

fn vec3(field: impl Into<String>, v: &[f64; 3]) -> Result<Vec3> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vec3::from(*v))
    } else {
        Err(invalid(field, format!("must be finite, got {v:?}")))
    }
}

fn direction(field: impl Into<String>, v: &[f64; 3]) -> Result<Vec3> {
    let field = field.into();
    let d = vec3(field.clone(), v)?;
    crate::math::unit(&d).ok_or_else(|| invalid(field, format!("must be a non-zero vector, got {v:?}")))
}

fn list(names: impl IntoIterator<Item = impl AsRef<str>>) -> String {
    names.into_iter().map(|n| n.as_ref().to_owned()).collect::<Vec<_>>().join(", ")
}

/// Names resolved while building: materials and templates.
struct Names<'a> {
    materials: &'a [MaterialSpec],
    templates: &'a [TemplateSpec],
}

impl Names<'_> {
    fn material(&self, field: &str, name: &str) -> Result<usize> {
        self.materials.iter().position(|m| m.name == name).ok_or_else(|| {
            invalid(
                field,
                format!("unknown material \"{name}\" (known: {})", list(self.materials.iter().map(|m| &m.name))),
            )
        })
    }

    /// A template by name, built-ins made of spheres of `radius`, scaled by `scale`.
    fn template(&self, field: &str, name: &str, radius: f64, scale: f64) -> Result<ClumpTemplate> {
        let clump = |e: crate::clump::ClumpError| invalid(field, e.to_string());
        let r = radius * scale;
        let t = match name {
            SPHERE => ClumpTemplate::single_sphere(r),
            "line3" => ClumpTemplate::straight_line_three(r),
            "triangle3" => ClumpTemplate::triangular_three(r),
            "tetra4" => ClumpTemplate::tetrahedral_four(r),
            PAPER_SOIL => {
                return Err(invalid(
                    field,
                    "\"paper_soil\" is a mix of three templates; only a factory's shapes can name it",
                ));
            }
            _ => {
                let Some(user) = self.templates.iter().find(|t| t.name == name) else {
                    return Err(invalid(
                        field,
                        format!(
                            "unknown template \"{name}\" (known: {})",
                            list(
                                BUILTIN_TEMPLATES.iter().copied().chain(self.templates.iter().map(|t| t.name.as_str()))
                            )
                        ),
                    ));
                };
                let spheres = user.spheres.iter().map(|s| (Vec3::new(s[0], s[1], s[2]), s[3])).collect();
                ClumpTemplate::new(name, spheres).and_then(|t| t.scaled(scale))
            }
        };
        t.map_err(clump)
    }

    fn is_builtin(name: &str) -> bool {
        BUILTIN_TEMPLATES.contains(&name)
    }
}

/// Adds one rigid body made of `template`, whose frame is placed at `position` with rotation
/// `rotation`: each sphere lands at `position + rotation · offset`. The body's own frame is the
/// template's principal frame about its centre of mass, as the integrator needs.
fn add_template_body(
    world: &mut World,
    template: &ClumpTemplate,
    position: Vec3,
    rotation: Quat,
    velocity: Vec3,
    material: usize,
    tag: u32,
) -> crate::Result<usize> {
    let density = world.materials().material(material).density;
    if let [(offset, r)] = template.spheres()
        && *offset == Vec3::zeros()
    {
        return world.add_sphere(position, velocity, *r, material, tag);
    }
    // Unit density fixes the frame, as `ClumpTemplate::normalised` does; moments scale with ρ.
    let props = template.mass_properties(1.0)?;
    let body = template.in_principal_frame(&props);
    // x = p + R·o = p + R·com + R·q⁻¹·(q·(o − com)): body at p + R·com, oriented R·q⁻¹.
    world.add_body(
        body.spheres(),
        props.mass * density,
        props.inertia_principal * density,
        position + rotation * props.centre_of_mass,
        rotation * props.body_to_principal.inverse(),
        velocity,
        material,
        tag,
    )
}

impl Scenario {
    /// Builds the world: materials and pairs, walls, explicit particles, factories, time step.
    /// `base_dir` is where relative paths (STL files) are taken from, normally
    /// [`Scenario::base_dir`] of the file. Bodies are not re-sorted (see the module doc).
    pub fn build(&self, base_dir: &Path) -> Result<World> {
        let sim = &self.simulation;
        positive("simulation.duration", sim.duration)?;
        let gravity = vec3("simulation.gravity", &sim.gravity)?;
        if let Some(dt) = sim.dt {
            positive("simulation.dt", dt)?;
        }
        let table = self.material_table()?;
        let names = Names { materials: &self.materials, templates: &self.templates };
        self.check_templates()?;
        let mut world = World::new(table, gravity);

        let mut wall_names: Vec<&str> = Vec::new();
        for (i, w) in self.walls.iter().enumerate() {
            let f = format!("walls[{i}]");
            if w.name.is_empty() {
                return Err(invalid(format!("{f}.name"), "must not be empty"));
            }
            if wall_names.contains(&w.name.as_str()) {
                return Err(invalid(format!("{f}.name"), format!("\"{}\" is used by an earlier wall", w.name)));
            }
            wall_names.push(&w.name);
            let material = names.material(&format!("{f}.material"), &w.material)?;
            let shape = wall_shape(&format!("{f}.shape"), &w.shape, base_dir)?;
            let motion = motion(&format!("{f}.motion"), &w.motion)?;
            world
                .add_wall(Wall { name: w.name.clone(), shape, material: material as u16, motion })
                .map_err(|e| invalid(&f, e.to_string()))?;
        }

        for (i, p) in self.particles.iter().enumerate() {
            let f = format!("particles[{i}]");
            let material = names.material(&format!("{f}.material"), &p.material)?;
            let builtin = Names::is_builtin(&p.template);
            if p.radius.is_some() && !builtin && p.template != PAPER_SOIL {
                return Err(invalid(
                    format!("{f}.radius"),
                    format!("applies to built-in templates only; scale template \"{}\" with `scale`", p.template),
                ));
            }
            let radius = positive(format!("{f}.radius"), p.radius.unwrap_or(DEFAULT_RADIUS))?;
            let scale = positive(format!("{f}.scale"), p.scale)?;
            let template = names.template(&format!("{f}.template"), &p.template, radius, scale)?;
            let position = vec3(format!("{f}.position"), &p.position)?;
            let velocity = vec3(format!("{f}.velocity"), &p.velocity)?;
            let omega = vec3(format!("{f}.angular_velocity"), &p.angular_velocity)?;
            let rotation = Quat::from_scaled_axis(vec3(format!("{f}.orientation"), &p.orientation)?);
            let b = add_template_body(&mut world, &template, position, rotation, velocity, material, p.tag)
                .map_err(|e| invalid(&f, e.to_string()))?;
            world.set_angular_velocity(b, omega);
        }

        for (i, fs) in self.factories.iter().enumerate() {
            self.run_factory(&mut world, &names, i, fs)?;
        }

        if let Some(d) = &self.domain {
            let domain =
                crate::domain::Domain::new(vec3("domain.min", &d.min)?, vec3("domain.max", &d.max)?).map_err(|e| {
                    match e {
                        crate::DemError::Invalid { reason, .. } => invalid("domain", reason),
                        other => invalid("domain", other.to_string()),
                    }
                })?;
            if let Some((b, p)) = world.bodies.position.iter().enumerate().find(|(_, p)| !domain.contains(p)) {
                return Err(invalid("domain", format!("body {b} starts outside it, at ({}, {}, {}) m", p.x, p.y, p.z)));
            }
            world.set_domain(Some(domain));
        }
        self.check_pairs(&world)?;
        // Bodies close in space close in memory (see `World::sort_spatially`); probes and VTK
        // files follow them by id.
        world.set_sort_interval(sim.sort_interval);
        world.sort_spatially();
        if let Some(dt) = sim.dt {
            world.set_time_step(dt).map_err(|e| invalid("simulation.dt", e.to_string()))?;
        }
        world.validate().map_err(|e| invalid("scenario", e.to_string()))?;
        self.check_probes(&world)?;
        Ok(world)
    }

    fn material_table(&self) -> Result<MaterialTable> {
        if self.materials.is_empty() {
            return Err(invalid("materials", "at least one [[materials]] table is needed"));
        }
        let mut mats = Vec::new();
        for (i, m) in self.materials.iter().enumerate() {
            let f = format!("materials[{i}]");
            if m.name.is_empty() {
                return Err(invalid(format!("{f}.name"), "must not be empty"));
            }
            if self.materials[..i].iter().any(|o| o.name == m.name) {
                return Err(invalid(format!("{f}.name"), format!("\"{}\" is defined twice", m.name)));
            }
            positive(format!("{f}.density"), m.density)?;
            positive(format!("{f}.shear_modulus"), m.shear_modulus)?;
            if !(m.poisson.is_finite() && (0.0..0.5).contains(&m.poisson)) {
                return Err(invalid(format!("{f}.poisson"), format!("must be in [0, 0.5), got {}", m.poisson)));
            }
            mats.push(Material {
                name: m.name.clone(),
                density: m.density,
                shear_modulus: m.shear_modulus,
                poisson: m.poisson,
            });
        }
        let mut table = MaterialTable::new(mats).map_err(|e| invalid("materials", e.to_string()))?;
        let names = Names { materials: &self.materials, templates: &[] };
        let mut seen: Vec<(usize, usize)> = Vec::new();
        for (i, p) in self.pairs.iter().enumerate() {
            let f = format!("pairs[{i}]");
            let a = names.material(&format!("{f}.materials"), &p.materials[0])?;
            let b = names.material(&format!("{f}.materials"), &p.materials[1])?;
            let key = (a.min(b), a.max(b));
            if seen.contains(&key) {
                return Err(invalid(
                    format!("{f}.materials"),
                    format!("the pair [\"{}\", \"{}\"] is set twice", p.materials[0], p.materials[1]),
                ));
            }
            seen.push(key);
            if !(p.restitution.is_finite() && p.restitution > 0.0 && p.restitution <= 1.0) {
                return Err(invalid(format!("{f}.restitution"), format!("must be in (0, 1], got {}", p.restitution)));
            }
            non_negative(format!("{f}.static_friction"), p.static_friction)?;
            non_negative(format!("{f}.rolling_friction"), p.rolling_friction)?;
            non_negative(format!("{f}.surface_energy"), p.surface_energy)?;
            let params = PairParams {
                restitution: p.restitution,
                static_friction: p.static_friction,
                rolling_friction: p.rolling_friction,
                surface_energy: p.surface_energy,
            };
            table.set_pair(a, b, params).map_err(|e| invalid(&f, e.to_string()))?;
        }
        Ok(table)
    }

    fn check_templates(&self) -> Result<()> {
        for (i, t) in self.templates.iter().enumerate() {
            let f = format!("templates[{i}]");
            if Names::is_builtin(&t.name) || t.name == PAPER_SOIL {
                return Err(invalid(format!("{f}.name"), format!("\"{}\" is a built-in name", t.name)));
            }
            if t.name.is_empty() {
                return Err(invalid(format!("{f}.name"), "must not be empty"));
            }
            if self.templates[..i].iter().any(|o| o.name == t.name) {
                return Err(invalid(format!("{f}.name"), format!("\"{}\" is defined twice", t.name)));
            }
            if t.spheres.is_empty() {
                return Err(invalid(format!("{f}.spheres"), "needs at least one sphere [x, y, z, r]"));
            }
            for (k, s) in t.spheres.iter().enumerate() {
                for (c, v) in ["x", "y", "z"].iter().zip(s) {
                    finite(format!("{f}.spheres[{k}].{c}"), *v)?;
                }
                if !(s[3].is_finite() && s[3] > 0.0) {
                    return Err(invalid(format!("{f}.spheres[{k}]"), format!("radius must be positive, got {}", s[3])));
                }
            }
        }
        Ok(())
    }

    fn run_factory(&self, world: &mut World, names: &Names, i: usize, fs: &FactorySpec) -> Result<()> {
        let f = format!("factories[{i}]");
        let material = names.material(&format!("{f}.material"), &fs.material)?;
        let radius = positive(format!("{f}.radius"), fs.radius.unwrap_or(DEFAULT_RADIUS))?;
        let region = region(&format!("{f}.region"), &fs.region)?;
        let mix = match &fs.shapes {
            ShapesSpec::Named(n) if n == PAPER_SOIL => {
                ShapeMix::paper_soil(radius).map_err(|e| invalid(format!("{f}.shapes"), e.to_string()))?
            }
            ShapesSpec::Named(n) => ShapeMix::single(names.template(&format!("{f}.shapes"), n, radius, 1.0)?),
            ShapesSpec::Mix(entries) => {
                if entries.is_empty() {
                    return Err(invalid(format!("{f}.shapes"), "the list is empty"));
                }
                let mut v = Vec::new();
                for (k, e) in entries.iter().enumerate() {
                    let t = names.template(&format!("{f}.shapes[{k}].template"), &e.template, radius, 1.0)?;
                    v.push((t, non_negative(format!("{f}.shapes[{k}].fraction"), e.fraction)?));
                }
                ShapeMix::new(v).map_err(|e| invalid(format!("{f}.shapes"), e.to_string()))?
            }
        };
        let size = match &fs.size {
            SizeSpec::Fixed { scale } => SizeDistribution::Fixed(*scale),
            SizeSpec::Uniform { min, max } => SizeDistribution::Uniform { min: *min, max: *max },
            SizeSpec::Normal { mean, sd } => SizeDistribution::Normal { mean: *mean, sd: *sd },
            SizeSpec::Discrete { scales } => SizeDistribution::Discrete(scales.iter().map(|s| (s[0], s[1])).collect()),
        };
        size.validate().map_err(|e| invalid(format!("{f}.size"), e.to_string()))?;
        let target = match (fs.count, fs.mass) {
            (Some(n), None) => Target::Count(n),
            (None, Some(m)) => Target::Mass(non_negative(format!("{f}.mass"), m)?),
            (Some(_), Some(_)) => return Err(invalid(&f, "give `count` or `mass`, not both")),
            (None, None) => return Err(invalid(&f, "needs a target: `count` (particles) or `mass` (kg)")),
        };
        let velocity = vec3(format!("{f}.velocity"), &fs.velocity)?;
        let density = world.materials().material(material).density;
        let existing: Vec<(Vec3, f64)> =
            world.spheres.position.iter().copied().zip(world.spheres.radius.iter().copied()).collect();
        let seed = fs.seed.unwrap_or(self.simulation.seed.wrapping_add(i as u64));
        let mut factory =
            Factory::new(region, mix, size, target, density).with_seed(seed).with_tag(fs.tag).with_existing(existing);
        if let Some(n) = fs.max_attempts {
            factory = factory.with_max_attempts(n);
        }
        let placed = factory.generate().map_err(|e| invalid(&f, e.to_string()))?;
        // The placed bodies are in their templates' principal frames (`body_templates`); adding
        // them with `add_body` keeps that frame exactly, where re-normalising a template with equal
        // moments could turn it within its degenerate eigenbasis and move its spheres.
        let bodies = factory.body_templates();
        let mut unit_inertia = Vec::new();
        for (t, _) in factory.mix.entries() {
            unit_inertia.push(t.mass_properties(1.0).map_err(|e| invalid(&f, e.to_string()))?.inertia_principal);
        }
        for p in &placed {
            let s = p.scale;
            let spheres: Vec<(Vec3, f64)> = bodies[p.template].spheres().iter().map(|(o, r)| (o * s, r * s)).collect();
            let inertia = unit_inertia[p.template] * density * s.powi(5);
            world
                .add_body(&spheres, p.mass, inertia, p.position, p.orientation, velocity, material, p.tag)
                .map_err(|e| invalid(&f, e.to_string()))?;
        }
        Ok(())
    }

    /// Every pair of materials that can meet must have its parameters: particle–particle and
    /// particle–wall.
    fn check_pairs(&self, world: &World) -> Result<()> {
        let t = world.materials();
        let mut particle_mats: Vec<usize> = world.spheres.material.iter().map(|&m| m as usize).collect();
        particle_mats.sort_unstable();
        particle_mats.dedup();
        for &a in &particle_mats {
            for &b in &particle_mats {
                if a <= b && t.pair(a, b).is_err() {
                    return Err(invalid(
                        "pairs",
                        format!(
                            "no [[pairs]] entry for materials [\"{}\", \"{}\"]: particles of both are present",
                            t.material(a).name,
                            t.material(b).name
                        ),
                    ));
                }
            }
            for (i, w) in world.walls.iter().enumerate() {
                let b = w.material as usize;
                if t.pair(a, b).is_err() {
                    return Err(invalid(
                        "pairs",
                        format!(
                            "no [[pairs]] entry for materials [\"{}\", \"{}\"]: particles of {} can touch walls[{i}] \"{}\"",
                            t.material(a).name,
                            t.material(b).name,
                            t.material(a).name,
                            w.name
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_probes(&self, world: &World) -> Result<()> {
        let out = &self.output;
        if let Some(v) = out.vtk_interval {
            positive("output.vtk_interval", v)?;
        }
        if let Some(v) = out.series_interval {
            positive("output.series_interval", v)?;
        }
        let n = world.bodies.len();
        let mut used: Vec<String> = self.walls.iter().map(|w| w.name.clone()).collect();
        for (i, p) in out.probes.iter().enumerate() {
            let f = format!("output.probes[{i}]");
            let check = |field: String, b: usize| {
                if b < n {
                    Ok(())
                } else {
                    Err(invalid(
                        field,
                        format!("body {b} does not exist (the scenario has {n} bodies, numbered from 0)"),
                    ))
                }
            };
            match (p.body, p.bodies) {
                (Some(b), None) => check(format!("{f}.body"), b)?,
                (None, Some([a, b])) => {
                    check(format!("{f}.bodies"), a)?;
                    check(format!("{f}.bodies"), b)?;
                    if a == b {
                        return Err(invalid(format!("{f}.bodies"), "must name two different bodies"));
                    }
                }
                _ => {
                    return Err(invalid(
                        &f,
                        "give `body = N` (a particle probe) or `bodies = [A, B]` (a contact probe), one of them",
                    ));
                }
            }
            let name = probe_name(p);
            if name.is_empty() || name.contains([',', '"', '\n']) {
                return Err(invalid(format!("{f}.name"), "must be non-empty, without commas or quotes"));
            }
            if used.contains(&name) {
                return Err(invalid(format!("{f}.name"), format!("\"{name}\" is already a wall or probe name")));
            }
            used.push(name);
        }
        Ok(())
    }
}

/// The column prefix of a probe: its name, or `body<N>` / `contact<A>_<B>`.
pub(crate) fn probe_name(p: &ProbeSpec) -> String {
    match (&p.name, p.body, p.bodies) {
        (Some(n), _, _) => n.clone(),
        (None, Some(b), _) => format!("body{b}"),
        (None, _, Some([a, b])) => format!("contact{a}_{b}"),
        _ => "probe".into(),
    }
}

fn region(f: &str, r: &RegionSpec) -> Result<Region> {
    let region = match r {
        RegionSpec::Box { min, max } => {
            let (lo, hi) = (vec3(format!("{f}.min"), min)?, vec3(format!("{f}.max"), max)?);
            if !(0..3).all(|k| hi[k] > lo[k]) {
                return Err(invalid(
                    format!("{f}.max"),
                    format!("must exceed min on every axis: min {min:?}, max {max:?}"),
                ));
            }
            Region::Box { min: lo, max: hi }
        }
        RegionSpec::Cylinder { centre, radius, z_min, z_max } => {
            finite(format!("{f}.centre"), centre[0])?;
            finite(format!("{f}.centre"), centre[1])?;
            positive(format!("{f}.radius"), *radius)?;
            finite(format!("{f}.z_min"), *z_min)?;
            if !(z_max.is_finite() && z_max > z_min) {
                return Err(invalid(format!("{f}.z_max"), format!("must exceed z_min ({z_min}), got {z_max}")));
            }
            Region::Cylinder { centre_x: centre[0], centre_y: centre[1], radius: *radius, z_min: *z_min, z_max: *z_max }
        }
    };
    Ok(region)
}

fn motion(f: &str, m: &MotionSpec) -> Result<Motion> {
    let start = finite(format!("{f}.start"), m.start)?;
    let stop = match m.stop {
        Some(s) if s.is_nan() || s <= start => {
            return Err(invalid(format!("{f}.stop"), format!("must be after start ({start} s), got {s}")));
        }
        Some(s) => s,
        None => f64::INFINITY,
    };
    Ok(Motion {
        velocity: vec3(format!("{f}.velocity"), &m.velocity)?,
        angular_velocity: vec3(format!("{f}.angular_velocity"), &m.angular_velocity)?,
        pivot: vec3(format!("{f}.pivot"), &m.pivot)?,
        start,
        stop,
    })
}

fn translated(mesh: TriMesh, by: Vec3) -> TriMesh {
    if by == Vec3::zeros() { mesh } else { mesh.transformed(&mesh::Pose::from_translation(by)) }
}

fn wall_shape(f: &str, s: &WallShapeSpec, base_dir: &Path) -> Result<WallShape> {
    let mesh_err = |e: mesh::MeshError| invalid(f, e.to_string());
    let shape = match s {
        WallShapeSpec::Plane { point, normal } => WallShape::Plane {
            point: vec3(format!("{f}.point"), point)?,
            normal: direction(format!("{f}.normal"), normal)?,
        },
        WallShapeSpec::Rectangle { centre, half_u, half_v } => {
            let u = vec3(format!("{f}.half_u"), half_u)?;
            let v = vec3(format!("{f}.half_v"), half_v)?;
            direction(format!("{f}.half_u"), half_u)?;
            direction(format!("{f}.half_v"), half_v)?;
            // The contact code takes the two axes as orthonormal; a skewed plate would be wrong.
            if u.dot(&v).abs() > 1e-9 * u.norm() * v.norm() {
                return Err(invalid(format!("{f}.half_v"), "must be perpendicular to half_u"));
            }
            WallShape::Rectangle { centre: vec3(format!("{f}.centre"), centre)?, half_u: u, half_v: v }
        }
        WallShapeSpec::Cylinder { base, axis, radius, height } => WallShape::Cylinder {
            base: vec3(format!("{f}.base"), base)?,
            axis: direction(format!("{f}.axis"), axis)?,
            radius: positive(format!("{f}.radius"), *radius)?,
            height: positive(format!("{f}.height"), *height)?,
        },
        WallShapeSpec::Box { min, max } => {
            let (lo, hi) = (vec3(format!("{f}.min"), min)?, vec3(format!("{f}.max"), max)?);
            if !(0..3).all(|k| hi[k] > lo[k]) {
                return Err(invalid(
                    format!("{f}.max"),
                    format!("must exceed min on every axis: min {min:?}, max {max:?}"),
                ));
            }
            let cuboid = mesh::cuboid((hi - lo) / 2.0).map_err(mesh_err)?;
            WallShape::Mesh(Arc::new(translated(cuboid, (hi + lo) / 2.0)))
        }
        WallShapeSpec::Stl { path, scale, translate } => {
            let scale = positive(format!("{f}.scale"), *scale)?;
            let by = vec3(format!("{f}.translate"), translate)?;
            let full = base_dir.join(path);
            let m = mesh::stl::from_path(&full).map_err(|e| invalid(format!("{f}.path"), e.to_string()))?;
            let m = if scale == 1.0 {
                m
            } else {
                let vertices = m.vertices().iter().map(|v| v * scale).collect();
                TriMesh::new(vertices, m.triangles().to_vec()).map_err(mesh_err)?
            };
            WallShape::Mesh(Arc::new(translated(m, by)))
        }
        WallShapeSpec::Plate { centre, size, cells } => {
            let c = vec3(format!("{f}.centre"), centre)?;
            positive(format!("{f}.size"), size[0])?;
            positive(format!("{f}.size"), size[1])?;
            let m = mesh::plate(size[0], size[1], cells[0], cells[1]).map_err(mesh_err)?;
            WallShape::Mesh(Arc::new(translated(m, c)))
        }
        WallShapeSpec::Blade { centre, hub_radius, radius, width, bend_angle, radial_segments, width_segments } => {
            let c = vec3(format!("{f}.centre"), centre)?;
            let spec = mesh::BladeSpec {
                hub_radius: *hub_radius,
                radius: *radius,
                width: *width,
                bend_angle: *bend_angle,
                radial_segments: *radial_segments,
                width_segments: *width_segments,
            };
            WallShape::Mesh(Arc::new(translated(mesh::blade(&spec).map_err(mesh_err)?, c)))
        }
    };
    Ok(shape)
}
