//! Walls: analytic planes, rectangular plates and open cylinders (and triangle meshes), each with
//! a material and a kinematic schedule. Walls have infinite mass; the forces on them are recorded.

pub mod far;
pub mod motion;

use crate::math::Vec3;
use crate::mesh::{MeshFeature, TriMesh, sphere_contacts};
pub use far::FarMarks;
pub use motion::{Motion, Pose};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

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
    /// A triangle mesh (from STL or generated), two-sided; contacts are continuous across shared
    /// edges and vertices. Not serialised: scenario files name the STL file instead.
    #[serde(skip)]
    Mesh(Arc<TriMesh>),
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

/// A wall shape placed in the world at one time: the same geometry with world coordinates, so
/// that each sphere's contact test needs no transforms (a mesh keeps its body frame and pose).
#[derive(Debug, Clone, PartialEq)]
pub enum Placed {
    /// A mesh and its rigid placement.
    Mesh(Arc<TriMesh>, crate::mesh::Pose),
    /// One-sided plane.
    Plane { point: Vec3, normal: Vec3 },
    /// Two-sided rectangle: centre, unit axes, half-lengths, unit normal.
    Rectangle { centre: Vec3, u: Vec3, v: Vec3, lu: f64, lv: f64, normal: Vec3 },
    /// Open cylinder: lower-rim centre, unit axis, radius, height.
    Cylinder { base: Vec3, axis: Vec3, radius: f64, height: f64 },
}

impl WallShape {
    /// The shape at `pose`.
    pub fn placed(&self, pose: &Pose) -> Placed {
        let rot = |v: &Vec3| pose.rotation.transform_vector(v);
        match self {
            WallShape::Plane { point, normal } => Placed::Plane { point: pose.apply(point), normal: rot(normal) },
            WallShape::Rectangle { centre, half_u, half_v } => {
                let (lu, lv) = (half_u.norm(), half_v.norm());
                let (u, v) = (rot(&(half_u / lu)), rot(&(half_v / lv)));
                Placed::Rectangle { centre: pose.apply(centre), u, v, lu, lv, normal: u.cross(&v) }
            }
            WallShape::Cylinder { base, axis, radius, height } => {
                Placed::Cylinder { base: pose.apply(base), axis: rot(axis), radius: *radius, height: *height }
            }
            WallShape::Mesh(mesh) => {
                // x_world = R(x − pivot) + pivot + t = R·x + (pivot − R·pivot + t).
                let t = pose.pivot - pose.rotation.transform_vector(&pose.pivot) + pose.translation;
                Placed::Mesh(mesh.clone(), crate::mesh::Pose::new(pose.rotation, t))
            }
        }
    }

    /// The contact of a sphere (centre `c`, radius `r`) with the wall at `pose` when its gap is
    /// below `range`.
    pub fn hit(&self, pose: &Pose, c: &Vec3, r: f64, range: f64) -> Option<WallHit> {
        self.placed(pose).hit(c, r, range)
    }
}

/// Contact-history key of a mesh feature: two tag bits above the welded feature id.
fn mesh_key(f: &MeshFeature) -> u32 {
    match *f {
        MeshFeature::Face(i) => i,
        MeshFeature::Edge(i) => i | 1 << 30,
        MeshFeature::Vertex(i) => i | 2 << 30,
    }
}

impl Placed {
    /// Every contact of a sphere with this wall into `out` (cleared first): at most one for the
    /// analytic shapes, one per feature within `range` of the surface for a mesh. A mesh is
    /// searched with the sphere grown by `range`, so that a JKR neck held across a gap (overlap
    /// down to the negative break-off overlap) is found as on an analytic wall.
    pub fn hits(&self, c: &Vec3, r: f64, range: f64, out: &mut Vec<WallHit>) {
        out.clear();
        match self {
            Placed::Mesh(mesh, pose) => {
                out.extend(sphere_contacts(mesh, pose, c, r + range.max(0.0)).iter().map(|m| WallHit {
                    key: mesh_key(&m.element),
                    point: m.point,
                    normal: m.normal,
                    overlap: m.overlap - range.max(0.0),
                }))
            }
            _ => out.extend(self.hit(c, r, range)),
        }
    }

    /// The deepest of a mesh's [`Placed::hits`] (kept out of line: the analytic shapes' tests are
    /// on the hot path of every sphere and step).
    #[inline(never)]
    fn deepest_mesh_hit(&self, c: &Vec3, r: f64, range: f64) -> Option<WallHit> {
        let mut all = Vec::new();
        self.hits(c, r, range, &mut all);
        all.into_iter().max_by(|a, b| a.overlap.total_cmp(&b.overlap))
    }

    /// The contact of a sphere (centre `c`, radius `r`) when its gap is below `range` (analytic
    /// shapes; for a mesh, the deepest of [`Placed::hits`]).
    #[inline]
    pub fn hit(&self, c: &Vec3, r: f64, range: f64) -> Option<WallHit> {
        let reach = r + range;
        let (q, fallback) = match self {
            Placed::Mesh(..) => return self.deepest_mesh_hit(c, r, range),
            Placed::Plane { point, normal } => {
                let d = (c - point).dot(normal);
                if !(0.0..reach).contains(&d) {
                    return None; // too far, or behind a one-sided plane (never pulled through)
                }
                return Some(WallHit { key: 0, point: c - normal * d, normal: *normal, overlap: r - d });
            }
            Placed::Rectangle { centre, u, v, lu, lv, normal } => {
                let rel = c - centre;
                let h = rel.dot(normal);
                if h.abs() >= reach {
                    return None;
                }
                let a = rel.dot(u).clamp(-lu, *lu);
                let b = rel.dot(v).clamp(-lv, *lv);
                (centre + u * a + v * b, if h >= 0.0 { *normal } else { -normal })
            }
            Placed::Cylinder { base, axis, radius, height } => {
                let rel = c - base;
                let h = rel.dot(axis);
                if h < -reach || h > height + reach {
                    return None;
                }
                let radial = rel - axis * h;
                // Far from the shell (or on the axis, equidistant from all of it): told from the
                // squared distance, so the spheres in the bulk take no square root.
                let rho2 = radial.norm_squared();
                let (inner, outer) = (radius - reach, radius + reach);
                if rho2 == 0.0 || rho2 >= outer * outer || (inner > 0.0 && rho2 <= inner * inner) {
                    return None;
                }
                let rho = rho2.sqrt();
                let dir = radial * (1.0 / rho);
                let q = base + axis * h.clamp(0.0, *height) + dir * *radius;
                (q, if rho <= *radius { -dir } else { dir })
            }
        };
        let gap = c - q;
        let dist = gap.norm();
        let overlap = r - dist;
        if overlap <= -range {
            return None;
        }
        let n = if dist > 0.0 { gap * (1.0 / dist) } else { fallback };
        Some(WallHit { key: 0, point: q, normal: n, overlap })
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
