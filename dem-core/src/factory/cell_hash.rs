//! A cell hash of spheres for constant-time overlap queries during random sequential addition.

use std::collections::HashMap;

use crate::math::Vec3;

/// A sphere covering more cells than this is kept in a short list checked against every query,
/// so a large obstacle (a previous factory's boulder, a wall stand-in) does not fill the hash.
const MAX_CELLS_PER_SPHERE: i64 = 64;

/// Spheres binned by the cubic cells their bounding boxes touch.
///
/// Two overlapping spheres have overlapping bounding boxes, so they share at least one cell: a
/// query needs only the cells its own box touches. With the cell edge set to the largest new
/// sphere's diameter a new sphere touches at most 8 cells. Lookups do not depend on the map's
/// iteration order, so results are deterministic.
#[derive(Debug, Clone)]
pub(crate) struct SphereHash {
    inverse_cell: f64,
    cells: HashMap<[i64; 3], Vec<u32>>,
    large: Vec<u32>,
    spheres: Vec<(Vec3, f64)>,
}

impl SphereHash {
    /// An empty hash with cubic cells of edge `cell` (m, > 0).
    pub(crate) fn new(cell: f64) -> Self {
        assert!(cell.is_finite() && cell > 0.0, "cell edge must be finite and > 0");
        Self { inverse_cell: 1.0 / cell, cells: HashMap::new(), large: Vec::new(), spheres: Vec::new() }
    }

    fn cell_range(&self, centre: &Vec3, radius: f64) -> ([i64; 3], [i64; 3]) {
        let lo = (centre.add_scalar(-radius) * self.inverse_cell).map(|c| c.floor() as i64);
        let hi = (centre.add_scalar(radius) * self.inverse_cell).map(|c| c.floor() as i64);
        ([lo.x, lo.y, lo.z], [hi.x, hi.y, hi.z])
    }

    /// Adds a sphere.
    pub(crate) fn insert(&mut self, centre: Vec3, radius: f64) {
        let index = self.spheres.len() as u32;
        self.spheres.push((centre, radius));
        let (lo, hi) = self.cell_range(&centre, radius);
        let count: i64 = (0..3).map(|k| hi[k] - lo[k] + 1).product();
        if count > MAX_CELLS_PER_SPHERE {
            self.large.push(index);
            return;
        }
        for i in lo[0]..=hi[0] {
            for j in lo[1]..=hi[1] {
                for k in lo[2]..=hi[2] {
                    self.cells.entry([i, j, k]).or_default().push(index);
                }
            }
        }
    }

    /// Whether the sphere overlaps any stored sphere (touching is not overlap).
    pub(crate) fn overlaps(&self, centre: &Vec3, radius: f64) -> bool {
        let hit = |&index: &u32| {
            let (c, r) = self.spheres[index as usize];
            (c - centre).norm_squared() < (r + radius) * (r + radius)
        };
        if self.large.iter().any(hit) {
            return true;
        }
        let (lo, hi) = self.cell_range(centre, radius);
        for i in lo[0]..=hi[0] {
            for j in lo[1]..=hi[1] {
                for k in lo[2]..=hi[2] {
                    if self.cells.get(&[i, j, k]).is_some_and(|list| list.iter().any(hit)) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::factory::splitmix::SplitMix64;

    #[test]
    fn overlap_queries_agree_with_brute_force_including_a_large_sphere() {
        let mut rng = SplitMix64::new(9);
        let mut hash = SphereHash::new(0.2);
        let mut stored = vec![(Vec3::new(0.5, 0.5, 0.5), 0.6)];
        hash.insert(stored[0].0, stored[0].1);
        for _ in 0..300 {
            let s = (
                Vec3::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)),
                rng.uniform(0.02, 0.1),
            );
            hash.insert(s.0, s.1);
            stored.push(s);
        }
        for _ in 0..3000 {
            let c = Vec3::new(rng.uniform(-2.2, 2.2), rng.uniform(-2.2, 2.2), rng.uniform(-2.2, 2.2));
            let r = rng.uniform(0.01, 0.1);
            let brute = stored.iter().any(|(sc, sr)| (sc - c).norm() < sr + r);
            assert_eq!(hash.overlaps(&c, r), brute, "query {c:?} r {r}");
        }
    }

    #[test]
    fn touching_spheres_do_not_overlap() {
        let mut hash = SphereHash::new(1.0);
        hash.insert(Vec3::zeros(), 0.5);
        assert!(!hash.overlaps(&Vec3::new(1.0, 0.0, 0.0), 0.5));
        assert!(hash.overlaps(&Vec3::new(0.999, 0.0, 0.0), 0.5));
    }
}
