//! Sphere–mesh contacts that behave as on the analytic surface.
//!
//! A sphere overlapping a triangulated wall is within reach of several triangles, and each one's
//! closest point lies on its face, one of its edges or one of its vertices. Summing one contact per
//! triangle double-counts: a sphere rolling over a flat plate split into triangles would feel two
//! forces over every shared edge and six over a shared vertex. The contacts are therefore filtered
//! by feature, in the manner of Kremmer & Favier (2001, *Int. J. Numer. Meth. Engng* 51:1407) and
//! Hu et al. (2013, *Int. J. Numer. Meth. Engng* 94:787), whose rule is "keep face contacts; keep an
//! edge or vertex contact only if no triangle sharing that edge or vertex already gave a face
//! contact, and only once per edge or vertex". Here that rule is made exact on flat and curved
//! meshes by a normal-cone test and robust to rounding by a length tolerance `ε`
//! ([`TriMesh::feature_tolerance`], 1e-9 of the mesh size):
//!
//! 1. **Closest points.** For every candidate triangle (from the grid) the closest point `q` to the
//!    centre `c` is found (Ericson §5.1.5, [`closest_point_on_triangle`]); triangles with
//!    `|c − q| ≥ r` do not touch. Degenerate triangles are skipped: their edges belong to their
//!    neighbours too.
//! 2. **Face contacts are kept**, each with the face normal turned toward the sphere, except that a
//!    face contact at the same point (within `ε`) and with the same normal (within 1e-9 in cosine)
//!    as an earlier one is the same contact: two coplanar triangles both see the centre above
//!    their shared edge when rounding puts it inside both.
//! 3. **Edge and vertex contacts are snapped and must be real.** An edge closest point within `ε` of
//!    one of the edge's vertices is that vertex; each is identified by its welded edge or vertex id.
//!    It is kept only if `c − q` lies in the feature's normal cone, i.e. if `q` is a local
//!    minimum of the distance over the whole surface: for an edge, `(c − q) · t ≤ ε` for the inward
//!    in-plane direction `t` of every triangle sharing it; for a vertex, `(c − q) · u ≤ ε` for the
//!    direction `u` of every edge leaving it. On a flat plate this rejects the edges and vertices of
//!    triangles the sphere is merely near (whose closest points give tilted normals and smaller
//!    overlaps); on a convex edge or corner it accepts the true edge or vertex contact.
//! 4. **Deduplication.** One contact per welded edge or vertex (the closest point deepest inside
//!    the normal cone is the true local minimum and represents it; ties go to the lowest triangle
//!    id). An edge contact is dropped
//!    when a triangle sharing the edge gave a face contact; a vertex contact is dropped when a
//!    triangle around the vertex gave a face contact or an edge at the vertex gave an edge contact.
//!    Beyond `ε`, rule 3 already excludes these combinations (a point cannot be both over a face and
//!    in the normal cone of its edge); within `ε` they are the same contact seen twice. Finally an
//!    edge or vertex contact whose point lies within `2ε` of an already kept contact is that contact
//!    again: within `ε` of a vertex every triangle around it is thinner than `ε`, so the centre can
//!    be over one triangle and within `ε` of the edge of another that shares only the vertex. (The
//!    cone test bounds such a point's distance to the face contact by `ε`; the factor 2 keeps the
//!    two tests from disagreeing by rounding.)
//!
//! Consequences: a sphere on a flat triangulated plane gets exactly one contact, equal to the plane
//! contact, wherever it is (over a face, an edge, a vertex shared by any number of triangles); a
//! sphere against a convex edge or corner gets one edge or vertex contact whose normal points from
//! the edge or vertex to the centre; a sphere in a concave corner gets one face contact per face it
//! touches (three in the inner corner of a box), never an extra one from the crease. A centre exactly
//! on the surface (distance 0) gets the face normal, or the normalised sum of the face normals
//! around the edge or vertex. On a flat interior edge or vertex the plane's normal is reported
//! (there `c − q` differs from it only by rounding).
//!
//! Walls are two-sided, as thin sheets: a sphere is pushed away from whichever side it is on. A
//! consequence for closed solids is that a sphere pushed most of its radius into a sharp convex
//! corner also touches the far faces from behind; at DEM overlaps (a few per cent of the radius)
//! this cannot happen at right-angled or blunter edges.

use crate::math::{Vec3, unit};

use super::aabb::Aabb;
use super::pose::Pose;
use super::triangle::{Feature, closest_point_on_triangle};
use super::trimesh::TriMesh;

/// Two face contacts at one point whose normals agree to this (1 − cos θ, θ ≈ 4.5e-5 rad) are one
/// contact. Coplanar triangles agree to rounding (≈1e-16); the flattest real crease a DEM wall has
/// (a 256-sided cylinder, 1 − cos(2π/256) ≈ 3e-4) is far above it.
const SAME_NORMAL_TOLERANCE: f64 = 1e-9;

/// A welded feature of a mesh: the identity used to deduplicate contacts, and a stable key for
/// contact history as a sphere moves from triangle to triangle over a shared edge or vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MeshFeature {
    /// The interior of a triangle.
    Face(u32),
    /// An edge, by [`super::Topology`] edge id.
    Edge(u32),
    /// A vertex, by vertex index.
    Vertex(u32),
}

