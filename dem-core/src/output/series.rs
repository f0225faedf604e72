//! The CSV time series of a run, one row per interval.
//!
//! Columns: `time` (s), `step`, `kinetic_energy`, `potential_energy` (gravity, relative to the
//! origin), `elastic_energy` (Hertzian normal overlaps) in J, `contacts` (sphere–sphere and
//! sphere–wall contacts in force); per wall `<name>.fx,.fy,.fz` (force on the wall, N) and
//! `<name>.tx,.ty,.tz` (torque about its current pivot, N·m); per particle probe
//! `<name>.x,.y,.z` (m), `.vx,.vy,.vz` (m/s), `.wx,.wy,.wz` (rad/s) of the body; per contact
//! probe `<name>.overlap` (summed over the sphere pairs of the two bodies, m), `<name>.fx,.fy,.fz`
//! (force on the first body from the second, N) and `<name>.contacts` (sphere pairs in contact).
//! Numbers are written in their shortest round-trip form, so the same run gives the same bytes.

use super::fmt_f64;
use crate::math::Vec3;
use crate::scenario::ProbeSpec;
use crate::world::World;
use std::io::{self, Write};

/// A probe resolved against a world.
#[derive(Debug, Clone, PartialEq)]
pub enum Probe {
    /// Position, velocity, angular velocity of one body.
    Particle {
        /// Column prefix.
        name: String,
        /// Body id (its number in creation order, [`crate::particle::Bodies::id`]).
        body: usize,
    },
    /// Summed overlap and force between two bodies.
    Contact {
        /// Column prefix.
        name: String,
        /// The two bodies' ids; forces are those on the first.
        bodies: [usize; 2],
    },
}

impl Probe {
    /// The probe a [`ProbeSpec`] asks for (which must have passed the scenario's checks: one of
    /// `body` and `bodies`).
    pub fn from_spec(p: &ProbeSpec) -> Self {
        let name = crate::scenario::probe_name(p);
        match (p.body, p.bodies) {
            (Some(body), _) => Probe::Particle { name, body },
            (None, Some(bodies)) => Probe::Contact { name, bodies },
            (None, None) => Probe::Particle { name, body: 0 },
        }
    }

    /// The bodies it reads.
    pub fn bodies(&self) -> Vec<usize> {
        match self {
            Probe::Particle { body, .. } => vec![*body],
            Probe::Contact { bodies, .. } => bodies.to_vec(),
        }
    }

    fn columns(&self) -> Vec<String> {
        let (name, cols): (&str, &[&str]) = match self {
            Probe::Particle { name, .. } => (name, &["x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz"]),
            Probe::Contact { name, .. } => (name, &["overlap", "fx", "fy", "fz", "contacts"]),
        };
        cols.iter().map(|c| format!("{name}.{c}")).collect()
    }
}

/// Writes `series.csv` rows.
#[derive(Debug)]
pub struct SeriesWriter<W: Write> {
    out: W,
    probes: Vec<Probe>,
    /// Rows written.
    pub rows: usize,
    /// Step of the last row written.
    pub last_step: Option<u64>,
}

fn push3(row: &mut Vec<String>, v: &Vec3) {
    row.extend(v.iter().map(|x| fmt_f64(*x)));
}

impl<W: Write> SeriesWriter<W> {
    /// The column names for this world's walls and these probes.
    pub fn columns(world: &World, probes: &[Probe]) -> Vec<String> {
        let mut c: Vec<String> = ["time", "step", "kinetic_energy", "potential_energy", "elastic_energy", "contacts"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for w in &world.walls {
            c.extend(["fx", "fy", "fz", "tx", "ty", "tz"].iter().map(|k| format!("{}.{k}", w.name)));
        }
        for p in probes {
            c.extend(p.columns());
        }
        c
    }

    /// A writer that has written the header line.
    pub fn new(mut out: W, world: &World, probes: Vec<Probe>) -> io::Result<Self> {
        writeln!(out, "{}", Self::columns(world, &probes).join(","))?;
        Ok(SeriesWriter { out, probes, rows: 0, last_step: None })
    }

    /// The values of one row for the world's current state.
    pub fn row(world: &World, probes: &[Probe]) -> Vec<String> {
        let mut row = vec![
            fmt_f64(world.time),
            world.step.to_string(),
            fmt_f64(world.kinetic_energy()),
            fmt_f64(world.potential_energy()),
            fmt_f64(world.elastic_energy()),
            world.contact_count().to_string(),
        ];
        for (f, t) in world.wall_force.iter().zip(&world.wall_torque) {
            push3(&mut row, f);
            push3(&mut row, t);
        }
        let b = &world.bodies;
        let contacts = if probes.iter().any(|p| matches!(p, Probe::Contact { .. })) {
            // `run` turns recording on when a contact probe is asked for.
            world.sphere_contacts().unwrap_or_default()
        } else {
            Vec::new()
        };
        for p in probes {
            match p {
                Probe::Particle { body, .. } => match world.body_index(*body as u64) {
                    Some(i) => {
                        push3(&mut row, &b.position[i]);
                        push3(&mut row, &b.velocity[i]);
                        push3(&mut row, &b.angular_velocity[i]);
                    }
                    // Deleted for leaving the domain: empty cells, not numbers it does not have.
                    None => row.extend(std::iter::repeat_n(String::new(), 9)),
                },
                Probe::Contact { bodies: [a, c], .. } => {
                    let (mut overlap, mut force, mut n) = (0.0, Vec3::zeros(), 0usize);
                    // A deleted body touches nothing.
                    if let Some((a, c)) = world.body_index(*a as u64).zip(world.body_index(*c as u64)) {
                        for k in &contacts {
                            if k.bodies == [a, c] {
                                force += k.force;
                            } else if k.bodies == [c, a] {
                                force -= k.force;
                            } else {
                                continue;
                            }
                            overlap += k.overlap;
                            n += 1;
                        }
                    }
                    row.push(fmt_f64(overlap));
                    push3(&mut row, &force);
                    row.push(n.to_string());
                }
            }
        }
        row
    }

    /// Writes the row of the world's current state.
    pub fn write_row(&mut self, world: &World) -> io::Result<()> {
        writeln!(self.out, "{}", Self::row(world, &self.probes).join(","))?;
        self.rows += 1;
        self.last_step = Some(world.step);
        Ok(())
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(mut self) -> io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}
