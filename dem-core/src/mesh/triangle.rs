//! The closest point on a triangle to a point, and the feature (face, edge, vertex) it lies on.
//!
//! The region tests are those of Ericson, *Real-Time Collision Detection* (2005), §5.1.5: the point
//! is classified into one of the seven Voronoi regions of the triangle (three vertices, three edges,
//! the face) with dot products only, and the closest point follows from that region. Two changes:
//!
//! - In the face region the point is projected along the unnormalised face normal `n = ab × ac`
//!   instead of through Ericson's barycentric denominator `va + vb + vc`. Both are `|n|²` in exact
//!   arithmetic, but the cross product keeps its precision for thin triangles where the sum of
//!   products cancels.
//! - A degenerate triangle (zero area: coincident or collinear vertices) has no face region. It is
//!   treated as the union of its three edges, so the answer is always finite (never NaN) and lies on
//!   a segment of the triangle.

use crate::math::Vec3;

/// Where on a triangle a closest point lies. Edges and vertices are numbered locally: edge `i` runs
/// from vertex `i` to vertex `(i + 1) % 3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Feature {
    /// The open interior of the triangle.
    Face,
    /// The open interior of edge `i` (from vertex `i` to vertex `(i + 1) % 3`), `i` in `0..3`.
    Edge(u8),
    /// Vertex `i`, `i` in `0..3`.
    Vertex(u8),
}

impl Feature {
    /// The local vertex indices of edge `i`: `[i, (i + 1) % 3]`.
    pub fn edge_vertices(i: u8) -> [u8; 2] {
        [i % 3, (i + 1) % 3]
    }
}

/// The closest point of a triangle to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoint {
    /// The point of the triangle closest to the query point, in the triangle's frame.
    pub point: Vec3,
    /// The feature `point` lies on.
    pub feature: Feature,
}

/// A triangle whose normal `|ab × ac|` is below this fraction of its squared longest edge is
/// degenerate. At this size the face-region tests have lost all their digits to cancellation, so the
/// triangle is handled as three segments, which costs at most the triangle's (negligible) height.
const DEGENERATE_RELATIVE_AREA: f64 = 1e-12;

/// Whether triangle `(a, b, c)` has (numerically) zero area: coincident or collinear corners, or a
/// sliver whose height is below 1e-12 of its longest edge.
pub fn is_degenerate(a: &Vec3, b: &Vec3, c: &Vec3) -> bool {
    let ab = b - a;
    let ac = c - a;
    let longest_sq = ab.norm_squared().max(ac.norm_squared()).max((c - b).norm_squared());
    let area2 = ab.cross(&ac).norm();
    area2.is_nan() || area2 <= DEGENERATE_RELATIVE_AREA * longest_sq
}

/// The closest point on triangle `(a, b, c)` to `p`, and the feature it lies on.
///
/// Ties on region boundaries go to the lower-dimensional feature (a point exactly on the normal
/// plane of a vertex is reported as that vertex). Always finite for finite input.
pub fn closest_point_on_triangle(p: &Vec3, a: &Vec3, b: &Vec3, c: &Vec3) -> ClosestPoint {
    if is_degenerate(a, b, c) {
        return closest_point_on_segments(p, a, b, c);
    }
    let ab = b - a;
    let ac = c - a;
    let n = ab.cross(&ac);

    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return ClosestPoint { point: *a, feature: Feature::Vertex(0) };
    }

    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return ClosestPoint { point: *b, feature: Feature::Vertex(1) };
    }

    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        // d1 − d3 = |ab|² > 0 for a non-degenerate triangle.
        let v = d1 / (d1 - d3);
        return ClosestPoint { point: a + ab * v, feature: Feature::Edge(0) };
    }

    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return ClosestPoint { point: *c, feature: Feature::Vertex(2) };
    }

    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        // d2 − d6 = |ac|² > 0.
        let w = d2 / (d2 - d6);
        return ClosestPoint { point: a + ac * w, feature: Feature::Edge(2) };
    }

    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        // (d4 − d3) + (d5 − d6) = |bc|² > 0.
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return ClosestPoint { point: b + (c - b) * w, feature: Feature::Edge(1) };
    }

    // Face region: project along the normal.
    let point = p - n * (n.dot(&ap) / n.norm_squared());
    ClosestPoint { point, feature: Feature::Face }
}

/// The closest point on segment `a → b` to `p` as the parameter `t` in `[0, 1]`; a zero-length
/// segment gives `t = 0`.
pub fn segment_parameter(p: &Vec3, a: &Vec3, b: &Vec3) -> f64 {
    let ab = b - a;
    let len_sq = ab.norm_squared();
    if len_sq == 0.0 {
        return 0.0;
    }
    ((p - a).dot(&ab) / len_sq).clamp(0.0, 1.0)
}

