//! Legacy VTK (ASCII, version 3.0) POLYDATA snapshots, which ParaView and VisIt read directly.
//!
//! - Particles: one point (and one vertex cell) per sphere, with point data `id` (the body's id, kept
//!   when others are deleted), `sphere`, `radius` (m), `velocity` of the sphere centre (body v + ω × offset, m/s),
//!   `angular_velocity` (rad/s), `tag` and `material` (index in the scenario's materials).
//! - Walls: every wall as triangles at its pose at the snapshot's time, with cell data `wall`
//!   (index in the scenario's walls) and point data `velocity` (of the wall surface, m/s). A plane
//!   is drawn as a square patch centred under the particles and 1.5 times their extent across;
//!   a cylinder as [`CYLINDER_SEGMENTS`] flat sides.
//!
//! Both carry the simulated time and step as field data `TIME` and `CYCLE` (and in the title
//! line); the run's `.vtk.series` files give ParaView the times of a whole series.

use super::fmt_f64;
use crate::math::Vec3;
use crate::wall::Placed;
use crate::world::World;
use std::io::{self, Write};

/// Sides of the polygon a cylinder wall is drawn with: 64 keeps the chord within 0.12 % of the
/// radius, finer than a particle in any practical set-up.
pub const CYLINDER_SEGMENTS: usize = 64;

fn header(w: &mut impl Write, title: &str, world: &World) -> io::Result<()> {
    writeln!(w, "# vtk DataFile Version 3.0")?;
    writeln!(w, "demcal {title} t={} step={}", fmt_f64(world.time), world.step)?;
    writeln!(w, "ASCII")?;
    writeln!(w, "DATASET POLYDATA")?;
    writeln!(w, "FIELD FieldData 2")?;
    writeln!(w, "TIME 1 1 double")?;
    writeln!(w, "{}", fmt_f64(world.time))?;
    writeln!(w, "CYCLE 1 1 int")?;
    writeln!(w, "{}", world.step)
}

fn points(w: &mut impl Write, pts: impl ExactSizeIterator<Item = Vec3>) -> io::Result<()> {
    writeln!(w, "POINTS {} double", pts.len())?;
    for p in pts {
        writeln!(w, "{} {} {}", fmt_f64(p.x), fmt_f64(p.y), fmt_f64(p.z))?;
    }
    Ok(())
}

fn vectors(w: &mut impl Write, name: &str, v: impl Iterator<Item = Vec3>) -> io::Result<()> {
    writeln!(w, "VECTORS {name} double")?;
    for p in v {
        writeln!(w, "{} {} {}", fmt_f64(p.x), fmt_f64(p.y), fmt_f64(p.z))?;
    }
    Ok(())
}

fn scalars<T: std::fmt::Display>(
    w: &mut impl Write,
    name: &str,
    ty: &str,
    v: impl Iterator<Item = T>,
) -> io::Result<()> {
    writeln!(w, "SCALARS {name} {ty} 1")?;
    writeln!(w, "LOOKUP_TABLE default")?;
    for x in v {
        writeln!(w, "{x}")?;
    }
    Ok(())
}

/// Writes the particles of `world` as one point per sphere (see the module doc).
pub fn write_particles(world: &World, w: &mut impl Write) -> io::Result<()> {
    let s = &world.spheres;
    let b = &world.bodies;
    let n = s.len();
    header(w, "particles", world)?;
    points(w, s.position.iter().copied())?;
    writeln!(w, "VERTICES {n} {}", 2 * n)?;
    for i in 0..n {
        writeln!(w, "1 {i}")?;
    }
    if n == 0 {
        return Ok(());
    }
    let body = |i: usize| s.body[i] as usize;
    writeln!(w, "POINT_DATA {n}")?;
    scalars(w, "id", "int", s.body.iter().map(|&k| b.id[k as usize]))?;
    scalars(w, "sphere", "int", 0..n)?;
    scalars(w, "radius", "double", s.radius.iter().map(|r| fmt_f64(*r)))?;
    vectors(
        w,
        "velocity",
        (0..n).map(|i| {
            let k = body(i);
            b.velocity[k] + b.angular_velocity[k].cross(&(s.position[i] - b.position[k]))
        }),
    )?;
    vectors(w, "angular_velocity", (0..n).map(|i| b.angular_velocity[body(i)]))?;
    scalars(w, "tag", "unsigned_int", (0..n).map(|i| b.tag[body(i)]))?;
    scalars(w, "material", "int", s.material.iter())
}

