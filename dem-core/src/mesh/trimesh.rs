//! A triangle mesh wall in its body frame: vertices, triangles, normals, topology and a search grid.

use crate::math::Vec3;

use super::aabb::Aabb;
use super::error::MeshError;
use super::grid::TriangleGrid;
use super::pose::Pose;
use super::topology::Topology;
use super::triangle::is_degenerate;
use super::weld::{DEFAULT_RELATIVE_WELD_TOLERANCE, relative_tolerance, weld};

/// The feature tolerance as a fraction of the mesh's size (the larger of its bounding-box diagonal
/// and its largest coordinate). Closest points computed in double precision are exact to about
/// 1e-16 of the coordinates, so 1e-9 is seven orders above rounding, which lets the contact rule
/// recognise "this point is on that shared edge" reliably, and seven orders below the smallest
/// triangle a DEM wall has (a 1 m mesh resolves features of 1 nm).
pub const FEATURE_RELATIVE_TOLERANCE: f64 = 1e-9;

/// A triangle mesh in its body frame. Triangles are wound counter-clockwise seen from the side their
/// normal points to (right-hand rule), but contacts are two-sided: a sphere is pushed away from
/// whichever side it is on.
///
/// The fields are private because the normals, topology and grid are derived from the vertices and
/// triangles and must stay consistent with them; build a new mesh to change the geometry, and move a
/// mesh with a [`Pose`] rather than by rewriting its vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    /// Vertex positions in the body frame, metres.
    vertices: Vec<Vec3>,
    /// Three vertex indices per triangle.
    triangles: Vec<[u32; 3]>,
    /// Unit face normal per triangle (right-hand rule); zero for a degenerate triangle.
    normals: Vec<Vec3>,
    /// `inward[t][i]`: unit vector in the plane of `t`, perpendicular to its edge `i`, pointing into
    /// the triangle (zero for a degenerate triangle). Used by the normal-cone test of edge contacts.
    inward: Vec<[Vec3; 3]>,
    topology: Topology,
    bounds: Aabb,
    /// Length below which two points count as the same feature, metres.
    tolerance: f64,
    grid: TriangleGrid,
}

impl TriMesh {
    /// A mesh of the given vertices and triangles, used as they are (no welding): vertices must be
    /// finite, indices in range, and no triangle may use a vertex twice.
    pub fn new(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        validate(&vertices, &triangles)?;
        for (t, tri) in triangles.iter().enumerate() {
            if let Some(i) = (0..3).find(|&i| tri[i] == tri[(i + 1) % 3]) {
                return Err(MeshError::RepeatedVertex { triangle: t, index: tri[i] });
            }
        }
        Ok(Self::build(vertices, triangles))
    }

    /// A mesh with vertices closer than [`DEFAULT_RELATIVE_WELD_TOLERANCE`] of its bounding-box
    /// diagonal merged; collapsed and repeated triangles are removed.
    pub fn welded(vertices: &[Vec3], triangles: &[[u32; 3]]) -> Result<Self, MeshError> {
        validate(vertices, triangles)?;
        let tolerance = relative_tolerance(vertices, DEFAULT_RELATIVE_WELD_TOLERANCE);
        Self::welded_with_tolerance(vertices, triangles, tolerance)
    }

    /// A mesh with vertices closer than `tolerance` (metres, finite, ≥ 0) merged.
    pub fn welded_with_tolerance(vertices: &[Vec3], triangles: &[[u32; 3]], tolerance: f64) -> Result<Self, MeshError> {
        if !(tolerance.is_finite() && tolerance >= 0.0) {
            return Err(MeshError::parameter("weld tolerance", format!("{tolerance} m must be finite and ≥ 0")));
        }
        validate(vertices, triangles)?;
        let w = weld(vertices, triangles, tolerance);
        if w.triangles.is_empty() {
            return Err(MeshError::Empty);
        }
        Ok(Self::build(w.vertices, w.triangles))
    }