/// A degenerate triangle as three segments: the closest point over the edges, the first one on ties.
fn closest_point_on_segments(p: &Vec3, a: &Vec3, b: &Vec3, c: &Vec3) -> ClosestPoint {
    let corners = [a, b, c];
    let mut best: Option<(f64, ClosestPoint)> = None;
    for i in 0..3u8 {
        let [s, e] = Feature::edge_vertices(i);
        let (start, end) = (corners[s as usize], corners[e as usize]);
        let t = segment_parameter(p, start, end);
        let (point, feature) = if t <= 0.0 {
            (*start, Feature::Vertex(s))
        } else if t >= 1.0 {
            (*end, Feature::Vertex(e))
        } else {
            (start + (end - start) * t, Feature::Edge(i))
        };
        let dist_sq = (p - point).norm_squared();
        if best.as_ref().is_none_or(|(d, _)| dist_sq < *d) {
            best = Some((dist_sq, ClosestPoint { point, feature }));
        }
    }
    best.map(|(_, cp)| cp).expect("a triangle has three edges")
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn vec3() -> impl Strategy<Value = Vec3> {
        (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    /// A triangle with a reasonable shape (no sliver), so sampling resolves its regions.
    fn triangle() -> impl Strategy<Value = [Vec3; 3]> {
        (vec3(), vec3(), vec3())
            .prop_filter("well-shaped", |(a, b, c)| {
                let n = (b - a).cross(&(c - a)).norm();
                let longest = (b - a).norm_squared().max((c - a).norm_squared()).max((c - b).norm_squared());
                n > 0.05 * longest
            })
            .prop_map(|(a, b, c)| [a, b, c])
    }

    /// The smallest distance from `p` to a dense sample of the triangle (interior and edges).
    fn sampled_distance(p: &Vec3, t: &[Vec3; 3]) -> f64 {
        const N: usize = 200;
        let mut best = f64::INFINITY;
        for i in 0..=N {
            for j in 0..=(N - i) {
                let u = i as f64 / N as f64;
                let v = j as f64 / N as f64;
                let q = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
                best = best.min((p - q).norm());
            }
        }
        best
    }

    /// Barycentric coordinates of `q` (assumed in the plane of the triangle).
    fn barycentric(q: &Vec3, t: &[Vec3; 3]) -> [f64; 3] {
        let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
        let area = n.norm_squared();
        let l0 = (t[1] - q).cross(&(t[2] - q)).dot(&n) / area;
        let l1 = (t[2] - q).cross(&(t[0] - q)).dot(&n) / area;
        [l0, l1, 1.0 - l0 - l1]
    }

    fn closest(p: &Vec3, t: &[Vec3; 3]) -> ClosestPoint {
        closest_point_on_triangle(p, &t[0], &t[1], &t[2])
    }

    /// The returned point lies on the feature it names.
    fn assert_on_feature(cp: &ClosestPoint, t: &[Vec3; 3]) {
        // Tolerance: coordinates are O(1), so 1e-9 leaves room for rounding in the barycentrics of a
        // triangle with area ≥ 0.025 and is far below any region's size.
        let tol = 1e-9;
        let l = barycentric(&cp.point, t);
        match cp.feature {
            Feature::Face => assert!(l.iter().all(|&x| x > -tol), "face point outside: {l:?}"),
            Feature::Edge(i) => {
                let opposite = ((i + 2) % 3) as usize;
                assert!(l[opposite].abs() < tol, "edge {i} point off the edge: {l:?}");
                assert!(l.iter().all(|&x| x > -tol), "edge point outside: {l:?}");
            }
            Feature::Vertex(i) => assert!((cp.point - t[i as usize]).norm() < tol),
        }
    }

    proptest! {
        /// For any point, the closest point is on the triangle, on the feature it names, and no
        /// farther than the best of a dense sample of the triangle.
        #[test]
        fn closest_point_is_no_farther_than_brute_force_sampling(t in triangle(), p in vec3()) {
            let p = p * 2.0;
            let cp = closest(&p, &t);
            assert_on_feature(&cp, &t);
            let exact = (p - cp.point).norm();
            // The sample spacing is at most 2√3/200 ≈ 0.017; the sampled minimum can only be larger.
            prop_assert!(exact <= sampled_distance(&p, &t) + 1e-12);
        }

        /// A point placed in the Voronoi region of each vertex maps back to that vertex.
        #[test]
        fn vertex_region_gives_the_vertex(t in triangle(), i in 0..3usize, s in 0.01..1.0f64, h in -1.0..1.0f64,
                                           lambda in -0.95..0.95f64) {
            let v = t[i];
            let e1 = (t[(i + 1) % 3] - v).normalize();
            let e2 = (t[(i + 2) % 3] - v).normalize();
            // −(e1 + e2) is strictly inside the region and k(e2 − e1) sweeps across it: the dot
            // products with e1 and e2 are −(1 + cos)(1 ± λ) for k = λ(1 + cos)/(1 − cos), both
            // negative for |λ| < 1.
            let cos = e1.dot(&e2);
            let dir = -(e1 + e2) + (e2 - e1) * (lambda * (1.0 + cos) / (1.0 - cos));
            prop_assume!(dir.dot(&e1) < -1e-6 && dir.dot(&e2) < -1e-6);
            let n = (t[1] - t[0]).cross(&(t[2] - t[0])).normalize();
            let p = v + dir.normalize() * s + n * h;
            let cp = closest(&p, &t);
            prop_assert_eq!(cp.feature, Feature::Vertex(i as u8));
            prop_assert!((cp.point - v).norm() < 1e-12);
        }

        /// A point placed outside edge `i`, within the edge's slab, maps to its projection on the edge.
        #[test]
        fn edge_region_gives_the_projection(t in triangle(), i in 0..3usize, along in 0.02..0.98f64,
                                            s in 0.01..1.0f64, h in -1.0..1.0f64) {
            let (a, b) = (t[i], t[(i + 1) % 3]);
            let n = (t[1] - t[0]).cross(&(t[2] - t[0])).normalize();
            let outward = (b - a).cross(&n).normalize();
            let foot = a + (b - a) * along;
            let p = foot + outward * s + n * h;
            let cp = closest(&p, &t);
            prop_assert_eq!(cp.feature, Feature::Edge(i as u8));
            prop_assert!((cp.point - foot).norm() < 1e-12);
        }

        /// A point above the interior maps to its orthogonal projection.
        #[test]
        fn face_region_gives_the_projection(t in triangle(), u in 0.02..0.96f64, v in 0.02..0.96f64,
                                            h in -1.0..1.0f64) {
            // Fold the square onto the triangle u + v ≤ 0.98, keeping 0.02 from every edge.
            let (u, v) = if u + v > 0.98 { (0.98 - v, 0.98 - u) } else { (u, v) };
            let foot = t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v;
            let n = (t[1] - t[0]).cross(&(t[2] - t[0])).normalize();
            let cp = closest(&(foot + n * h), &t);
            prop_assert_eq!(cp.feature, Feature::Face);
            prop_assert!((cp.point - foot).norm() < 1e-12);
        }

        /// Degenerate triangles (coincident or collinear corners) never give NaN and behave as segments.
        #[test]
        fn degenerate_triangle_gives_finite_point_on_its_segments(a in vec3(), b in vec3(), s in -1.0..2.0f64,
                                                                  p in vec3(), pick in 0..3usize) {
            let c = a + (b - a) * s;
            let tri = match pick { 0 => [a, b, c], 1 => [a, a, b], _ => [a, a, a] };
            let cp = closest(&p, &tri);
            prop_assert!(cp.point.iter().all(|x| x.is_finite()));
            prop_assert!(cp.feature != Feature::Face);
            let best = (0..3).map(|k| {
                let (s, e) = (tri[k], tri[(k + 1) % 3]);
                (p - (s + (e - s) * segment_parameter(&p, &s, &e))).norm()
            }).fold(f64::INFINITY, f64::min);
            prop_assert!(((p - cp.point).norm() - best).abs() < 1e-12);
        }
    }

    #[test]
    fn point_exactly_on_a_shared_corner_plane_goes_to_the_vertex() {
        let t = [Vec3::zeros(), Vec3::x(), Vec3::y()];
        let cp = closest(&Vec3::new(-1.0, 0.0, 0.5), &t);
        assert_eq!(cp.feature, Feature::Vertex(0));
        assert_relative_eq!(cp.point, Vec3::zeros());
    }

    #[test]
    fn edge_numbering_runs_from_vertex_i_to_i_plus_one() {
        assert_eq!(Feature::edge_vertices(0), [0, 1]);
        assert_eq!(Feature::edge_vertices(1), [1, 2]);
        assert_eq!(Feature::edge_vertices(2), [2, 0]);
        let t = [Vec3::zeros(), Vec3::x(), Vec3::y()];
        // Below the hypotenuse's midpoint, outside: edge 1 (vertex 1 → vertex 2).
        let cp = closest(&Vec3::new(1.0, 1.0, 0.0), &t);
        assert_eq!(cp.feature, Feature::Edge(1));
        assert_relative_eq!(cp.point, Vec3::new(0.5, 0.5, 0.0), epsilon = 1e-15);
        let cp = closest(&Vec3::new(-1.0, 0.5, 0.0), &t);
        assert_eq!(cp.feature, Feature::Edge(2));
    }
}
