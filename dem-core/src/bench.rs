//! The peer benchmark case: a poured column of soil spheres in a steel cylinder on a steel plate,
//! settled and then lifted at 0.1 m/s, as `shared/bench/peers/gen_case.py` builds it for
//! LIGGGHTS, LAMMPS and Yade, so that timings compare one to one.
//!
//! Spheres R = 2 mm of the paper's soil; soil–soil e = 0.207, μs = 0.596, μr = 0.01, γ = 0.2 J/m²;
//! soil–steel e = 0.369, μs = 0.589, μr = 0.146, no cohesion; dt = 20 % of the Rayleigh time.
//! Cylinder radius 35 mm·(N/5000)^⅓; an FCC lattice of spacing 2.3R jittered by ±0.08R, clipped
//! to the cylinder, its N lowest sites kept; the cylinder is H0 + 10 mm tall with its rim 0.5 mm
//! above the plate. The cylinder here is the analytic open cylinder (the peers use an STL mesh of
//! the same surface).

use crate::error::Result;
use crate::material::{MaterialTable, PairParams, paper_soil, q235_steel};
use crate::math::Vec3;
use crate::wall::{Motion, Wall, WallShape};
use crate::world::World;

/// Sphere radius of the benchmark, m.
pub const RADIUS: f64 = 0.002;
/// Lift speed, m/s.
pub const LIFT_SPEED: f64 = 0.1;

/// The geometry of one benchmark size.
#[derive(Debug, Clone)]
pub struct PeerCase {
    /// Sphere centres, m.
    pub positions: Vec<Vec3>,
    /// Cylinder radius, m.
    pub cylinder_radius: f64,
    /// Cylinder height, m.
    pub cylinder_height: f64,
    /// Height of the cylinder's lower rim above the plate, m.
    pub rim: f64,
}

impl PeerCase {
    /// The case for `n` spheres, with the lattice of `gen_case.py` and a jitter of the same size
    /// from this crate's own seeded generator (the peers' jitter comes from numpy; pass its
    /// `data.lmp` positions to [`PeerCase::with_positions`] for the identical packing).
    pub fn generate(n: usize) -> Self {
        let r = RADIUS;
        let rc = 0.035 * (n as f64 / 5000.0).powf(1.0 / 3.0);
        let s = 2.3 * r;
        let a = s * 2f64.sqrt();
        let jit = 0.08 * r;
        let rmax = rc - 1.1 * r - jit * 2f64.sqrt();
        let nx = (rmax / a).ceil() as i64 + 1;
        let area_cells = std::f64::consts::PI * rmax * rmax / (a * a);
        let nz = (n as f64 / (4.0 * area_cells)).ceil() as i64 + 3;
        let basis = [[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]];
        let mut pts = Vec::new();
        for i in -nx..=nx {
            for j in -nx..=nx {
                for k in 0..nz {
                    for b in basis {
                        let p =
                            Vec3::new((i as f64 + b[0]) * a, (j as f64 + b[1]) * a, (k as f64 + b[2]) * a + 1.2 * r);
                        if p.x.hypot(p.y) <= rmax {
                            pts.push(p);
                        }
                    }
                }
            }
        }
        // The N lowest sites, then by radius and azimuth, as gen_case.py orders them.
        pts.sort_by(|p, q| {
            (p.z, p.x.hypot(p.y), p.y.atan2(p.x)).partial_cmp(&(q.z, q.x.hypot(q.y), q.y.atan2(q.x))).expect("finite")
        });
        pts.truncate(n);
        let mut rng = crate::factory::SplitMix64::new(20240601 + n as u64);
        let mut uniform = || rng.next_f64();
        for p in &mut pts {
            for k in 0..3 {
                p[k] += (2.0 * uniform() - 1.0) * jit;
            }
        }
        Self::with_positions(pts, rc)
    }