/// One contact between a sphere and a mesh wall, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeshContact {
    /// The triangle that gave the contact.
    pub triangle: u32,
    /// Where on that triangle the contact point lies (after snapping within the feature tolerance).
    pub feature: Feature,
    /// The welded feature (face, edge or vertex id) the contact belongs to.
    pub element: MeshFeature,
    /// The point of the wall closest to the sphere centre, in world coordinates, metres.
    pub point: Vec3,
    /// Unit contact normal from the wall toward the sphere centre, in world coordinates.
    pub normal: Vec3,
    /// Overlap `r − |c − point|`, metres, > 0.
    pub overlap: f64,
}

/// Buffers reused between contact queries, so the hot loop does not allocate.
#[derive(Debug, Clone, Default)]
pub struct ContactScratch {
    candidates: Vec<u32>,
    faces: Vec<Touch>,
    others: Vec<Touch>,
    edges: Vec<u32>,
}

/// One triangle's closest point within reach, in the body frame.
#[derive(Debug, Clone, Copy)]
struct Touch {
    triangle: u32,
    /// The region of the closest point after snapping to vertices within the tolerance.
    feature: Feature,
    element: MeshFeature,
    point: Vec3,
    /// Unit normal toward the centre.
    normal: Vec3,
    distance: f64,
    /// How far `c − q` leaves the feature's normal cone (metres; ≤ 0 inside it, −∞ for a face).
    violation: f64,
}

/// The contacts of a sphere (world `centre`, `radius` in metres) with `mesh` placed at `pose`,
/// filtered so that each physical contact appears once (see the module documentation). Contacts come
/// in a fixed order: faces by triangle id, then edges and vertices by id.
pub fn sphere_contacts(mesh: &TriMesh, pose: &Pose, centre: &Vec3, radius: f64) -> Vec<MeshContact> {
    let mut out = Vec::new();
    sphere_contacts_into(mesh, pose, centre, radius, &mut ContactScratch::default(), &mut out);
    out
}

/// [`sphere_contacts`] into `out` (cleared first), reusing `scratch`. A radius that is not finite and
/// positive, or a centre that is not finite, touches nothing.
pub fn sphere_contacts_into(
    mesh: &TriMesh,
    pose: &Pose,
    centre: &Vec3,
    radius: f64,
    scratch: &mut ContactScratch,
    out: &mut Vec<MeshContact>,
) {
    out.clear();
    if !(radius.is_finite() && radius > 0.0 && centre.iter().all(|x| x.is_finite())) {
        return;
    }
    // The mesh stays in its body frame; only the centre moves into it.
    let c = pose.point_to_body(centre);
    let eps = mesh.feature_tolerance();
    let ContactScratch { candidates, faces, others, edges } = scratch;
    mesh.grid().candidates_into(&Aabb::around_sphere(&c, radius), candidates);
    faces.clear();
    others.clear();

    // Rules 1–3: closest points, snapped and cone-tested.
    for &t in candidates.iter() {
        if mesh.is_degenerate(t) {
            continue;
        }
        let corners = mesh.triangle(t);
        let cp = closest_point_on_triangle(&c, &corners[0], &corners[1], &corners[2]);
        let d = c - cp.point;
        let distance = d.norm();
        if distance >= radius {
            continue;
        }
        if cp.feature == Feature::Face {
            let n = mesh.normal(t);
            let normal = if n.dot(&d) >= 0.0 { n } else { -n };
            faces.push(Touch {
                triangle: t,
                feature: Feature::Face,
                element: MeshFeature::Face(t),
                point: cp.point,
                normal,
                distance,
                violation: f64::NEG_INFINITY,
            });
            continue;
        }
        let feature = snap(&cp.point, cp.feature, &corners, eps);
        let element = element_of(mesh, t, feature);
        let violation = cone_violation(mesh, element, &d);
        if violation > eps {
            continue;
        }
        // On a flat edge or vertex the normal cone is one direction, the plane's normal; `c − q`
        // only differs from it by rounding (or by less than `ε` of in-plane offset), so the plane's
        // normal is used, as the analytic plane would give.
        let normal = match flat_normal(mesh, element) {
            Some(n) => {
                if n.dot(&d) >= 0.0 {
                    n
                } else {
                    -n
                }
            }
            None if distance > eps => d / distance,
            None => surface_normal(mesh, t, element),
        };
        others.push(Touch { triangle: t, feature, element, point: cp.point, normal, distance, violation });
    }

    // Rule 2: one face contact per point and normal. Triangles come in increasing order, so the
    // lowest-numbered triangle represents a repeated face contact.
    let mut kept_faces = 0;
    for k in 0..faces.len() {
        let f = faces[k];
        let repeated = faces[..kept_faces]
            .iter()
            .any(|g| (g.point - f.point).norm() <= eps && g.normal.dot(&f.normal) >= 1.0 - SAME_NORMAL_TOLERANCE);
        if !repeated {
            faces[kept_faces] = f;
            kept_faces += 1;
        }
    }
    // Every face-touching triangle (kept or repeated) suppresses its edges and vertices below.
    let mut face_triangles: Vec<u32> = faces.iter().map(|f| f.triangle).collect();
    face_triangles.sort_unstable();
    faces.truncate(kept_faces);

    // Rule 4: one contact per welded edge or vertex, the best-founded first: the closest point
    // deepest inside the normal cone is the true local minimum, the others are rounding's copies.
    others.sort_unstable_by(|a, b| {
        a.element.cmp(&b.element).then(a.violation.total_cmp(&b.violation)).then(a.triangle.cmp(&b.triangle))
    });
    others.dedup_by_key(|o| o.element);
    edges.clear();
    edges.extend(others.iter().filter_map(|o| match o.element {
        MeshFeature::Edge(e) => Some(e),
        _ => None,
    }));
    let topo = mesh.topology();
    let touches_face = |tris: &[u32]| tris.iter().any(|t| face_triangles.binary_search(t).is_ok());
    others.retain(|o| match o.element {
        MeshFeature::Face(_) => true,
        MeshFeature::Edge(e) => !touches_face(topo.edge_triangles(e)),
        MeshFeature::Vertex(v) => {
            !touches_face(topo.vertex_triangles(v)) && !edges.iter().any(|&e| topo.edge(e).contains(&v))
        }
    });

    // The last part of rule 4: no edge or vertex contact at the place of one already kept, visiting
    // the best-founded first so that of two coinciding contacts the true local minimum stays.
    others.sort_unstable_by(|a, b| a.violation.total_cmp(&b.violation).then(a.element.cmp(&b.element)));
    let mut kept_others = 0;
    for k in 0..others.len() {
        let o = others[k];
        let near = |p: &Vec3| (p - o.point).norm() <= 2.0 * eps;
        if !(faces.iter().any(|f| near(&f.point)) || others[..kept_others].iter().any(|g| near(&g.point))) {
            others[kept_others] = o;
            kept_others += 1;
        }
    }
    others.truncate(kept_others);
    others.sort_unstable_by_key(|o| o.element);

    out.extend(faces.iter().chain(others.iter()).map(|o| MeshContact {
        triangle: o.triangle,
        feature: o.feature,
        element: o.element,
        point: pose.point_to_world(&o.point),
        normal: pose.vector_to_world(&o.normal),
        overlap: radius - o.distance,
    }));
}

