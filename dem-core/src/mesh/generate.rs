//! Parametric meshes generated in code: plates, fans, open cylinders, boxes and a rotary blade.
//!
//! These are the walls of the calibration trials (a tilting plate for the sliding angle, a lifting
//! cylinder for the angle of repose, a rotary blade for soil-tool tests) and of the mesh tests. Each
//! generator shares vertices between neighbouring triangles (no welding needed) and winds triangles
//! so their normals point the documented way.

use std::f64::consts::TAU;

use crate::math::Vec3;

use super::error::MeshError;
use super::trimesh::TriMesh;

/// Which way the normals of a generated surface point. Contacts are two-sided, so this matters for
/// volume signs, STL export and renderers, not for forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Facing {
    /// Towards the axis (the inside of a cylinder).
    Inward,
    /// Away from the axis.
    Outward,
}

/// A flat rectangular plate `size_x × size_y` (metres) in the plane z = 0, centred on the origin,
/// with normal +z, split into `nx × ny` cells of two triangles each (all diagonals from the cell's
/// (−x, −y) corner to its (+x, +y) corner).
pub fn plate(size_x: f64, size_y: f64, nx: usize, ny: usize) -> Result<TriMesh, MeshError> {
    positive("plate size_x", size_x)?;
    positive("plate size_y", size_y)?;
    at_least("plate nx", nx, 1)?;
    at_least("plate ny", ny, 1)?;
    let vertices: Vec<Vec3> = (0..=ny)
        .flat_map(|j| {
            (0..=nx).map(move |i| {
                Vec3::new(size_x * (i as f64 / nx as f64 - 0.5), size_y * (j as f64 / ny as f64 - 0.5), 0.0)
            })
        })
        .collect();
    let id = |i: usize, j: usize| (j * (nx + 1) + i) as u32;
    let mut triangles = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::new(vertices, triangles)
}

/// A flat disc of `segments` triangles sharing the centre vertex (index 0, at the origin), radius
/// `radius` (metres), in the plane z = 0 with normal +z. Every triangle meets every other at the
/// centre, which makes it the hardest case for vertex-contact deduplication.
pub fn fan(radius: f64, segments: usize) -> Result<TriMesh, MeshError> {
    positive("fan radius", radius)?;
    at_least("fan segments", segments, 3)?;
    let mut vertices = vec![Vec3::zeros()];
    vertices.extend((0..segments).map(|k| {
        let a = TAU * k as f64 / segments as f64;
        Vec3::new(radius * a.cos(), radius * a.sin(), 0.0)
    }));
    let triangles = (0..segments).map(|k| [0, 1 + k as u32, 1 + ((k + 1) % segments) as u32]).collect();
    TriMesh::new(vertices, triangles)
}

/// An open cylinder (no caps) of `radius` and `height` (metres) around the z axis, from z = 0 to
/// z = `height`: a prism with `segments` flat sides around and `axial_segments` rows of cells up.
/// Its faces are the chords of the circle, so the inscribed radius is `radius · cos(π / segments)`.
pub fn cylinder(
    radius: f64,
    height: f64,
    segments: usize,
    axial_segments: usize,
    facing: Facing,
) -> Result<TriMesh, MeshError> {
    positive("cylinder radius", radius)?;
    positive("cylinder height", height)?;
    at_least("cylinder segments", segments, 3)?;
    at_least("cylinder axial_segments", axial_segments, 1)?;
    let vertices: Vec<Vec3> = (0..=axial_segments)
        .flat_map(|j| {
            let z = height * j as f64 / axial_segments as f64;
            (0..segments).map(move |k| {
                let a = TAU * k as f64 / segments as f64;
                Vec3::new(radius * a.cos(), radius * a.sin(), z)
            })
        })
        .collect();
    let id = |k: usize, j: usize| (j * segments + k % segments) as u32;
    let mut triangles = Vec::with_capacity(2 * segments * axial_segments);
    for j in 0..axial_segments {
        for k in 0..segments {
            // Counter-clockwise seen from outside: around (+θ) then up (+z) gives an outward normal.
            let (a, b, c, d) = (id(k, j), id(k + 1, j), id(k + 1, j + 1), id(k, j + 1));
            match facing {
                Facing::Outward => triangles.extend([[a, b, c], [a, c, d]]),
                Facing::Inward => triangles.extend([[a, c, b], [a, d, c]]),
            }
        }
    }
    TriMesh::new(vertices, triangles)
}