/// The triangles of every wall at the world's time: vertices, triangles, and the wall of each
/// triangle.
pub fn wall_triangles(world: &World) -> (Vec<Vec3>, Vec<[usize; 3]>, Vec<usize>) {
    let (mut verts, mut tris, mut owner) = (Vec::new(), Vec::new(), Vec::new());
    // The patch drawn for an infinite plane: centred under the spheres, 1.5× their extent.
    let s = &world.spheres;
    let (mut lo, mut hi) = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
    for (p, r) in s.position.iter().zip(&s.radius) {
        lo = lo.inf(&p.add_scalar(-r));
        hi = hi.sup(&p.add_scalar(*r));
    }
    let (centre, half) = if s.is_empty() { (Vec3::zeros(), 0.5) } else { ((lo + hi) / 2.0, 0.75 * (hi - lo).norm()) };
    for (k, wall) in world.walls.iter().enumerate() {
        let pose = wall.motion.pose(world.time);
        let first = verts.len();
        let mut quad = |verts: &mut Vec<Vec3>, c: Vec3, u: Vec3, v: Vec3| {
            let o = verts.len();
            verts.extend([c - u - v, c + u - v, c + u + v, c - u + v]);
            tris.extend([[o, o + 1, o + 2], [o, o + 2, o + 3]]);
        };
        match wall.shape.placed(&pose) {
            Placed::Plane { point, normal } => {
                let c = centre - normal * (centre - point).dot(&normal);
                let u = normal.cross(&if normal.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() }).normalize();
                let v = normal.cross(&u);
                quad(&mut verts, c, u * half, v * half);
            }
            Placed::Rectangle { centre, u, v, lu, lv, .. } => quad(&mut verts, centre, u * lu, v * lv),
            Placed::Cylinder { base, axis, radius, height } => {
                let e1 = axis.cross(&if axis.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() }).normalize();
                let e2 = axis.cross(&e1);
                let m = CYLINDER_SEGMENTS;
                for ring in 0..2 {
                    for j in 0..m {
                        let a = std::f64::consts::TAU * j as f64 / m as f64;
                        verts.push(base + axis * (height * ring as f64) + (e1 * a.cos() + e2 * a.sin()) * radius);
                    }
                }
                for j in 0..m {
                    let (a, b) = (first + j, first + (j + 1) % m);
                    tris.extend([[a, b, b + m], [a, b + m, a + m]]);
                }
            }
            Placed::Mesh(mesh, mpose) => {
                verts.extend(mesh.vertices().iter().map(|v| mpose.point_to_world(v)));
                tris.extend(mesh.triangles().iter().map(|t| t.map(|i| first + i as usize)));
            }
        }
        owner.resize(tris.len(), k);
    }
    (verts, tris, owner)
}

/// Writes every wall as triangles at its current pose (see the module doc).
pub fn write_walls(world: &World, w: &mut impl Write) -> io::Result<()> {
    let (verts, tris, owner) = wall_triangles(world);
    header(w, "walls", world)?;
    // Each vertex's wall, for its surface velocity.
    let mut vertex_wall = vec![0; verts.len()];
    for (t, k) in tris.iter().zip(&owner) {
        for &i in t {
            vertex_wall[i] = *k;
        }
    }
    let poses: Vec<_> = world.walls.iter().map(|wall| wall.motion.pose(world.time)).collect();
    points(w, verts.iter().copied())?;
    writeln!(w, "POLYGONS {} {}", tris.len(), 4 * tris.len())?;
    for t in &tris {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    if !verts.is_empty() {
        writeln!(w, "POINT_DATA {}", verts.len())?;
        vectors(w, "velocity", verts.iter().zip(&vertex_wall).map(|(p, &k)| poses[k].velocity_at(p)))?;
    }
    if !tris.is_empty() {
        writeln!(w, "CELL_DATA {}", tris.len())?;
        scalars(w, "wall", "int", owner.iter())?;
    }
    Ok(())
}