/// The feature of an edge or vertex closest point after snapping: a vertex within `eps` of it, else
/// the feature it was found on. (Face closest points are not snapped: rule 2 keeps them as faces.)
fn snap(q: &Vec3, raw: Feature, corners: &[Vec3; 3], eps: f64) -> Feature {
    (0..3u8)
        .map(|i| ((q - corners[i as usize]).norm(), i))
        .filter(|&(d, _)| d <= eps)
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map_or(raw, |(_, i)| Feature::Vertex(i))
}

/// The welded identity of a feature of triangle `t`.
fn element_of(mesh: &TriMesh, t: u32, feature: Feature) -> MeshFeature {
    match feature {
        Feature::Face => MeshFeature::Face(t),
        Feature::Edge(i) => MeshFeature::Edge(mesh.topology().triangle_edges(t)[i as usize]),
        Feature::Vertex(i) => MeshFeature::Vertex(mesh.triangles()[t as usize][i as usize]),
    }
}

/// How far `d = c − q` leaves the normal cone of the edge or vertex: the largest component of `d`
/// along a direction into the surrounding surface (for an edge, the inward in-plane direction of
/// each triangle sharing it; for a vertex, each edge leaving it). Zero or negative means no
/// direction along the surface brings it closer to the centre, i.e. `q` is a local minimum of the
/// distance. Degenerate triangles add nothing.
fn cone_violation(mesh: &TriMesh, element: MeshFeature, d: &Vec3) -> f64 {
    let topo = mesh.topology();
    match element {
        MeshFeature::Face(_) => f64::NEG_INFINITY,
        MeshFeature::Edge(e) => topo
            .edge_triangles(e)
            .iter()
            .filter(|&&t| !mesh.is_degenerate(t))
            .map(|&t| {
                let i = topo.triangle_edges(t).iter().position(|&x| x == e).expect("the edge is on its triangle");
                d.dot(&mesh.edge_inward(t, i))
            })
            .fold(f64::NEG_INFINITY, f64::max),
        MeshFeature::Vertex(v) => {
            let p = mesh.vertices()[v as usize];
            topo.vertex_triangles(v)
                .iter()
                .filter(|&&t| !mesh.is_degenerate(t))
                .flat_map(|&t| mesh.triangles()[t as usize])
                .filter(|&w| w != v)
                .filter_map(|w| unit(&(mesh.vertices()[w as usize] - p)))
                .map(|u| d.dot(&u))
                .fold(f64::NEG_INFINITY, f64::max)
        }
    }
}

/// The plane normal of an interior edge or vertex whose triangles are coplanar (normals parallel
/// within [`SAME_NORMAL_TOLERANCE`], either orientation), else `None`. Only there is the normal
/// cone a single direction: on the boundary of an open mesh it opens into a wedge, and a sphere
/// beyond the rim of a plate is rightly pushed at a slant.
fn flat_normal(mesh: &TriMesh, element: MeshFeature) -> Option<Vec3> {
    let topo = mesh.topology();
    let interior = |e: u32| topo.edge_triangles(e).len() >= 2;
    let around = match element {
        MeshFeature::Face(t) => return Some(mesh.normal(t)),
        MeshFeature::Edge(e) => {
            if !interior(e) {
                return None;
            }
            topo.edge_triangles(e)
        }
        MeshFeature::Vertex(v) => {
            let tris = topo.vertex_triangles(v);
            // The two edges of each triangle that meet at v: local edge j leaves vertex j, local
            // edge j + 2 arrives at it.
            let all_interior = tris.iter().all(|&t| {
                let j = mesh.triangles()[t as usize].iter().position(|&w| w == v).expect("v is on its triangle");
                let edges = topo.triangle_edges(t);
                interior(edges[j]) && interior(edges[(j + 2) % 3])
            });
            if !all_interior {
                return None;
            }
            tris
        }
    };
    let mut normals = around.iter().filter(|&&t| !mesh.is_degenerate(t)).map(|&t| mesh.normal(t));
    let first = normals.next()?;
    normals.all(|n| n.dot(&first).abs() >= 1.0 - SAME_NORMAL_TOLERANCE).then_some(first)
}

