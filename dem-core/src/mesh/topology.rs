//! Mesh topology: edges, the triangles around each edge and each vertex.
//!
//! Edge and vertex contacts are deduplicated by the identity of the welded edge or vertex, and
//! filtered against the faces around it, so these adjacency lists are the backbone of the contact
//! rule in [`super::contact`].

/// Adjacency of a triangle mesh. Edges are numbered in the sorted order of their vertex pairs, and
/// every list is sorted, so the numbering depends only on the triangles.
#[derive(Debug, Clone, PartialEq)]
pub struct Topology {
    /// Edge `e` joins vertices `edges[e][0] < edges[e][1]`.
    edges: Vec<[u32; 2]>,
    /// Triangles around edge `e`: `edge_tris[edge_start[e]..edge_start[e + 1]]`, sorted.
    edge_start: Vec<u32>,
    edge_tris: Vec<u32>,
    /// `triangle_edges[t][i]` is the edge id of local edge `i` (vertex `i` → `i + 1`) of triangle `t`.
    triangle_edges: Vec<[u32; 3]>,
    /// Triangles around vertex `v`: `vertex_tris[vertex_start[v]..vertex_start[v + 1]]`, sorted.
    vertex_start: Vec<u32>,
    vertex_tris: Vec<u32>,
    /// Whether every shared edge is traversed in opposite directions by exactly two triangles.
    consistently_oriented: bool,
}

impl Topology {
    /// The topology of `triangles` over `vertex_count` vertices (indices must be in range).
    pub fn new(vertex_count: usize, triangles: &[[u32; 3]]) -> Self {
        // Half-edges (lo, hi, triangle, local edge), sorted: equal (lo, hi) pairs become neighbours.
        let mut half: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(3 * triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            for i in 0..3u8 {
                let (a, b) = (tri[i as usize], tri[(i as usize + 1) % 3]);
                half.push((a.min(b), a.max(b), t as u32, i));
            }
        }
        half.sort_unstable();

        let mut edges = Vec::new();
        let mut edge_start = vec![0u32];
        let mut edge_tris = Vec::with_capacity(half.len());
        let mut triangle_edges = vec![[0u32; 3]; triangles.len()];
        let mut consistently_oriented = true;
        let mut k = 0;
        while k < half.len() {
            let (lo, hi) = (half[k].0, half[k].1);
            let e = edges.len() as u32;
            edges.push([lo, hi]);
            let group_start = k;
            while k < half.len() && half[k].0 == lo && half[k].1 == hi {
                let (_, _, t, i) = half[k];
                edge_tris.push(t);
                triangle_edges[t as usize][i as usize] = e;
                k += 1;
            }
            edge_start.push(edge_tris.len() as u32);
            match &half[group_start..k] {
                [_] => {}
                [(_, _, t0, i0), (_, _, t1, i1)] => {
                    let forward = |t: u32, i: u8| triangles[t as usize][i as usize] == lo;
                    if forward(*t0, *i0) == forward(*t1, *i1) {
                        consistently_oriented = false;
                    }
                }
                _ => consistently_oriented = false,
            }
        }

        let mut counts = vec![0u32; vertex_count + 1];
        for &v in triangles.iter().flatten() {
            counts[v as usize + 1] += 1;
        }
        for v in 0..vertex_count {
            counts[v + 1] += counts[v];
        }
        let vertex_start = counts;
        let mut fill = vertex_start.clone();
        let mut vertex_tris = vec![0u32; 3 * triangles.len()];
        // Triangles are visited in increasing order, so each vertex's list comes out sorted.
        for (t, tri) in triangles.iter().enumerate() {
            for &v in tri {
                vertex_tris[fill[v as usize] as usize] = t as u32;
                fill[v as usize] += 1;
            }
        }

        Topology { edges, edge_start, edge_tris, triangle_edges, vertex_start, vertex_tris, consistently_oriented }
    }

    /// The number of distinct edges.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// The two vertices of edge `e`, lower index first.
    pub fn edge(&self, e: u32) -> [u32; 2] {
        self.edges[e as usize]
    }

    /// The triangles sharing edge `e` (one on a boundary, two inside a manifold), sorted.
    pub fn edge_triangles(&self, e: u32) -> &[u32] {
        let e = e as usize;
        &self.edge_tris[self.edge_start[e] as usize..self.edge_start[e + 1] as usize]
    }

    /// The edge ids of triangle `t`: entry `i` is its edge from vertex `i` to vertex `i + 1`.
    pub fn triangle_edges(&self, t: u32) -> [u32; 3] {
        self.triangle_edges[t as usize]
    }

    /// The triangles using vertex `v`, sorted.
    pub fn vertex_triangles(&self, v: u32) -> &[u32] {
        let v = v as usize;
        &self.vertex_tris[self.vertex_start[v] as usize..self.vertex_start[v + 1] as usize]
    }

    /// The number of edges with a single triangle.
    pub fn boundary_edge_count(&self) -> usize {
        (0..self.edges.len()).filter(|&e| self.edge_start[e + 1] - self.edge_start[e] == 1).count()
    }

    /// Whether every edge is shared by exactly two triangles (a closed, edge-manifold surface).
    pub fn is_closed(&self) -> bool {
        (0..self.edges.len()).all(|e| self.edge_start[e + 1] - self.edge_start[e] == 2)
    }

    /// Whether the triangles agree on orientation: each edge shared by two triangles is traversed in
    /// opposite directions by them, and no edge has more than two triangles.
    pub fn is_consistently_oriented(&self) -> bool {
        self.consistently_oriented
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_of_two_triangles_has_five_edges_and_one_shared() {
        let topo = Topology::new(4, &[[0, 1, 2], [0, 2, 3]]);
        assert_eq!(topo.edge_count(), 5);
        assert_eq!(topo.boundary_edge_count(), 4);
        let diagonal = topo.triangle_edges(0)[2];
        assert_eq!(topo.edge(diagonal), [0, 2]);
        assert_eq!(topo.triangle_edges(1)[0], diagonal);
        assert_eq!(topo.edge_triangles(diagonal), &[0, 1]);
        assert_eq!(topo.vertex_triangles(0), &[0, 1]);
        assert_eq!(topo.vertex_triangles(1), &[0]);
        assert!(topo.is_consistently_oriented());
        assert!(!topo.is_closed());
    }

    #[test]
    fn flipped_neighbour_is_inconsistent() {
        assert!(!Topology::new(4, &[[0, 1, 2], [0, 3, 2]]).is_consistently_oriented());
    }

    #[test]
    fn tetrahedron_is_closed_and_oriented() {
        let topo = Topology::new(4, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]);
        assert!(topo.is_closed());
        assert!(topo.is_consistently_oriented());
        assert_eq!(topo.edge_count(), 6);
    }
}
