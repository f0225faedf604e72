//! The cell grid of a list build, with the spheres copied out in cell order.
//!
//! A build visits, for each sphere, the spheres of the 27 cells around it. Read through their
//! indices, each candidate was a load at an index the processor cannot guess and a copy of its
//! centre to the stack. The grid therefore keeps each sphere's centre, radius, index and body in
//! arrays sorted by cell, so that the three cells of a row along x are one contiguous run, read in
//! order: nine runs per sphere, nothing else.

use crate::math::Vec3;
use rayon::prelude::*;

/// A sphere's centre and radius, m: one half of a cache line, so that a run reads whole lines.
#[derive(Debug, Clone, Copy, Default)]
#[repr(align(32))]
pub(super) struct Packed {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub r: f64,
}

/// A uniform grid of cells at least as wide as the largest interaction distance: dense (an array
/// over the bounding box) when that box holds a few cells per sphere, sparse (occupied cells
/// only, sorted by key) when it does not. A clump that bounced off a plate and has fallen 90 m
/// spans a box of millions of cells; coarsening the cells instead put the whole sample in a few
/// of them, and the list build became a comparison of every pair (a slide run took four minutes
/// instead of thirty seconds).
pub(super) struct Grid {
    origin: Vec3,
    cell: f64,
    cells: Cells,
    /// Sphere indices in cell order (by cell, then by index within a cell).
    pub items: Vec<u32>,
    /// Centre and radius of `items[k]`.
    pub packed: Vec<Packed>,
    /// Body of `items[k]`.
    pub body: Vec<u32>,
}

pub(super) enum Cells {
    /// Cell (x, y, z) is `(z·ny + y)·nx + x`; `start` has one entry per cell, plus one.
    Dense { dims: [usize; 3], start: Vec<u32> },
    /// The occupied cells' keys, sorted, with the start of each one's spheres in `items`.
    Sparse { keys: Vec<u64>, start: Vec<u32> },
}

/// Cell coordinates are offset by this and packed in 21 bits each (coordinates beyond ±2²⁰ cells
/// are clamped: a clamped cell only gathers more candidates, every one of which is still checked).
const KEY_OFFSET: i64 = 1 << 20;

fn key(c: [i64; 3]) -> u64 {
    let k = |v: i64| (v + KEY_OFFSET).clamp(0, 2 * KEY_OFFSET - 1) as u64;
    (k(c[2]) << 42) | (k(c[1]) << 21) | k(c[0])
}

impl Grid {
    /// The grid of spheres at `positions` with `radius` and owning `body`, for a list with `skin`
    /// (at least one sphere).
    pub fn new(positions: &[Vec3], radius: &[f64], body: &[u32], skin: f64) -> Self {
        let r_max = radius.iter().copied().fold(0.0f64, f64::max);
        let (mut lo, mut hi) = (positions[0], positions[0]);
        for p in positions {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let cell = 2.0 * r_max + skin;
        let span = hi - lo;
        let limit = (8 * positions.len()).max(64) as f64;
        let fits = ((span.x / cell).floor() + 1.0) * ((span.y / cell).floor() + 1.0) * ((span.z / cell).floor() + 1.0)
            <= limit;
        let coords = |p: &Vec3| -> [i64; 3] { [0, 1, 2].map(|k| ((p[k] - lo[k]) / cell).floor() as i64) };
        let (cells, items) = if fits {
            let dims = [0, 1, 2].map(|k| (span[k] / cell).floor() as usize + 1);
            let ncell = dims[0] * dims[1] * dims[2];
            let index = |p: &Vec3| -> usize {
                let c = coords(p).map(|v| v.max(0) as usize);
                let c = [0, 1, 2].map(|k| c[k].min(dims[k] - 1));
                (c[2] * dims[1] + c[1]) * dims[0] + c[0]
            };
            let (start, items) = bucket(positions.par_iter().map(index).collect(), ncell);
            (Cells::Dense { dims, start }, items)
        } else {
            let mut keyed: Vec<(u64, u32)> =
                positions.iter().enumerate().map(|(i, p)| (key(coords(p)), i as u32)).collect();
            keyed.sort_unstable();
            let (mut keys, mut start, mut items) = (Vec::new(), Vec::new(), Vec::with_capacity(keyed.len()));
            for (k, i) in keyed {
                if keys.last() != Some(&k) {
                    keys.push(k);
                    start.push(items.len() as u32);
                }
                items.push(i);
            }
            start.push(items.len() as u32);
            (Cells::Sparse { keys, start }, items)
        };
        let packed = items
            .par_iter()
            .map(|&i| {
                let (p, r) = (&positions[i as usize], radius[i as usize]);
                Packed { x: p.x, y: p.y, z: p.z, r }
            })
            .collect();
        let body = items.par_iter().map(|&i| body[i as usize]).collect();
        Grid { origin: lo, cell, cells, items, packed, body }
    }

    /// Which storage the grid chose.
    #[cfg(test)]
    pub fn cells(&self) -> &Cells {
        &self.cells
    }

    /// The runs of `items` (and `packed`, `body`) that lie in the 27 cells around the cell of `p`,
    /// as (start, end) into `runs`, and how many there are: every sphere that can be within reach
    /// of a sphere at `p` is in one. Written out rather than handed to a closure, so that the
    /// caller's loop over them keeps its counters in registers.
    #[inline]
    pub fn runs(&self, p: &Vec3, runs: &mut [(u32, u32); 27]) -> usize {
        let c = [0, 1, 2].map(|k| ((p[k] - self.origin[k]) / self.cell).floor() as i64);
        let mut n = 0;
        match &self.cells {
            Cells::Dense { dims, start } => {
                // The three cells of a row along x are consecutive, and so are their spheres:
                // one run per row, nine in all, instead of 27 runs of one or two spheres, each of
                // whose ends is a branch the processor mispredicts.
                let (x0, x1) = ((c[0] - 1).max(0), (c[0] + 1).min(dims[0] as i64 - 1));
                if x0 > x1 {
                    return 0;
                }
                for dz in -1..=1 {
                    let z = c[2] + dz;
                    if z < 0 || z >= dims[2] as i64 {
                        continue;
                    }
                    for dy in -1..=1 {
                        let y = c[1] + dy;
                        if y < 0 || y >= dims[1] as i64 {
                            continue;
                        }
                        let row = ((z as usize * dims[1]) + y as usize) * dims[0];
                        runs[n] = (start[row + x0 as usize], start[row + x1 as usize + 1]);
                        n += 1;
                    }
                }
            }
            Cells::Sparse { keys, start } => {
                let mut seen: [u64; 27] = [u64::MAX; 27];
                let mut m = 0;
                for dz in -1..=1 {
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            let k = key([c[0] + dx, c[1] + dy, c[2] + dz]);
                            // Clamped coordinates can map two neighbours to one key: visit it once.
                            if seen[..m].contains(&k) {
                                continue;
                            }
                            seen[m] = k;
                            m += 1;
                            if let Ok(at) = keys.binary_search(&k) {
                                runs[n] = (start[at], start[at + 1]);
                                n += 1;
                            }
                        }
                    }
                }
            }
        }
        n
    }

    /// Calls `f` with the index of each sphere in the 27 cells around the cell of `p`.
    #[cfg(test)]
    pub fn for_each_near(&self, p: &Vec3, mut f: impl FnMut(usize)) {
        let mut runs = [(0, 0); 27];
        let n = self.runs(p, &mut runs);
        for &(a, b) in &runs[..n] {
            self.items[a as usize..b as usize].iter().for_each(|&j| f(j as usize));
        }
    }
}