/// The normal for a centre on (within `eps` of) an edge or vertex, where `c − q` has no direction:
/// the normalised sum of the face normals around it, or triangle `t`'s own normal when they cancel.
fn surface_normal(mesh: &TriMesh, t: u32, element: MeshFeature) -> Vec3 {
    let around = match element {
        MeshFeature::Face(_) => &[][..],
        MeshFeature::Edge(e) => mesh.topology().edge_triangles(e),
        MeshFeature::Vertex(v) => mesh.topology().vertex_triangles(v),
    };
    unit(&around.iter().map(|&s| mesh.normal(s)).sum::<Vec3>()).unwrap_or_else(|| mesh.normal(t))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Quat;
    use crate::mesh::generate::{Facing, cuboid, cylinder, fan, plate};
    use crate::mesh::triangle::segment_parameter;
    use approx::assert_relative_eq;
    use proptest::prelude::*;
    use std::f64::consts::PI;

    /// Contacts on a flat plane are computed from O(1) coordinates; 1e-12 leaves three orders above
    /// double rounding and is the acceptance tolerance of the analytic-plane comparison.
    const PLANE_TOL: f64 = 1e-12;

    /// The analytic contact of a sphere with the plane z = 0: exactly one contact, point below the
    /// centre, normal ±z, overlap r − |z|.
    fn assert_plane_contact(contacts: &[MeshContact], c: &Vec3, r: f64, context: &str) {
        assert_eq!(contacts.len(), 1, "{context}: {contacts:#?}");
        let k = &contacts[0];
        let n = Vec3::new(0.0, 0.0, c.z.signum());
        assert_relative_eq!(k.normal, n, epsilon = PLANE_TOL);
        assert_relative_eq!(k.overlap, r - c.z.abs(), epsilon = PLANE_TOL);
        assert_relative_eq!(k.point, Vec3::new(c.x, c.y, 0.0), epsilon = PLANE_TOL);
    }

    fn test_plates() -> Vec<(&'static str, TriMesh)> {
        vec![
            ("2×2 plate", plate(1.0, 1.0, 2, 2).unwrap()),
            ("7×3 plate", plate(1.4, 0.6, 7, 3).unwrap()),
            ("fan of 7", fan(0.5, 7).unwrap()),
            ("fan of 24", fan(0.5, 24).unwrap()),
            ("fan of 200", fan(0.5, 200).unwrap()),
        ]
    }

    /// Points of the plate interior to test over: every triangle's centroid, every shared edge's
    /// midpoint, every vertex not on the boundary.
    fn probe_points(mesh: &TriMesh) -> Vec<(String, Vec3)> {
        let topo = mesh.topology();
        let mut points = Vec::new();
        for t in 0..mesh.triangle_count() as u32 {
            points.push((format!("above face {t}"), mesh.triangle(t).iter().sum::<Vec3>() / 3.0));
        }
        for e in 0..topo.edge_count() as u32 {
            if topo.edge_triangles(e).len() == 2 {
                let [a, b] = topo.edge(e).map(|v| mesh.vertices()[v as usize]);
                points.push((format!("above edge {e}"), (a + b) * 0.5));
            }
        }
        let boundary: Vec<u32> = (0..topo.edge_count() as u32)
            .filter(|&e| topo.edge_triangles(e).len() == 1)
            .flat_map(|e| topo.edge(e))
            .collect();
        for v in 0..mesh.vertex_count() as u32 {
            if !boundary.contains(&v) {
                points.push((format!("above vertex {v}"), mesh.vertices()[v as usize]));
            }
        }
        points
    }

    #[test]
    fn sphere_above_a_face_edge_or_shared_vertex_of_a_triangulated_plate_gets_the_one_plane_contact() {
        for (name, mesh) in test_plates() {
            for (place, p) in probe_points(&mesh) {
                // Small spheres touch one or two triangles; the large one reaches most of the plate.
                for (r, h) in [(0.01, 0.009), (0.05, 0.02), (0.3, 0.25), (0.3, -0.1)] {
                    let c = Vec3::new(p.x, p.y, h);
                    let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, r);
                    assert_plane_contact(&contacts, &c, r, &format!("{name}, {place}, r = {r}, h = {h}"));
                }
            }
        }
    }

    #[test]
    fn sphere_rolling_across_a_triangulated_plate_sees_the_analytic_plane() {
        let mesh = plate(1.4, 0.6, 7, 3).unwrap();
        let v = |i: usize, j: usize| mesh.vertices()[j * 8 + i];
        let (r, h) = (0.08, 0.07);
        // Paths: along a row of vertices (exactly over edges, through every vertex of the row), along
        // a cell diagonal (over the diagonal edges), and a skew line crossing edges and vertices.
        let paths = [(v(0, 1), v(7, 1)), (v(1, 0), v(4, 3)), (v(0, 0) + Vec3::new(0.03, 0.01, 0.0), v(7, 3))];
        for (from, to) in paths {
            let steps = 1400;
            for k in 0..=steps {
                let p = from + (to - from) * (k as f64 / steps as f64);
                // Keep off the outer rim, where the plate really ends.
                if p.x.abs() > 0.7 - r || p.y.abs() > 0.3 - r {
                    continue;
                }
                let c = Vec3::new(p.x, p.y, h);
                let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, r);
                assert_plane_contact(&contacts, &c, r, &format!("step {k} at {p:?}"));
            }
        }
    }

    #[test]
    fn sphere_hitting_a_box_corner_head_on_gets_one_contact_along_vertex_to_centre() {
        let half = Vec3::new(0.5, 0.3, 0.2);
        let mesh = cuboid(half).unwrap();
        for signs in [Vec3::new(1.0, 1.0, 1.0), Vec3::new(-1.0, 1.0, -1.0), Vec3::new(1.0, -1.0, -1.0)] {
            let corner = half.component_mul(&signs);
            let dir = (signs + Vec3::new(0.1, -0.2, 0.3).component_mul(&signs)).normalize();
            let (r, gap) = (0.05, 0.03);
            let c = corner + dir * gap;
            let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, r);
            assert_eq!(contacts.len(), 1, "{contacts:#?}");
            let k = &contacts[0];
            assert!(matches!(k.element, MeshFeature::Vertex(_)));
            assert!(matches!(k.feature, Feature::Vertex(_)));
            assert!(k.normal.iter().all(|x| x.is_finite()));
            // Corner coordinates and the centre are O(1): a few ulps.
            assert_relative_eq!(k.normal, dir, epsilon = 1e-12);
            assert_relative_eq!(k.point, corner, epsilon = 1e-15);
            assert_relative_eq!(k.overlap, r - gap, epsilon = 1e-12);
        }
    }

    /// A regular tetrahedron with its tip (vertex 0) on +z, unit circumradius, normals outward.
    fn tetrahedron() -> TriMesh {
        let s = (8.0f64 / 9.0).sqrt();
        let vertices = vec![
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(s, 0.0, -1.0 / 3.0),
            Vec3::new(-s / 2.0, (2.0f64 / 3.0).sqrt(), -1.0 / 3.0),
            Vec3::new(-s / 2.0, -(2.0f64 / 3.0).sqrt(), -1.0 / 3.0),
        ];
        TriMesh::new(vertices, vec![[1, 3, 2], [0, 1, 2], [0, 2, 3], [0, 3, 1]]).unwrap()
    }

    /// The tip of a tetrahedron (a vertex with three faces around it) hit head-on along its axis.
    #[test]
    fn sphere_hitting_a_tetrahedron_tip_head_on_gets_one_finite_vertex_contact() {
        let mesh = tetrahedron();
        assert!(mesh.volume().unwrap() > 0.0);
        let c = Vec3::new(0.0, 0.0, 1.04);
        let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, 0.1);
        assert_eq!(contacts.len(), 1, "{contacts:#?}");
        assert_eq!(contacts[0].element, MeshFeature::Vertex(0));
        assert_relative_eq!(contacts[0].normal, Vec3::z(), epsilon = 1e-14);
        assert_relative_eq!(contacts[0].overlap, 0.06, epsilon = 1e-14);
    }

    #[test]
    fn sphere_in_the_inner_corner_of_a_box_gets_one_contact_per_face() {
        let half = Vec3::new(0.5, 0.4, 0.3);
        let mesh = cuboid(half).unwrap();
        let corner = -half;
        let r = 0.1;
        // A symmetric offset puts the centre exactly above each face's diagonal; the others do not.
        for offset in [Vec3::new(0.07, 0.07, 0.07), Vec3::new(0.05, 0.08, 0.09), Vec3::new(0.09, 0.02, 0.06)] {
            let c = corner + offset;
            let mut contacts = sphere_contacts(&mesh, &Pose::identity(), &c, r);
            assert_eq!(contacts.len(), 3, "{contacts:#?}");
            contacts.sort_by(|a, b| b.normal.x.total_cmp(&a.normal.x));
            contacts[1..].sort_by(|a, b| b.normal.y.total_cmp(&a.normal.y));
            for (k, axis) in contacts.iter().zip(0..3) {
                assert_eq!(k.feature, Feature::Face);
                let mut n = Vec3::zeros();
                n[axis] = 1.0;
                assert_relative_eq!(k.normal, n, epsilon = 1e-15);
                assert_relative_eq!(k.overlap, r - offset[axis], epsilon = 1e-15);
            }
        }
    }

    #[test]
    fn sphere_on_a_convex_box_edge_gets_one_edge_contact() {
        let half = Vec3::new(0.5, 0.4, 0.3);
        let mesh = cuboid(half).unwrap();
        // Beside the edge x = +0.5, z = +0.3 (along y), at several places along it, including over
        // the ends of the faces' diagonals.
        for y in [-0.3, -0.123, 0.0, 0.25] {
            let off = Vec3::new(0.03, 0.0, 0.04);
            let c = Vec3::new(half.x, y, half.z) + off;
            let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, 0.06);
            assert_eq!(contacts.len(), 1, "y = {y}: {contacts:#?}");
            let k = &contacts[0];
            assert!(matches!(k.element, MeshFeature::Edge(_)));
            assert_relative_eq!(k.normal, off.normalize(), epsilon = 1e-14);
            assert_relative_eq!(k.overlap, 0.06 - 0.05, epsilon = 1e-14);
            assert_relative_eq!(k.point, Vec3::new(half.x, y, half.z), epsilon = 1e-15);
        }
    }

    #[test]
    fn sphere_over_a_face_near_a_convex_edge_gets_only_the_face_contact() {
        let mesh = cuboid(Vec3::new(0.5, 0.4, 0.3)).unwrap();
        // Over the top face, 1 mm inside the edge: the side face is within reach but its edge point
        // is not a contact.
        let c = Vec3::new(0.499, 0.1, 0.35);
        let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, 0.06);
        assert_eq!(contacts.len(), 1, "{contacts:#?}");
        assert_eq!(contacts[0].feature, Feature::Face);
        assert_relative_eq!(contacts[0].normal, Vec3::z());
        assert_relative_eq!(contacts[0].overlap, 0.01, epsilon = 1e-15);
    }

    /// A centre exactly on the surface has no direction to the wall: the face normal is used.
    #[test]
    fn centre_exactly_on_the_surface_gets_a_finite_face_normal() {
        let mesh = plate(1.0, 1.0, 2, 2).unwrap();
        let topo = mesh.topology();
        let shared_edge = (0..topo.edge_count() as u32).find(|&e| topo.edge_triangles(e).len() == 2).unwrap();
        let [a, b] = topo.edge(shared_edge).map(|v| mesh.vertices()[v as usize]);
        for c in [Vec3::new(0.1, -0.3, 0.0), (a + b) * 0.5, Vec3::zeros()] {
            let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, 0.02);
            assert_eq!(contacts.len(), 1, "{c:?}: {contacts:#?}");
            assert_eq!(contacts[0].normal, Vec3::z());
            assert_relative_eq!(contacts[0].overlap, 0.02, epsilon = 1e-15);
        }
    }

    #[test]
    fn sphere_beyond_the_rim_of_a_plate_touches_its_boundary_edge() {
        let mesh = plate(1.0, 1.0, 2, 2).unwrap();
        let c = Vec3::new(0.53, 0.1, 0.04);
        let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, 0.06);
        assert_eq!(contacts.len(), 1, "{contacts:#?}");
        assert_relative_eq!(contacts[0].normal, Vec3::new(0.6, 0.0, 0.8), epsilon = 1e-14);
        assert_relative_eq!(contacts[0].overlap, 0.01, epsilon = 1e-14);
        assert!(sphere_contacts(&mesh, &Pose::identity(), &Vec3::new(0.53, 0.1, 0.06), 0.05).is_empty());
    }

    #[test]
    fn sphere_inside_a_cylinder_is_pushed_toward_the_axis() {
        let mesh = cylinder(0.5, 1.0, 64, 4, Facing::Inward).unwrap();
        let apothem = 0.5 * (PI / 64.0).cos();
        // Facing the middle of side 0 (angle π/64), 2 mm deep into the wall.
        let dir = Vec3::new((PI / 64.0).cos(), (PI / 64.0).sin(), 0.0);
        let c = dir * (apothem - 0.018) + Vec3::new(0.0, 0.0, 0.4);
        let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, 0.02);
        assert_eq!(contacts.len(), 1, "{contacts:#?}");
        assert_relative_eq!(contacts[0].normal, -dir, epsilon = 1e-14);
        assert_relative_eq!(contacts[0].overlap, 0.002, epsilon = 1e-14);
    }

    #[test]
    fn bad_radius_or_centre_touches_nothing() {
        let mesh = plate(1.0, 1.0, 2, 2).unwrap();
        for (c, r) in
            [(Vec3::zeros(), 0.0), (Vec3::zeros(), -1.0), (Vec3::zeros(), f64::NAN), (Vec3::repeat(f64::NAN), 0.1)]
        {
            assert!(sphere_contacts(&mesh, &Pose::identity(), &c, r).is_empty());
        }
    }

    fn sorted(mut contacts: Vec<MeshContact>) -> Vec<MeshContact> {
        contacts.sort_by_key(|k| k.element);
        contacts
    }

    proptest! {
        /// A wall moved by its pose gives the same contacts as the same wall with its vertices
        /// moved: the query transforms the centre instead of the mesh.
        #[test]
        fn contact_with_a_moving_pose_equals_contact_with_the_transformed_mesh(
            which in 0..3usize,
            axis in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64),
            angle in -PI..PI,
            shift in (-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64),
            local in (-0.7..0.7f64, -0.7..0.7f64, -0.2..1.2f64),
            r in 0.02..0.3f64,
        ) {
            let mesh = match which {
                0 => plate(1.2, 0.8, 6, 4).unwrap(),
                1 => cylinder(0.4, 1.0, 24, 3, Facing::Inward).unwrap(),
                _ => cuboid(Vec3::new(0.4, 0.3, 0.5)).unwrap(),
            };
            let axis = Vec3::new(axis.0, axis.1, axis.2);
            prop_assume!(axis.norm() > 0.1);
            let rotation = Quat::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
            let pose = Pose::new(rotation, Vec3::new(shift.0, shift.1, shift.2));
            let centre = pose.point_to_world(&Vec3::new(local.0, local.1, local.2));
            let moving = sorted(sphere_contacts(&mesh, &pose, &centre, r));
            let moved = sorted(sphere_contacts(&mesh.transformed(&pose), &Pose::identity(), &centre, r));
            prop_assert_eq!(moving.len(), moved.len());
            for (a, b) in moving.iter().zip(&moved) {
                prop_assert_eq!(a.element, b.element);
                // Two different roundings of the same rigid motion of O(1) coordinates.
                prop_assert!((a.point - b.point).norm() < 1e-12);
                prop_assert!((a.normal - b.normal).norm() < 1e-9);
                prop_assert!((a.overlap - b.overlap).abs() < 1e-12);
            }
        }

        /// Near shared edges and vertices, at every scale from rounding (1e-17) through the feature
        /// tolerance (≈1e-9) to ordinary offsets (1e-4), the flat plate still gives exactly the
        /// plane contact: no double contact where snapping and the normal-cone test change their
        /// minds.
        #[test]
        fn sphere_near_a_shared_edge_or_vertex_at_any_scale_gets_the_plane_contact(
            which in 0..5usize, pick in 0..10_000usize, along in 0.0..1.0f64, log_offset in -17.0..-4.0f64,
            angle in -PI..PI, log_h in -8.0..-0.7f64, r_extra in 0.001..0.2f64) {
            let h = 10f64.powf(log_h);
            let (_, mesh) = test_plates().swap_remove(which);
            let points = probe_points(&mesh);
            let topo = mesh.topology();
            // Either a vertex or a point on a shared edge.
            let shared: Vec<u32> = (0..topo.edge_count() as u32).filter(|&e| topo.edge_triangles(e).len() == 2).collect();
            let base = if pick % 2 == 0 {
                let e = shared[pick / 2 % shared.len()];
                let [a, b] = topo.edge(e).map(|v| mesh.vertices()[v as usize]);
                a + (b - a) * along
            } else {
                let vertices: Vec<Vec3> = points.iter().filter(|(n, _)| n.starts_with("above vertex")).map(|(_, p)| *p).collect();
                vertices[pick / 2 % vertices.len()]
            };
            let p = base + Vec3::new(angle.cos(), angle.sin(), 0.0) * 10f64.powf(log_offset);
            // Over the plate, not beyond its rim (where a boundary edge is rightly touched at a slant).
            let inside = (0..mesh.triangle_count() as u32).any(|t| {
                let [a, b, d] = mesh.triangle(t);
                (closest_point_on_triangle(&p, &a, &b, &d).point - p).norm() < 1e-15
            });
            let rim_gap = (0..topo.edge_count() as u32)
                .filter(|&e| topo.edge_triangles(e).len() == 1)
                .map(|e| {
                    let [a, b] = topo.edge(e).map(|v| mesh.vertices()[v as usize]);
                    (p - (a + (b - a) * segment_parameter(&p, &a, &b))).norm()
                })
                .fold(f64::INFINITY, f64::min);
            prop_assume!(inside && rim_gap > 1e-8);
            let r = h + r_extra;
            let c = Vec3::new(p.x, p.y, h);
            let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, r);
            prop_assert_eq!(contacts.len(), 1, "{:#?}", contacts);
            prop_assert!((contacts[0].normal - Vec3::z()).norm() < PLANE_TOL);
            prop_assert!((contacts[0].overlap - (r - h)).abs() < PLANE_TOL);
        }

        /// Outside a convex box, wherever the centre is (beside a face, an edge, a corner, at any
        /// distance from them down to rounding), there is exactly one contact, at the box's closest
        /// point: the analytic answer `clamp(c, −half, half)`.
        #[test]
        fn sphere_outside_a_box_gets_one_contact_at_the_closest_point(
            corner in (0..2u8, 0..2u8, 0..2u8),
            magnitudes in (-17.0..-1.3f64, -17.0..-1.3f64, -17.0..-1.3f64),
            signs in (any::<bool>(), any::<bool>(), any::<bool>()),
            out_axis in 0..3usize,
            out_magnitude in -6.0..-1.3f64,
            r in 0.1..0.3f64,
        ) {
            let half = Vec3::new(0.5, 0.4, 0.3);
            let mesh = cuboid(half).unwrap();
            let side = |b: u8| if b == 1 { 1.0 } else { -1.0 };
            let toward = Vec3::new(side(corner.0), side(corner.1), side(corner.2));
            let sign = |b: bool| if b { 1.0 } else { -1.0 };
            let offset = Vec3::new(
                sign(signs.0) * 10f64.powf(magnitudes.0),
                sign(signs.1) * 10f64.powf(magnitudes.1),
                sign(signs.2) * 10f64.powf(magnitudes.2),
            );
            // One axis clearly outside, so that the centre is off the surface by at least 1e-6.
            let mut offset = offset;
            offset[out_axis] = 10f64.powf(out_magnitude);
            let c = half.component_mul(&toward) + offset.component_mul(&toward);
            let q = c.sup(&-half).inf(&half);
            let distance = (c - q).norm();
            // Outside, and far enough from the surface that `c − q` has a well-defined direction.
            prop_assume!(distance > 1e-6 && distance < r);
            let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, r);
            prop_assert_eq!(contacts.len(), 1, "{:#?}", contacts);
            // Normal error ≈ rounding of q (1e-16) over the distance (≥ 1e-6).
            prop_assert!((contacts[0].normal - (c - q) / distance).norm() < 1e-9, "{:?}", contacts[0]);
            prop_assert!((contacts[0].point - q).norm() < 1e-15);
            prop_assert!((contacts[0].overlap - (r - distance)).abs() < 1e-15);
        }

        /// Outside a convex tetrahedron, near its vertices and edges at every scale, exactly one
        /// contact, at the closest point found by brute force over all four faces. Overlaps are up
        /// to 5% of the radius, as in DEM: walls are two-sided, so a sphere pushed most of its
        /// radius into a sharp corner would also touch the far faces from behind.
        #[test]
        fn sphere_outside_a_tetrahedron_gets_one_contact_at_the_closest_point(
            base in 0..10usize, along in 0.0..1.0f64,
            dir in (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64), log_gap in -6.0..-0.5f64, overlap in 0.001..0.05f64) {
            let mesh = tetrahedron();
            let corners = mesh.vertices();
            // A vertex (0..4) or a point on one of the six edges (4..10).
            let pairs = [(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)];
            let p = if base < 4 {
                corners[base]
            } else {
                let (a, b) = pairs[base - 4];
                corners[a] + (corners[b] - corners[a]) * along
            };
            let dir = Vec3::new(dir.0, dir.1, dir.2);
            prop_assume!(dir.norm() > 0.1);
            let outside = |c: &Vec3| (0..4u32).any(|t| mesh.normal(t).dot(&(c - mesh.triangle(t)[0])) > 0.0);
            // The tangent cones of a tetrahedron are pointed, so when p + v is inside, p − v is not.
            let v = dir.normalize() * 10f64.powf(log_gap);
            let c = if outside(&(p + v)) { p + v } else { p - v };
            let (distance, q) = (0..4u32)
                .map(|t| {
                    let [a, b, d] = mesh.triangle(t);
                    let q = closest_point_on_triangle(&c, &a, &b, &d).point;
                    ((c - q).norm(), q)
                })
                .min_by(|x, y| x.0.total_cmp(&y.0))
                .unwrap();
            prop_assume!(outside(&c) && distance > 1e-6);
            let r = distance / (1.0 - overlap);
            let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, r);
            prop_assert_eq!(contacts.len(), 1, "{:#?}", contacts);
            // Rounding of O(1) coordinates over a distance of at least 1e-6.
            prop_assert!((contacts[0].normal - (c - q) / distance).norm() < 1e-9);
            prop_assert!((contacts[0].point - q).norm() < 1e-12);
            prop_assert!((contacts[0].overlap - (r - distance)).abs() < 1e-12);
        }

        /// Inside a box near a corner (the concave side), one face contact per wall within reach,
        /// each along the wall's inward normal, even within rounding of the creases.
        #[test]
        fn sphere_inside_a_box_gets_one_contact_per_wall_within_reach(
            magnitudes in (-13.0..-0.8f64, -13.0..-0.8f64, -13.0..-0.8f64), r in 0.01..0.3f64) {
            let half = Vec3::new(0.5, 0.4, 0.3);
            let mesh = cuboid(half).unwrap();
            let gaps = Vec3::new(10f64.powf(magnitudes.0), 10f64.powf(magnitudes.1), 10f64.powf(magnitudes.2));
            let c = -half + gaps;
            // The gaps are what is left after rounding. (Below about 1e-13 a centre in a crease is
            // on both walls to rounding, and which wall a closest point lies on is a coin toss.)
            let gaps = c + half;
            let contacts = sphere_contacts(&mesh, &Pose::identity(), &c, r);
            let expected: Vec<usize> = (0..3).filter(|&k| gaps[k] < r).collect();
            prop_assert_eq!(contacts.len(), expected.len(), "{:#?}", contacts);
            for k in expected {
                let mut n = Vec3::zeros();
                n[k] = 1.0;
                let found = contacts.iter().find(|x| (x.normal - n).norm() < 1e-12);
                prop_assert!(found.is_some(), "no contact along {:?}: {:#?}", n, contacts);
                prop_assert!((found.unwrap().overlap - (r - gaps[k])).abs() < 1e-15);
            }
        }

        /// Anywhere over the interior of a tilted, shifted 7×3 plate, one contact equal to the
        /// analytic plane contact.
        #[test]
        fn sphere_anywhere_over_a_posed_plate_gets_the_plane_contact(
            x in -0.6..0.6f64, y in -0.2..0.2f64, h in -0.09..0.09f64, tilt in -1.0..1.0f64) {
            prop_assume!(h.abs() > 1e-6);
            let mesh = plate(1.4, 0.6, 7, 3).unwrap();
            let pose = Pose::new(Quat::from_axis_angle(&Vec3::y_axis(), tilt), Vec3::new(0.3, -0.2, 1.0));
            let r = 0.1;
            let centre = pose.point_to_world(&Vec3::new(x, y, h));
            let contacts = sphere_contacts(&mesh, &pose, &centre, r);
            prop_assert_eq!(contacts.len(), 1);
            let n = pose.vector_to_world(&Vec3::new(0.0, 0.0, h.signum()));
            prop_assert!((contacts[0].normal - n).norm() < 1e-12);
            prop_assert!((contacts[0].overlap - (r - h.abs())).abs() < 1e-12);
        }
    }
}
