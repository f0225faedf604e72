//! A uniform cell grid over a mesh's triangles, for constant-time candidate queries.
//!
//! Each triangle is listed in every cell its (slightly inflated) bounding box overlaps. A query box
//! visits the cells it overlaps and returns the union of their lists, sorted and without repeats, so
//! candidate order (and with it contact order) is the same on every run and thread count. With cells
//! about one triangle across, a sphere no larger than a few triangles visits a handful of cells
//! whatever the mesh size.

use crate::math::Vec3;

use super::aabb::Aabb;

/// The grid never has more than this many cells per triangle (plus a small constant), which bounds
/// its memory at a few words per triangle even for meshes with a few large triangles and many small.
const MAX_CELLS_PER_TRIANGLE: usize = 8;

/// A uniform grid of cubic cells over a triangle set, in the mesh's body frame.
#[derive(Debug, Clone, PartialEq)]
pub struct TriangleGrid {
    /// The corner of cell `(0, 0, 0)`.
    origin: Vec3,
    /// Cell edge length, in metres.
    cell: f64,
    /// Cell counts along x, y, z (each ≥ 1).
    dims: [usize; 3],
    /// Triangles of cell `c`: `items[cell_start[c]..cell_start[c + 1]]`, in increasing order.
    cell_start: Vec<u32>,
    items: Vec<u32>,
}

impl TriangleGrid {
    /// A grid with cells about as large as the mean triangle, each triangle's box grown by `margin`
    /// (metres) so that queries touching a triangle within rounding still find it.
    pub fn new(vertices: &[Vec3], triangles: &[[u32; 3]], margin: f64) -> Self {
        let boxes = triangle_boxes(vertices, triangles, margin);
        let mean = boxes.iter().map(|b| b.extent().max()).sum::<f64>() / boxes.len().max(1) as f64;
        Self::build(&boxes, mean)
    }

    /// A grid with the given cell size (metres, > 0), grown when it would exceed the cell budget.
    pub fn with_cell_size(vertices: &[Vec3], triangles: &[[u32; 3]], margin: f64, cell: f64) -> Self {
        Self::build(&triangle_boxes(vertices, triangles, margin), cell)
    }

    fn build(boxes: &[Aabb], cell: f64) -> Self {
        let bounds =
            boxes.iter().copied().reduce(|a, b| a.union(&b)).unwrap_or_else(|| Aabb::new(Vec3::zeros(), Vec3::zeros()));
        let extent = bounds.extent();
        let budget = MAX_CELLS_PER_TRIANGLE * boxes.len() + 64;
        // A cell never smaller than a millionth of the mesh, so a degenerate input cannot ask for an
        // astronomic number of cells before the budget loop below.
        let mut cell = if cell.is_finite() && cell > 0.0 { cell } else { 1.0 };
        cell = cell.max(extent.max() * 1e-6).max(f64::MIN_POSITIVE);
        let dims_for = |cell: f64| extent.map(|e| ((e / cell).ceil() as usize).max(1));
        let mut dims = dims_for(cell);
        while dims.iter().product::<usize>() > budget {
            let over = dims.iter().product::<usize>() as f64 / budget as f64;
            cell *= over.cbrt().max(1.01);
            dims = dims_for(cell);
        }
        let dims = [dims.x, dims.y, dims.z];
        let mut grid = TriangleGrid { origin: bounds.min, cell, dims, cell_start: Vec::new(), items: Vec::new() };

        // Counting sort into cells: count, prefix-sum, fill. Triangles are visited in increasing
        // order, so every cell's list is sorted.
        let ncells = dims.iter().product::<usize>();
        let mut counts = vec![0u32; ncells + 1];
        for b in boxes {
            grid.for_each_cell(b, |c| counts[c + 1] += 1);
        }
        for c in 0..ncells {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; counts[ncells] as usize];
        for (t, b) in boxes.iter().enumerate() {
            grid.for_each_cell(b, |c| {
                items[fill[c] as usize] = t as u32;
                fill[c] += 1;
            });
        }
        grid.cell_start = counts;
        grid.items = items;
        grid
    }

    /// Cell edge length, in metres.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Cell counts along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// The ids of every triangle whose box overlaps a cell that `query` overlaps, sorted, no repeats.
    /// A superset of the triangles that intersect `query`.
    pub fn candidates(&self, query: &Aabb) -> Vec<u32> {
        let mut out = Vec::new();
        self.candidates_into(query, &mut out);
        out
    }

    /// [`Self::candidates`] into a reused buffer (cleared first).
    pub fn candidates_into(&self, query: &Aabb, out: &mut Vec<u32>) {
        out.clear();
        let mut cells = 0;
        self.for_each_cell(query, |c| {
            cells += 1;
            out.extend_from_slice(&self.items[self.cell_start[c] as usize..self.cell_start[c + 1] as usize]);
        });
        // One cell's list is already sorted and unique; several need merging.
        if cells > 1 {
            out.sort_unstable();
            out.dedup();
        }
    }