/// A closed box with the given half extents (metres), centred on the origin: 8 vertices, 12
/// triangles, normals outward.
pub fn cuboid(half_extents: Vec3) -> Result<TriMesh, MeshError> {
    for (name, h) in [
        ("cuboid half_extents.x", half_extents.x),
        ("cuboid half_extents.y", half_extents.y),
        ("cuboid half_extents.z", half_extents.z),
    ] {
        positive(name, h)?;
    }
    // Vertex index = x bit + 2·y bit + 4·z bit; a set bit is the + side.
    let vertices: Vec<Vec3> = (0..8u32)
        .map(|i| {
            let s = |bit: u32| if i & bit != 0 { 1.0 } else { -1.0 };
            Vec3::new(s(1) * half_extents.x, s(2) * half_extents.y, s(4) * half_extents.z)
        })
        .collect();
    let mut triangles = Vec::with_capacity(12);
    for axis in 0..3 {
        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
        for side in [0u32, 1] {
            let corner = |bu: u32, bv: u32| (side << axis) | (bu << u) | (bv << v);
            // Around the face in the (u, v) plane; (u, v, axis) is right-handed, so this order is
            // counter-clockwise seen from +axis.
            let quad = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)];
            let [a, b, c, d] = if side == 1 { quad } else { [quad[0], quad[3], quad[2], quad[1]] };
            triangles.extend([[a, b, c], [a, c, d]]);
        }
    }
    TriMesh::new(vertices, triangles)
}

/// A rotary blade: a curved strip of constant axial width swept around the z axis.
///
/// In cylindrical coordinates the surface is `ρ = hub_radius + s · (radius − hub_radius)`,
/// `φ = bend_angle · s²`, `z = (w − ½) · width` for `s, w ∈ [0, 1]`: it leaves the hub radially along
/// +x and bends progressively around the axis until its tip is `bend_angle` ahead (counter-clockwise
/// about +z for a positive angle), like the backswept blade of a rotary tiller or mixer. With
/// `bend_angle = 0` it is a flat radial paddle. The blade has no thickness; contacts are two-sided.
/// Spin it with the wall's pose (a rotation about z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BladeSpec {
    /// Radius where the blade leaves the hub, metres, ≥ 0.
    pub hub_radius: f64,
    /// Tip radius, metres, > `hub_radius`.
    pub radius: f64,
    /// Width along the axis, metres, > 0.
    pub width: f64,
    /// Sweep of the tip around the axis relative to the root, radians, |bend_angle| < 2π.
    pub bend_angle: f64,
    /// Cells from root to tip, ≥ 1 (more for a strongly bent blade: the chord error of a cell is
    /// about (cell length)² · curvature / 8).
    pub radial_segments: usize,
    /// Cells across the width, ≥ 1.
    pub width_segments: usize,
}