    /// The case for given sphere centres (for example read from the peers' `data.lmp`).
    pub fn with_positions(positions: Vec<Vec3>, cylinder_radius: f64) -> Self {
        let h0 = positions.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max) + RADIUS;
        PeerCase { positions, cylinder_radius, cylinder_height: h0 + 0.010, rim: 0.0005 }
    }

    /// Time step, s: 20 % of the Rayleigh time of the soil spheres (2.70047e-5 s).
    pub fn time_step() -> f64 {
        let s = paper_soil();
        0.2 * crate::timestep::rayleigh(RADIUS, 1061.0, s.shear_modulus, s.poisson)
    }

    /// The world: spheres, plate and cylinder; the lift starts after `settle_steps`.
    pub fn world(&self, settle_steps: u64) -> Result<World> {
        let mut soil = paper_soil();
        soil.density = 1061.0; // gen_case.py rounds the paper's 1061.4
        let mut t = MaterialTable::new(vec![soil, q235_steel()])?;
        t.set_pair(
            0,
            0,
            PairParams { restitution: 0.207, static_friction: 0.596, rolling_friction: 0.01, surface_energy: 0.2 },
        )?;
        t.set_pair(
            0,
            1,
            PairParams { restitution: 0.369, static_friction: 0.589, rolling_friction: 0.146, surface_energy: 0.0 },
        )?;
        let mut w = World::new(t, Vec3::new(0.0, 0.0, -9.81));
        for p in &self.positions {
            w.add_sphere(*p, Vec3::zeros(), RADIUS, 0, 0)?;
        }
        w.add_wall(Wall {
            name: "plate".into(),
            shape: WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() },
            material: 1,
            motion: Motion::fixed(),
        })?;
        let dt = Self::time_step();
        w.add_wall(Wall {
            name: "cylinder".into(),
            shape: WallShape::Cylinder {
                base: Vec3::new(0.0, 0.0, self.rim),
                axis: Vec3::z(),
                radius: self.cylinder_radius,
                height: self.cylinder_height,
            },
            material: 1,
            motion: Motion {
                velocity: Vec3::new(0.0, 0.0, LIFT_SPEED),
                start: settle_steps as f64 * dt,
                ..Motion::fixed()
            },
        })?;
        w.set_time_step(dt)?;
        // LIGGGHTS sorts atoms spatially by default; so does this case.
        w.sort_spatially();
        Ok(w)
    }
}

/// Sphere centres from a LAMMPS/LIGGGHTS data file (`atom-ID type diameter density x y z`).
pub fn read_lammps_data(text: &str) -> Vec<Vec3> {
    let mut out = Vec::new();
    let mut in_atoms = false;
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with("Atoms") {
            in_atoms = true;
            continue;
        }
        if !in_atoms || t.is_empty() {
            continue;
        }
        let f: Vec<f64> = t.split_whitespace().filter_map(|x| x.parse().ok()).collect();
        if f.len() >= 7 {
            out.push(Vec3::new(f[4], f[5], f[6]));
        } else {
            break;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_has_n_non_overlapping_spheres_inside_the_cylinder() {
        let c = PeerCase::generate(5000);
        assert_eq!(c.positions.len(), 5000);
        assert!((c.cylinder_radius - 0.035).abs() < 1e-12);
        for p in &c.positions {
            assert!(p.x.hypot(p.y) + RADIUS < c.cylinder_radius);
        }
        // Jittered lattice of spacing 2.3R with jitter ±0.08R: nearest distance > 2R everywhere;
        // check a sample against all others.
        for i in (0..5000).step_by(97) {
            for j in 0..5000 {
                if i != j {
                    assert!((c.positions[i] - c.positions[j]).norm() > 2.0 * RADIUS);
                }
            }
        }
        // gen_case.py gives H0 = 105 mm for N = 5000.
        assert!((c.cylinder_height - 0.010 - 0.105).abs() < 0.003, "{}", c.cylinder_height);
        assert!((PeerCase::time_step() - 2.70047e-5).abs() < 1e-9);
    }
}