    /// A welded mesh from a triangle soup (three corners per triangle, as STL stores them).
    pub fn from_soup(soup: &[[Vec3; 3]]) -> Result<Self, MeshError> {
        let vertices: Vec<Vec3> = soup.iter().flatten().copied().collect();
        if vertices.len() > u32::MAX as usize {
            return Err(MeshError::TooManyVertices { count: vertices.len() });
        }
        let triangles: Vec<[u32; 3]> = (0..soup.len() as u32).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect();
        Self::welded(&vertices, &triangles)
    }

    /// Derives normals, topology, bounds, tolerance and grid from valid input.
    fn build(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Self {
        let mut normals = Vec::with_capacity(triangles.len());
        let mut inward = Vec::with_capacity(triangles.len());
        for tri in &triangles {
            let [a, b, c] = tri.map(|v| vertices[v as usize]);
            if is_degenerate(&a, &b, &c) {
                normals.push(Vec3::zeros());
                inward.push([Vec3::zeros(); 3]);
                continue;
            }
            let n = (b - a).cross(&(c - a)).normalize();
            let corners = [a, b, c];
            normals.push(n);
            // For a counter-clockwise triangle, n × (edge direction) points into the triangle.
            inward.push(std::array::from_fn(|i| n.cross(&(corners[(i + 1) % 3] - corners[i])).normalize()));
        }
        let topology = Topology::new(vertices.len(), &triangles);
        let bounds = Aabb::from_points(&vertices).expect("a valid mesh has vertices");
        let largest = vertices.iter().map(|v| v.amax()).fold(0.0, f64::max);
        let tolerance = (FEATURE_RELATIVE_TOLERANCE * bounds.diagonal().max(largest)).max(f64::MIN_POSITIVE);
        let grid = TriangleGrid::new(&vertices, &triangles, tolerance);
        TriMesh { vertices, triangles, normals, inward, topology, bounds, tolerance, grid }
    }

    /// Vertex positions in the body frame, metres.
    pub fn vertices(&self) -> &[Vec3] {
        &self.vertices
    }

    /// Three vertex indices per triangle.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    /// The number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The three corners of triangle `t`.
    pub fn triangle(&self, t: u32) -> [Vec3; 3] {
        self.triangles[t as usize].map(|v| self.vertices[v as usize])
    }

    /// The unit normal of triangle `t` (right-hand rule), or zero when it is degenerate.
    pub fn normal(&self, t: u32) -> Vec3 {
        self.normals[t as usize]
    }

    /// Whether triangle `t` has (numerically) zero area.
    pub fn is_degenerate(&self, t: u32) -> bool {
        self.normals[t as usize] == Vec3::zeros()
    }

    /// Unit vector in the plane of triangle `t`, perpendicular to its edge `i`, pointing inside.
    pub(crate) fn edge_inward(&self, t: u32, i: usize) -> Vec3 {
        self.inward[t as usize][i]
    }

    /// Edges and vertex neighbourhoods.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// The bounding box in the body frame.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The length (metres) below which two points count as the same feature in the contact rule:
    /// [`FEATURE_RELATIVE_TOLERANCE`] of the mesh size.
    pub fn feature_tolerance(&self) -> f64 {
        self.tolerance
    }

    /// The search grid over the triangles.
    pub fn grid(&self) -> &TriangleGrid {
        &self.grid
    }

    /// Total surface area, m².
    pub fn area(&self) -> f64 {
        (0..self.triangles.len() as u32)
            .map(|t| {
                let [a, b, c] = self.triangle(t);
                0.5 * (b - a).cross(&(c - a)).norm()
            })
            .sum()
    }

    /// Whether every edge is shared by exactly two triangles.
    pub fn is_closed(&self) -> bool {
        self.topology.is_closed()
    }

    /// Whether neighbouring triangles agree on orientation (see [`Topology::is_consistently_oriented`]).
    pub fn is_consistently_oriented(&self) -> bool {
        self.topology.is_consistently_oriented()
    }

    /// The enclosed volume (m³) of a closed, consistently oriented mesh, by the divergence theorem:
    /// positive when the normals point outward, negative when inward. `None` for an open or
    /// inconsistently oriented mesh, whose "volume" would mean nothing.
    pub fn volume(&self) -> Option<f64> {
        if !(self.is_closed() && self.is_consistently_oriented()) {
            return None;
        }
        // Tetrahedra from the box centre rather than the origin keep the terms small for a mesh far
        // from its origin, and so keep their rounding small.
        let o = self.bounds.centre();
        let six_v: f64 = (0..self.triangles.len() as u32)
            .map(|t| {
                let [a, b, c] = self.triangle(t).map(|p| p - o);
                a.dot(&b.cross(&c))
            })
            .sum();
        Some(six_v / 6.0)
    }

    /// A copy with every vertex placed by `pose` (`x → rotation · x + translation`). For a moving wall
    /// prefer passing the pose to the contact query, which moves one point instead of the mesh.
    pub fn transformed(&self, pose: &Pose) -> TriMesh {
        let vertices = self.vertices.iter().map(|v| pose.point_to_world(v)).collect();
        Self::build(vertices, self.triangles.clone())
    }

    /// A copy with every triangle's winding reversed, so every normal points the other way.
    pub fn flipped(&self) -> TriMesh {
        Self::build(self.vertices.clone(), self.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect())
    }
}

fn validate(vertices: &[Vec3], triangles: &[[u32; 3]]) -> Result<(), MeshError> {
    if triangles.is_empty() {
        return Err(MeshError::Empty);
    }
    if vertices.len() > u32::MAX as usize {
        return Err(MeshError::TooManyVertices { count: vertices.len() });
    }
    if let Some(vertex) = vertices.iter().position(|v| !v.iter().all(|x| x.is_finite())) {
        return Err(MeshError::NonFiniteVertex { vertex });
    }
    for (t, tri) in triangles.iter().enumerate() {
        if let Some(&index) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
            return Err(MeshError::VertexIndex { triangle: t, index, count: vertices.len() });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Quat;
    use crate::mesh::generate::{Facing, cuboid, cylinder, plate};
    use approx::assert_relative_eq;

    fn cube_soup() -> Vec<[Vec3; 3]> {
        let m = cuboid(Vec3::new(0.5, 0.5, 0.5)).unwrap();
        (0..m.triangle_count() as u32).map(|t| m.triangle(t)).collect()
    }

    #[test]
    fn welding_reduces_a_cube_soup_from_36_to_8_vertices() {
        let soup = cube_soup();
        assert_eq!(soup.len() * 3, 36);
        let mesh = TriMesh::from_soup(&soup).unwrap();
        assert_eq!(mesh.vertex_count(), 8);
        assert_eq!(mesh.triangle_count(), 12);
        assert_eq!(mesh.topology().edge_count(), 18);
        assert!(mesh.is_closed());
        assert!(mesh.is_consistently_oriented());
    }

    #[test]
    fn welding_merges_corners_perturbed_below_the_tolerance() {
        // Single-precision rounding of each copy, as in a binary STL.
        let soup: Vec<[Vec3; 3]> =
            cube_soup().iter().enumerate().map(|(k, t)| t.map(|p| p * (1.0 + 3e-8 * (k % 5) as f64 - 6e-8))).collect();
        assert_eq!(TriMesh::from_soup(&soup).unwrap().vertex_count(), 8);
    }

    #[test]
    fn cube_area_and_volume_match_their_analytic_values() {
        let mesh = cuboid(Vec3::new(0.5, 1.0, 1.5)).unwrap();
        // 2(ab + bc + ca) for a 1 × 2 × 3 box, and its volume; a dozen rounded terms of O(1).
        assert_relative_eq!(mesh.area(), 22.0, epsilon = 1e-12);
        assert_relative_eq!(mesh.volume().unwrap(), 6.0, epsilon = 1e-12);
        assert_relative_eq!(mesh.flipped().volume().unwrap(), -6.0, epsilon = 1e-12);
    }

    #[test]
    fn open_meshes_have_no_volume() {
        assert!(plate(1.0, 1.0, 2, 2).unwrap().volume().is_none());
        let cyl = cylinder(1.0, 2.0, 64, 1, Facing::Outward).unwrap();
        assert!(cyl.volume().is_none());
        assert_eq!(cyl.topology().boundary_edge_count(), 128);
    }

    #[test]
    fn inconsistent_winding_is_detected() {
        let v = vec![Vec3::zeros(), Vec3::x(), Vec3::new(1.0, 1.0, 0.0), Vec3::y()];
        assert!(TriMesh::new(v.clone(), vec![[0, 1, 2], [0, 2, 3]]).unwrap().is_consistently_oriented());
        let bad = TriMesh::new(v, vec![[0, 1, 2], [0, 3, 2]]).unwrap();
        assert!(!bad.is_consistently_oriented());
    }

    #[test]
    fn transformed_mesh_keeps_topology_and_moves_bounds() {
        let mesh = cuboid(Vec3::new(0.5, 0.5, 0.5)).unwrap();
        let pose =
            Pose::new(Quat::from_axis_angle(&Vec3::z_axis(), std::f64::consts::FRAC_PI_2), Vec3::new(3.0, 0.0, 0.0));
        let moved = mesh.transformed(&pose);
        assert_eq!(moved.topology(), mesh.topology());
        // A quarter turn of a centred cube maps its box onto itself; rounding of sin/cos(π/2).
        assert_relative_eq!(moved.bounds().centre(), Vec3::new(3.0, 0.0, 0.0), epsilon = 1e-15);
        assert_relative_eq!(moved.volume().unwrap(), 1.0, epsilon = 1e-12);
        for t in 0..mesh.triangle_count() as u32 {
            assert_relative_eq!(moved.normal(t), pose.vector_to_world(&mesh.normal(t)), epsilon = 1e-15);
        }
    }

    #[test]
    fn invalid_meshes_are_refused_with_the_place() {
        let v = vec![Vec3::zeros(), Vec3::x(), Vec3::y()];
        assert_eq!(TriMesh::new(v.clone(), vec![]), Err(MeshError::Empty));
        assert_eq!(
            TriMesh::new(v.clone(), vec![[0, 1, 2], [0, 1, 7]]),
            Err(MeshError::VertexIndex { triangle: 1, index: 7, count: 3 })
        );
        assert_eq!(TriMesh::new(v.clone(), vec![[0, 1, 1]]), Err(MeshError::RepeatedVertex { triangle: 0, index: 1 }));
        let nan = vec![Vec3::zeros(), Vec3::new(f64::NAN, 0.0, 0.0), Vec3::y()];
        assert_eq!(TriMesh::new(nan, vec![[0, 1, 2]]), Err(MeshError::NonFiniteVertex { vertex: 1 }));
        // Welding that collapses every triangle leaves nothing.
        let tiny = vec![Vec3::zeros(), Vec3::repeat(1e-12), Vec3::repeat(2e-12)];
        assert_eq!(TriMesh::welded_with_tolerance(&tiny, &[[0, 1, 2]], 1e-9), Err(MeshError::Empty));
        assert!(matches!(TriMesh::welded_with_tolerance(&v, &[[0, 1, 2]], -1.0), Err(MeshError::Parameter { .. })));
    }

    #[test]
    fn degenerate_triangle_has_zero_normal_and_no_nan() {
        let v = vec![Vec3::zeros(), Vec3::x(), Vec3::new(2.0, 0.0, 0.0), Vec3::y()];
        let mesh = TriMesh::new(v, vec![[0, 1, 2], [0, 1, 3]]).unwrap();
        assert!(mesh.is_degenerate(0));
        assert!(!mesh.is_degenerate(1));
        assert!(mesh.normal(0).iter().all(|x| x.is_finite()));
        assert_relative_eq!(mesh.area(), 0.5);
    }
}
