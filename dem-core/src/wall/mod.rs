//! Walls: analytic planes, rectangular plates and open cylinders (and triangle meshes), each with
//! a material and a kinematic schedule. Walls have infinite mass; the forces on them are recorded.

pub mod motion;

use crate::math::{Vec3, unit};
pub use motion::{Motion, Pose};
use serde::{Deserialize, Serialize};

/// The reference geometry of a wall (its placement at time 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case")]
pub enum WallShape {
    /// An infinite one-sided plane: spheres on the side `normal` points to are pushed out.
    Plane {
        /// A point of the plane, m.
        point: Vec3,
        /// Unit normal towards the particles.
        normal: Vec3,
    },
    /// A thin rectangular plate, two-sided, with edges: centre, two in-plane half-axes.
    Rectangle {
        /// Centre, m.
        centre: Vec3,
        /// First half-axis (direction × half-length), m.
        half_u: Vec3,
        /// Second half-axis, perpendicular to the first, m.
        half_v: Vec3,
    },
    /// An open cylindrical shell (no lids), two-sided, with rim edges.
    Cylinder {
        /// Centre of the lower rim, m.
        base: Vec3,
        /// Unit axis from the lower to the upper rim.
        axis: Vec3,
        /// Radius, m.
        radius: f64,
        /// Height, m.
        height: f64,
    },
}

/// A wall: geometry, material index, motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    /// Name, for outputs (`plate`, `cylinder`).
    pub name: String,
    /// Geometry at time 0.
    pub shape: WallShape,
    /// Material index in the material table.
    pub material: u16,
    /// Kinematic schedule.
    pub motion: Motion,
}

/// One contact candidate of a sphere with a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallHit {
    /// Identifies the contacted feature within the wall, for tangential history (0 for analytic walls).
    pub key: u32,
    /// Closest point of the wall, world frame, m.
    pub point: Vec3,
    /// Unit normal from the wall to the sphere centre.
    pub normal: Vec3,
    /// Overlap r − distance, m (negative: a gap, reported within `range`).
    pub overlap: f64,
}

impl WallShape {
    /// The closest point of the wall to world point `c` at `pose`, and the normal from it to `c`
    /// (with a fallback normal when `c` lies exactly on the wall).
    fn closest(&self, pose: &Pose, c: &Vec3) -> Option<(Vec3, Vec3)> {
        let local = pose.unapply(c);
        let (q, fallback) = match self {
            WallShape::Plane { point, normal } => {
                let d = (local - point).dot(normal);
                if d < 0.0 {
                    return None; // behind a one-sided plane: never pulled through
                }
                (local - normal * d, *normal)
            }
            WallShape::Rectangle { centre, half_u, half_v } => {
                let r = local - centre;
                let (lu, lv) = (half_u.norm(), half_v.norm());
                let (u, v) = (half_u / lu, half_v / lv);
                let a = r.dot(&u).clamp(-lu, lu);
                let b = r.dot(&v).clamp(-lv, lv);
                let n = u.cross(&v);
                let side = if r.dot(&n) >= 0.0 { n } else { -n };
                (centre + u * a + v * b, side)
            }
            WallShape::Cylinder { base, axis, radius, height } => {
                let r = local - base;
                let h = r.dot(axis);
                let radial = r - axis * h;
                let dir = unit(&radial)?; // on the axis: equidistant from the whole shell
                let q = base + axis * h.clamp(0.0, *height) + dir * *radius;
                let inward = if radial.norm() <= *radius { -dir } else { dir };
                (q, inward)
            }
        };
        let qw = pose.apply(&q);
        let n = unit(&(c - qw)).unwrap_or_else(|| pose.rotation.transform_vector(&fallback));
        Some((qw, n))
    }

    /// The contact of a sphere (centre `c`, radius `r`) when its gap is below `range`.
    pub fn hit(&self, pose: &Pose, c: &Vec3, r: f64, range: f64) -> Option<WallHit> {
        let (q, n) = self.closest(pose, c)?;
        let dist = (c - q).norm();
        let overlap = r - dist;
        (overlap > -range).then_some(WallHit { key: 0, point: q, normal: n, overlap })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still() -> Pose {
        Motion::fixed().pose(0.0)
    }

    #[test]
    fn plane_contact_has_the_plane_normal_and_overlap() {
        let w = WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() };
        let h = w.hit(&still(), &Vec3::new(0.3, -0.2, 0.0009), 0.001, 0.0).unwrap();
        assert!((h.overlap - 0.0001).abs() < 1e-15);
        assert!((h.normal - Vec3::z()).norm() < 1e-12);
        assert!(w.hit(&still(), &Vec3::new(0.0, 0.0, 0.0011), 0.001, 0.0).is_none());
    }

    #[test]
    fn cylinder_pushes_inside_spheres_towards_the_axis_and_rims_act_as_edges() {
        let w = WallShape::Cylinder { base: Vec3::zeros(), axis: Vec3::z(), radius: 0.035, height: 0.2 };
        let h = w.hit(&still(), &Vec3::new(0.0345, 0.0, 0.1), 0.001, 0.0).unwrap();
        assert!((h.overlap - 0.0005).abs() < 1e-12);
        assert!((h.normal + Vec3::x()).norm() < 1e-9, "{:?}", h.normal);
        // Just below the lower rim, the rim circle is the closest point.
        let h = w.hit(&still(), &Vec3::new(0.035, 0.0, -0.0005), 0.001, 0.0).unwrap();
        assert!((h.normal + Vec3::z()).norm() < 1e-9 && (h.overlap - 0.0005).abs() < 1e-12);
    }

    #[test]
    fn rectangle_has_edges_and_two_sides() {
        let w = WallShape::Rectangle { centre: Vec3::zeros(), half_u: Vec3::x() * 0.1, half_v: Vec3::y() * 0.05 };
        let below = w.hit(&still(), &Vec3::new(0.0, 0.0, -0.0005), 0.001, 0.0).unwrap();
        assert!((below.normal + Vec3::z()).norm() < 1e-12);
        let edge = w.hit(&still(), &Vec3::new(0.1005, 0.0, 0.0), 0.001, 0.0).unwrap();
        assert!((edge.normal - Vec3::x()).norm() < 1e-12);
        assert!(w.hit(&still(), &Vec3::new(0.2, 0.0, 0.0), 0.001, 0.0).is_none());
    }

    #[test]
    fn moving_wall_carries_its_contact() {
        let w = WallShape::Plane { point: Vec3::zeros(), normal: Vec3::z() };
        let m = Motion { velocity: Vec3::new(0.0, 0.0, 0.1), ..Motion::fixed() };
        let h = w.hit(&m.pose(0.01), &Vec3::new(0.0, 0.0, 0.0015), 0.001, 0.0).unwrap();
        assert!((h.overlap - 0.0005).abs() < 1e-12);
    }
}