/// Counting sort of items by cell: the start of each cell's items, and the items.
fn bucket(cells: Vec<usize>, ncell: usize) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; ncell + 1];
    for &c in &cells {
        start[c + 1] += 1;
    }
    for c in 0..ncell {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut items = vec![0u32; cells.len()];
    for (i, &c) in cells.iter().enumerate() {
        items[fill[c] as usize] = i as u32;
        fill[c] += 1;
    }
    (start, items)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Spheres scattered over a box of 10 × 6 × 4 cells of 4.5 mm, a few per cell. The first is at
    /// the origin, which makes it the box's corner, and every 50th is moved down to a corner of
    /// its cell: on the faces, or a rounding away from them, where a cell's bounds are tested.
    fn scattered() -> (Vec<Vec3>, Vec<f64>, Vec<u32>) {
        let mut rng = crate::factory::SplitMix64::new(3);
        let positions: Vec<Vec3> = (0..600)
            .map(|k| {
                let p = Vec3::new(rng.next_f64() * 0.045, rng.next_f64() * 0.027, rng.next_f64() * 0.018);
                match k {
                    0 => Vec3::zeros(),
                    _ if k % 50 == 0 => (p / 0.0045).map(f64::floor) * 0.0045,
                    _ => p,
                }
            })
            .collect();
        let radius = (0..600).map(|k| 1.5e-3 + 0.5e-3 * (k % 3) as f64 / 2.0).collect();
        let body = (0..600).map(|k| k / 3).collect();
        (positions, radius, body)
    }

    #[test]
    fn the_runs_around_a_point_hold_exactly_the_spheres_of_its_27_cells_with_their_copies() {
        let (positions, radius, body) = scattered();
        let skin = 0.5e-3;
        let grid = Grid::new(&positions, &radius, &body, skin);
        assert!(matches!(grid.cells(), Cells::Dense { .. }));
        // The copies are those of the sphere each slot names.
        for (k, &i) in grid.items.iter().enumerate() {
            let (p, q) = (&positions[i as usize], &grid.packed[k]);
            assert_eq!([q.x, q.y, q.z, q.r], [p.x, p.y, p.z, radius[i as usize]]);
            assert_eq!(grid.body[k], body[i as usize]);
        }
        let mut sorted = grid.items.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..600).collect::<Vec<u32>>(), "every sphere in one cell");
        // The cell of a point, as the grid computes it: the box's corner is the lowest centre.
        let lo = positions.iter().fold(positions[0], |a, p| a.inf(p));
        let cell = 2.0 * 2e-3 + skin;
        let coords = |p: &Vec3| [0, 1, 2].map(|k| ((p[k] - lo[k]) / cell).floor() as i64);
        for probe in positions.iter().step_by(7) {
            let c = coords(probe);
            let mut near = Vec::new();
            grid.for_each_near(probe, |j| near.push(j));
            near.sort_unstable();
            let expected: Vec<usize> = (0..positions.len())
                .filter(|&j| {
                    let cj = coords(&positions[j]);
                    (0..3).all(|k| (cj[k] - c[k]).abs() <= 1)
                })
                .collect();
            assert_eq!(near, expected);
        }
    }
}