/// The mesh of a [`BladeSpec`], normals pointing towards −φ (the side that leads when the blade
/// turns clockwise about +z, i.e. with the bend trailing).
pub fn blade(spec: &BladeSpec) -> Result<TriMesh, MeshError> {
    let &BladeSpec { hub_radius, radius, width, bend_angle, radial_segments, width_segments } = spec;
    if !(hub_radius.is_finite() && hub_radius >= 0.0) {
        return Err(MeshError::parameter("blade hub_radius", format!("{hub_radius} m must be finite and ≥ 0")));
    }
    if !(radius.is_finite() && radius > hub_radius) {
        return Err(MeshError::parameter("blade radius", format!("{radius} m must be finite and > hub_radius")));
    }
    positive("blade width", width)?;
    if !(bend_angle.is_finite() && bend_angle.abs() < TAU) {
        return Err(MeshError::parameter("blade bend_angle", format!("{bend_angle} rad must be finite, |·| < 2π")));
    }
    at_least("blade radial_segments", radial_segments, 1)?;
    at_least("blade width_segments", width_segments, 1)?;
    let vertices: Vec<Vec3> = (0..=width_segments)
        .flat_map(|j| {
            let z = (j as f64 / width_segments as f64 - 0.5) * width;
            (0..=radial_segments).map(move |i| {
                let s = i as f64 / radial_segments as f64;
                let rho = hub_radius + s * (radius - hub_radius);
                let phi = bend_angle * s * s;
                Vec3::new(rho * phi.cos(), rho * phi.sin(), z)
            })
        })
        .collect();
    let id = |i: usize, j: usize| (j * (radial_segments + 1) + i) as u32;
    let mut triangles = Vec::with_capacity(2 * radial_segments * width_segments);
    for j in 0..width_segments {
        for i in 0..radial_segments {
            // (outward along s) × (+z) points to −φ at the root.
            triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::new(vertices, triangles)
}

fn positive(name: &'static str, x: f64) -> Result<(), MeshError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(MeshError::parameter(name, format!("{x} m must be finite and > 0")))
    }
}

fn at_least(name: &'static str, n: usize, min: usize) -> Result<(), MeshError> {
    if n >= min { Ok(()) } else { Err(MeshError::parameter(name, format!("{n} must be at least {min}"))) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    #[test]
    fn plate_has_the_requested_cells_area_and_upward_normals() {
        let m = plate(2.0, 3.0, 7, 3).unwrap();
        assert_eq!(m.triangle_count(), 42);
        assert_eq!(m.vertex_count(), 32);
        assert_relative_eq!(m.area(), 6.0, epsilon = 1e-12);
        assert!((0..42).all(|t| m.normal(t) == Vec3::z()));
        assert!(m.is_consistently_oriented());
        assert_eq!(m.topology().boundary_edge_count(), 2 * (7 + 3));
    }

    #[test]
    fn fan_triangles_all_share_the_centre() {
        let m = fan(1.0, 9).unwrap();
        assert_eq!(m.topology().vertex_triangles(0).len(), 9);
        // Area of the inscribed 9-gon.
        assert_relative_eq!(m.area(), 4.5 * (TAU / 9.0).sin(), epsilon = 1e-12);
        assert!((0..9).all(|t| m.normal(t).z > 0.999_999));
    }

    #[test]
    fn cylinder_normals_point_the_requested_way() {
        for (facing, sign) in [(Facing::Outward, 1.0), (Facing::Inward, -1.0)] {
            let m = cylinder(0.5, 1.2, 32, 4, facing).unwrap();
            assert!(m.is_consistently_oriented());
            for t in 0..m.triangle_count() as u32 {
                let c = m.triangle(t).iter().sum::<Vec3>() / 3.0;
                let radial = Vec3::new(c.x, c.y, 0.0).normalize();
                assert!(m.normal(t).dot(&radial) * sign > 0.99, "triangle {t}");
            }
            // Lateral area of the 32-gon prism.
            assert_relative_eq!(m.area(), 32.0 * 2.0 * 0.5 * (PI / 32.0).sin() * 1.2, epsilon = 1e-12);
        }
    }

    #[test]
    fn cuboid_is_closed_outward_and_has_its_volume() {
        let m = cuboid(Vec3::new(0.1, 0.2, 0.3)).unwrap();
        assert!(m.is_closed() && m.is_consistently_oriented());
        assert_relative_eq!(m.volume().unwrap(), 0.2 * 0.4 * 0.6, epsilon = 1e-15);
        for t in 0..12 {
            let c = m.triangle(t).iter().sum::<Vec3>() / 3.0;
            assert!(m.normal(t).dot(&c) > 0.0);
        }
    }

    #[test]
    fn blade_spans_its_radii_and_bends_by_its_angle() {
        let spec = BladeSpec {
            hub_radius: 0.05,
            radius: 0.25,
            width: 0.04,
            bend_angle: PI / 3.0,
            radial_segments: 24,
            width_segments: 2,
        };
        let m = blade(&spec).unwrap();
        assert_eq!(m.triangle_count(), 96);
        assert!(m.is_consistently_oriented());
        let radii: Vec<f64> = m.vertices().iter().map(|v| v.xy().norm()).collect();
        assert_relative_eq!(radii.iter().copied().fold(f64::INFINITY, f64::min), 0.05, epsilon = 1e-15);
        assert_relative_eq!(radii.iter().copied().fold(0.0, f64::max), 0.25, epsilon = 1e-15);
        let tip = m.vertices()[24];
        assert_relative_eq!(tip.y.atan2(tip.x), PI / 3.0, epsilon = 1e-12);
        assert_relative_eq!(m.bounds().extent().z, 0.04, epsilon = 1e-15);
        // Root normal points to −φ, that is −y at φ = 0.
        assert!(m.normal(0).y < -0.99);
        let flat = blade(&BladeSpec { bend_angle: 0.0, ..spec }).unwrap();
        assert_relative_eq!(flat.area(), 0.2 * 0.04, epsilon = 1e-15);
    }

    #[test]
    fn bad_parameters_are_refused_by_name() {
        assert!(matches!(plate(0.0, 1.0, 1, 1), Err(MeshError::Parameter { name: "plate size_x", .. })));
        assert!(matches!(plate(1.0, 1.0, 1, 0), Err(MeshError::Parameter { name: "plate ny", .. })));
        assert!(matches!(fan(1.0, 2), Err(MeshError::Parameter { name: "fan segments", .. })));
        assert!(matches!(cylinder(1.0, f64::NAN, 8, 1, Facing::Inward), Err(MeshError::Parameter { .. })));
        assert!(matches!(cuboid(Vec3::new(1.0, -1.0, 1.0)), Err(MeshError::Parameter { .. })));
        let spec = BladeSpec {
            hub_radius: 0.3,
            radius: 0.2,
            width: 0.1,
            bend_angle: 0.0,
            radial_segments: 1,
            width_segments: 1,
        };
        assert!(matches!(blade(&spec), Err(MeshError::Parameter { name: "blade radius", .. })));
    }
}
