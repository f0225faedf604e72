//! Vertex welding: merging vertices that are closer than a tolerance.
//!
//! STL stores every facet with its own three corners, so a closed surface arrives as a "triangle
//! soup" with each vertex repeated by every facet around it. Edge and vertex contacts can only be
//! told apart from face contacts once shared corners are one vertex, so meshes are welded on load.

use std::collections::{HashMap, HashSet};

use crate::math::Vec3;

use super::aabb::Aabb;

/// The default weld tolerance as a fraction of the mesh's bounding-box diagonal. Coordinates written
/// in single precision (binary STL) carry a relative error of about 6e-8 of their magnitude, so a
/// tolerance of 1e-6 of the mesh size merges copies of one corner while staying far below any
/// meaningful feature (a 1 m wall merges corners closer than 1 µm).
pub const DEFAULT_RELATIVE_WELD_TOLERANCE: f64 = 1e-6;

/// Vertices and triangles after welding.
#[derive(Debug, Clone, PartialEq)]
pub struct Welded {
    /// The kept vertices, in the order of their first use by a triangle.
    pub vertices: Vec<Vec3>,
    /// The triangles, renumbered; collapsed and repeated triangles removed.
    pub triangles: Vec<[u32; 3]>,
}

/// The absolute weld tolerance for a set of points: `relative` times their bounding-box diagonal.
pub fn relative_tolerance(vertices: &[Vec3], relative: f64) -> f64 {
    Aabb::from_points(vertices).map_or(0.0, |b| b.diagonal() * relative)
}

/// Merges vertices closer than `tolerance` (metres, ≥ 0; zero merges exact copies only).
///
/// Vertices are visited in order and each one joins the lowest-numbered earlier representative within
/// `tolerance`, or becomes a representative itself; representatives keep their own position, so the
/// result does not depend on hash order and never drifts. Unused vertices are dropped. A triangle
/// left with a repeated vertex (collapsed) is removed, and so is a triangle with the same three
/// vertices as an earlier one in either orientation, which would otherwise give duplicate contacts.
/// Triangle indices must be in range (checked by the caller).
pub fn weld(vertices: &[Vec3], triangles: &[[u32; 3]], tolerance: f64) -> Welded {
    let cell = if tolerance > 0.0 { tolerance } else { 1.0 };
    let key = |p: &Vec3| -> [i64; 3] {
        if tolerance > 0.0 {
            [(p.x / cell).floor() as i64, (p.y / cell).floor() as i64, (p.z / cell).floor() as i64]
        } else {
            // Exact matching: the bit pattern is the key (with −0 read as +0).
            [(p.x + 0.0).to_bits() as i64, (p.y + 0.0).to_bits() as i64, (p.z + 0.0).to_bits() as i64]
        }
    };

    let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut new_index: Vec<Option<u32>> = vec![None; vertices.len()];
    let mut kept: Vec<Vec3> = Vec::new();

    // Only vertices used by a triangle take part, in order of first use.
    for &old in triangles.iter().flatten() {
        let old = old as usize;
        if new_index[old].is_some() {
            continue;
        }
        let p = &vertices[old];
        let k = key(p);
        let mut found: Option<u32> = None;
        if tolerance > 0.0 {
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let Some(reps) = cells.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) else { continue };
                        for &r in reps {
                            if (kept[r as usize] - p).norm() <= tolerance && found.is_none_or(|f| r < f) {
                                found = Some(r);
                            }
                        }
                    }
                }
            }
        } else {
            found = cells.get(&k).and_then(|reps| reps.first().copied());
        }
        let index = found.unwrap_or_else(|| {
            let r = kept.len() as u32;
            kept.push(*p);
            cells.entry(k).or_default().push(r);
            r
        });
        new_index[old] = Some(index);
    }

    let mut seen: HashSet<[u32; 3]> = HashSet::new();
    let mut out = Vec::with_capacity(triangles.len());
    for t in triangles {
        let m = t.map(|v| new_index[v as usize].expect("every used vertex was numbered"));
        if m[0] == m[1] || m[1] == m[2] || m[2] == m[0] {
            continue;
        }
        let mut sorted = m;
        sorted.sort_unstable();
        if seen.insert(sorted) {
            out.push(m);
        }
    }
    Welded { vertices: kept, triangles: out }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn near_copies_merge_and_distant_vertices_stay() {
        let v = [Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::new(1e-9, 0.0, 0.0), Vec3::new(1.0, 1e-9, 0.0), Vec3::z()];
        let w = weld(&v, &[[0, 1, 2], [3, 4, 5]], 1e-6);
        assert_eq!(w.vertices, vec![Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::z()]);
        assert_eq!(w.triangles, vec![[0, 1, 2], [0, 1, 3]]);
    }

    #[test]
    fn collapsed_and_repeated_triangles_are_removed() {
        let v = [Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::new(0.0, 1e-12, 0.0)];
        // [0, 2, 1] repeats [0, 1, 2] reversed; [0, 3, 1] collapses (vertex 3 welds onto 0).
        let w = weld(&v, &[[0, 1, 2], [0, 2, 1], [0, 3, 1]], 1e-9);
        assert_eq!(w.triangles, vec![[0, 1, 2]]);
    }

    #[test]
    fn zero_tolerance_merges_exact_copies_only() {
        let v = [Vec3::zeros(), Vec3::x(), Vec3::y(), Vec3::new(-0.0, 0.0, 0.0), Vec3::new(1e-300, 0.0, 0.0)];
        let w = weld(&v, &[[0, 1, 2], [3, 4, 2]], 0.0);
        assert_eq!(w.vertices.len(), 4);
        assert_eq!(w.triangles, vec![[0, 1, 2], [0, 3, 2]]);
    }
}