    /// Calls `f` with the index of every cell that `b` overlaps (none when `b` misses the grid or
    /// holds a NaN).
    fn for_each_cell(&self, b: &Aabb, mut f: impl FnMut(usize)) {
        let mut lo = [0usize; 3];
        let mut hi = [0usize; 3];
        for k in 0..3 {
            let top = self.origin[k] + self.cell * self.dims[k] as f64;
            // Written so that a NaN bound fails the test.
            if !(b.max[k] >= self.origin[k] && b.min[k] <= top) {
                return;
            }
            let index = |x: f64| (((x - self.origin[k]) / self.cell).floor().max(0.0) as usize).min(self.dims[k] - 1);
            lo[k] = index(b.min[k]);
            hi[k] = index(b.max[k]);
        }
        for z in lo[2]..=hi[2] {
            for y in lo[1]..=hi[1] {
                for x in lo[0]..=hi[0] {
                    f(x + self.dims[0] * (y + self.dims[1] * z));
                }
            }
        }
    }
}

fn triangle_boxes(vertices: &[Vec3], triangles: &[[u32; 3]], margin: f64) -> Vec<Aabb> {
    triangles
        .iter()
        .map(|t| Aabb::from_points(t.iter().map(|&v| &vertices[v as usize])).expect("three corners").expanded(margin))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::contact::sphere_contacts;
    use crate::mesh::generate::{Facing, cuboid, cylinder, plate};
    use crate::mesh::pose::Pose;
    use crate::mesh::triangle::closest_point_on_triangle;
    use crate::mesh::trimesh::TriMesh;
    use proptest::prelude::*;

    fn brute_force_touching(mesh: &TriMesh, c: &Vec3, r: f64) -> Vec<u32> {
        (0..mesh.triangle_count() as u32)
            .filter(|&t| {
                let [a, b, d] = mesh.triangle(t);
                (closest_point_on_triangle(c, &a, &b, &d).point - c).norm() < r
            })
            .collect()
    }

    fn meshes() -> Vec<TriMesh> {
        vec![
            plate(2.0, 1.0, 40, 20).unwrap(),
            cylinder(0.5, 1.0, 48, 6, Facing::Inward).unwrap(),
            cuboid(Vec3::new(0.3, 0.5, 0.2)).unwrap(),
        ]
    }

    proptest! {
        /// Every triangle a brute-force distance test finds for a sphere is among the grid's
        /// candidates, and the candidates are strictly increasing.
        #[test]
        fn grid_candidates_include_every_triangle_brute_force_finds(
            which in 0..3usize, x in -1.2..1.2f64, y in -1.2..1.2f64, z in -0.3..1.3f64, r in 0.001..0.4f64) {
            let mesh = &meshes()[which];
            let c = Vec3::new(x, y, z);
            let found = mesh.grid().candidates(&Aabb::around_sphere(&c, r));
            prop_assert!(found.windows(2).all(|w| w[0] < w[1]));
            for t in brute_force_touching(mesh, &c, r) {
                prop_assert!(found.binary_search(&t).is_ok(), "triangle {} missing", t);
            }
            // And the contact query sees them too: every contact's triangle is a candidate.
            for contact in sphere_contacts(mesh, &Pose::identity(), &c, r) {
                prop_assert!(found.binary_search(&contact.triangle).is_ok());
            }
        }
    }

    #[test]
    fn large_plate_query_visits_few_triangles() {
        let mesh = plate(10.0, 10.0, 200, 200).unwrap();
        let found = mesh.grid().candidates(&Aabb::around_sphere(&Vec3::new(0.01, 0.02, 0.0), 0.02));
        // Cells are about one 0.05 m triangle across; a 0.04 m box meets at most 2×2 cells.
        assert!(!found.is_empty() && found.len() <= 40, "{} candidates", found.len());
    }

    #[test]
    fn query_outside_the_grid_or_with_nan_is_empty() {
        let mesh = plate(1.0, 1.0, 4, 4).unwrap();
        assert!(mesh.grid().candidates(&Aabb::around_sphere(&Vec3::new(5.0, 0.0, 0.0), 0.1)).is_empty());
        assert!(mesh.grid().candidates(&Aabb::around_sphere(&Vec3::new(f64::NAN, 0.0, 0.0), 0.1)).is_empty());
    }

    #[test]
    fn cell_budget_bounds_the_grid_for_a_tiny_requested_cell() {
        let mesh = plate(1.0, 1.0, 2, 2).unwrap();
        let grid = TriangleGrid::with_cell_size(mesh.vertices(), mesh.triangles(), 0.0, 1e-9);
        assert!(grid.dims().iter().product::<usize>() <= MAX_CELLS_PER_TRIANGLE * 8 + 64);
        assert_eq!(grid.candidates(&Aabb::new(Vec3::repeat(-1.0), Vec3::repeat(1.0))), (0..8).collect::<Vec<_>>());
    }
}
