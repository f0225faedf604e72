//! Neighbour search: a cell grid and a Verlet list of sphere pairs with a skin.
//!
//! Pairs (i, j), i < j, of spheres of different bodies whose gap is below the skin are listed in
//! sorted order. The list is rebuilt when some sphere has moved more than half the skin since the
//! last build, so no contact can be missed in between. Contact state lives beside the list and is
//! carried to the new list by merging the two sorted lists. Pairs are kept sorted, so every later
//! gather visits each sphere's contacts in the same order on every run and thread count.
//!
//! Spheres are grouped in blocks of consecutive indices (a power of two set by the number of
//! spheres alone, never by the thread count). A pair whose two spheres share a block is summed
//! into both of them by the task that owns the block; a pair that straddles two blocks is summed
//! into its first sphere there and handed to its second through a per-pair record, which that
//! sphere's gather reads through `cross_start`/`cross`. Spheres are sorted along a space-filling
//! curve, so most pairs share a block and never travel through memory twice.

mod grid;

use crate::contact::ContactState;
use crate::math::Vec3;
use grid::Grid;
use rayon::prelude::*;

/// Spheres per parallel task of a list build: large enough that a task's bookkeeping is noise,
/// small enough that two threads stay balanced on 5,000 spheres.
const BUILD_CHUNK: usize = 256;

/// Spheres per block for `n` spheres: about `n/32` rounded up to a power of two, between 256 and
/// 4096. Large blocks keep most pairs inside one (a 4096-sphere block's sums, 256 kB, still fit
/// a core's L2 cache); 32 or more blocks keep two threads balanced. A function of `n` alone, so
/// the summation order, and with it every bit of a run, does not depend on the thread count.
pub fn block_size(n: usize) -> usize {
    (n / 32).next_power_of_two().clamp(256, 4096)
}

/// The Verlet list and the contact state of each listed pair.
#[derive(Debug, Clone, Default)]
pub struct NeighborList {
    /// Sphere pairs, sorted, i < j.
    pub pairs: Vec<[u32; 2]>,
    /// Contact state per pair, in the same order.
    pub state: Vec<ContactState>,
    /// Whether each pair's contact has formed, beside `state`: a byte the pair pass's screening
    /// reads for every listed pair instead of the state's 32 bytes, which it then reads only for
    /// the pairs that may touch. The pair pass keeps it in step with `state`.
    pub formed: Vec<bool>,
    /// Spheres per block (see [`block_size`]).
    pub block: usize,
    /// For each block, the start of the pairs whose first sphere is in it, length blocks + 1.
    pub block_pairs: Vec<u32>,
    /// For each sphere, the range of its entries in `cross` (CSR), length spheres + 1.
    pub cross_start: Vec<u32>,
    /// Indices of the pairs that straddle two blocks, grouped by their second sphere, in pair
    /// order.
    pub cross: Vec<u32>,
    /// For each pair, its place in `cross` if it straddles two blocks (`u32::MAX` otherwise).
    pub cross_slot: Vec<u32>,
    /// Sphere positions at the last build.
    reference: Vec<Vec3>,
    /// Skin distance, m.
    pub skin: f64,
    /// Number of builds so far.
    pub builds: u64,
    /// The arrays of the list before last, which the next build fills
    /// (see [`NeighborList::rebuild`]).
    spare: ChunkList,
    /// Where the CSR's next entry of each sphere goes, kept from build to build.
    spare_fill: Vec<u32>,
}

impl NeighborList {
    /// An empty list with the given skin.
    pub fn new(skin: f64) -> Self {
        NeighborList { skin, ..NeighborList::default() }
    }

    /// Whether a sphere has moved more than half the skin since the last build (or the number of
    /// spheres changed).
    pub fn needs_rebuild(&self, positions: &[Vec3]) -> bool {
        if positions.len() != self.reference.len() || self.builds == 0 {
            return true;
        }
        positions.par_iter().enumerate().any(|(k, p)| self.moved_too_far(k, p))
    }

    /// Whether sphere `k`, now at `x`, has moved more than half the skin since the last build
    /// (always true before the first build or after spheres were added).
    #[inline]
    pub fn moved_too_far(&self, k: usize, x: &Vec3) -> bool {
        self.reference.get(k).is_none_or(|r| (x - r).norm_squared() > 0.25 * self.skin * self.skin)
    }

    /// Keeps the pairs whose spheres both survive a removal or a reordering, renumbered by
    /// `new_index` (old sphere → new, `None` if removed), with their contact state; the next step
    /// rebuilds the list and carries that state over. A pair whose order flips, (i, j) becoming
    /// (j', i'), gets its tangential spring negated: the spring is the first sphere's displacement
    /// relative to the second. The rest of the state is symmetric.
    pub fn renumber(&mut self, new_index: &[Option<u32>]) {
        let mut pairs = Vec::with_capacity(self.pairs.len());
        let mut state = Vec::with_capacity(self.state.len());
        for (p, st) in self.pairs.iter().zip(&self.state) {
            if let (Some(i), Some(j)) = (new_index[p[0] as usize], new_index[p[1] as usize]) {
                if i < j {
                    pairs.push([i, j]);
                    state.push(*st);
                } else {
                    let mut flipped = *st;
                    flipped.tangential = -st.tangential;
                    pairs.push([j, i]);
                    state.push(flipped);
                }
            }
        }
        if !pairs.is_sorted() {
            let mut order: Vec<u32> = (0..pairs.len() as u32).collect();
            order.par_sort_unstable_by_key(|&k| pairs[k as usize]);
            pairs = order.iter().map(|&k| pairs[k as usize]).collect();
            state = order.iter().map(|&k| state[k as usize]).collect();
        }
        self.formed = state.iter().map(ContactState::formed).collect();
        self.pairs = pairs;
        self.state = state;
        self.invalidate();
    }

    /// Sphere positions at the last build (empty before the first): until the next build no
    /// sphere is more than half the skin from its reference.
    pub fn reference(&self) -> &[Vec3] {
        &self.reference
    }

    /// Forces a rebuild at the next use (the contact state of surviving pairs is kept).
    pub fn invalidate(&mut self) {
        self.reference.clear();
        self.block_pairs.clear();
        self.cross_start.clear();
        self.cross.clear();
        self.cross_slot.clear();
    }

    /// Rebuilds the list for spheres at `positions` with `radius` and owning `body`.
    pub fn rebuild(&mut self, positions: &[Vec3], radius: &[f64], body: &[u32]) {
        let n = positions.len();
        self.builds += 1;
        self.reference.clear();
        self.reference.par_extend(positions.par_iter().copied());
        if n > 1 {
            let grid = Grid::new(positions, radius, body, self.skin);
            let skin = self.skin;
            let (old_pairs, old_state) = (&self.pairs, &self.state);
            // Spheres in chunks: one allocation per chunk, not per sphere, and each chunk's pairs
            // come out sorted, so the chunks in order give the sorted list. Each chunk also
            // carries the contact state over from the old list's pairs of the same first spheres,
            // by merging the two sorted runs, and its formed bytes, while the states are in the
            // core's cache.
            let chunks: Vec<ChunkList> = (0..n.div_ceil(BUILD_CHUNK))
                .into_par_iter()
                .map(|c| {
                    let (lo, hi) = (c * BUILD_CHUNK, ((c + 1) * BUILD_CHUNK).min(n));
                    let mut out = Vec::new();
                    let mut js: Vec<u32> = Vec::new();
                    let mut runs = [(0, 0); 27];
                    for i in lo..hi {
                        let (pi, ri, bi) = (positions[i], radius[i], body[i]);
                        let count = grid.runs(&pi, &mut runs);
                        let runs = &runs[..count];
                        let candidates = runs.iter().map(|&(a, b)| (b - a) as usize).sum();
                        if js.len() < candidates {
                            js.resize(candidates, 0);
                        }
                        let kept =
                            scan(&grid, runs, Probe { centre: pi, radius: ri, index: i, body: bi, skin }, &mut js);
                        let found = &mut js[..kept];
                        found.sort_unstable();
                        out.extend(found.iter().map(|&j| [i as u32, j]));
                    }
                    let from = old_pairs.partition_point(|p| (p[0] as usize) < lo);
                    let to = old_pairs.partition_point(|p| (p[0] as usize) < hi);
                    let states = carry_state(&old_pairs[from..to], &old_state[from..to], &out);
                    let formed = states.iter().map(ContactState::formed).collect();
                    (out, states, formed)
                })
                .collect();
            // Joined in parallel, each chunk into its piece of the list, in the arrays of the
            // build before last: their memory is already the process's, so no page is faulted in
            // and zeroed, and only a list longer than theirs writes defaults (measured at 80,000
            // spheres on 2 threads: the serial join took 1.5 ms of a 19 ms build).
            let total = chunks.iter().map(|c| c.0.len()).sum();
            let (spare_pairs, spare_state, spare_formed) = &mut self.spare;
            spare_pairs.resize(total, [0, 0]);
            spare_state.resize(total, ContactState::default());
            spare_formed.resize(total, false);
            let mut pieces = Vec::with_capacity(chunks.len());
            let (mut p, mut st, mut f) = (&mut spare_pairs[..], &mut spare_state[..], &mut spare_formed[..]);
            for c in &chunks {
                let len = c.0.len();
                let (p_c, p_r) = std::mem::take(&mut p).split_at_mut(len);
                let (st_c, st_r) = std::mem::take(&mut st).split_at_mut(len);
                let (f_c, f_r) = std::mem::take(&mut f).split_at_mut(len);
                (p, st, f) = (p_r, st_r, f_r);
                pieces.push((c, p_c, st_c, f_c));
            }
            pieces.into_par_iter().for_each(|(c, p, st, f)| {
                p.copy_from_slice(&c.0);
                st.copy_from_slice(&c.1);
                f.copy_from_slice(&c.2);
            });
        } else {
            let (spare_pairs, spare_state, spare_formed) = &mut self.spare;
            spare_pairs.clear();
            spare_state.clear();
            spare_formed.clear();
        }
        // The new list in place, and the old one's arrays kept for the next build.
        std::mem::swap(&mut self.pairs, &mut self.spare.0);
        std::mem::swap(&mut self.state, &mut self.spare.1);
        std::mem::swap(&mut self.formed, &mut self.spare.2);
        // Blocks: where each block's pairs begin (pairs are sorted by their first sphere).
        self.block = block_size(n);
        let blocks = n.div_ceil(self.block).max(1);
        self.block_pairs =
            (0..=blocks).map(|b| self.pairs.partition_point(|p| (p[0] as usize) < b * self.block) as u32).collect();
        // CSR of the straddling pairs by second sphere: a counting sort, pair order kept. The
        // block is a power of two: a shift, not a division, tells a pair's blocks apart.
        let shift = self.block.trailing_zeros();
        let straddles = |p: &[u32; 2]| (p[0] >> shift) != (p[1] >> shift);
        // Into the arrays of the last build, for the same reason as the join.
        let count = &mut self.cross_start;
        count.clear();
        count.resize(n + 1, 0);
        for p in self.pairs.iter().filter(|p| straddles(p)) {
            count[p[1] as usize + 1] += 1;
        }
        for i in 0..n {
            count[i + 1] += count[i];
        }
        let fill = &mut self.spare_fill;
        fill.clear();
        fill.extend_from_slice(&count[..n]);
        let (cross, slot) = (&mut self.cross, &mut self.cross_slot);
        cross.clear();
        cross.resize(count[n] as usize, 0);
        slot.clear();
        slot.resize(self.pairs.len(), u32::MAX);
        for (k, p) in self.pairs.iter().enumerate().filter(|(_, p)| straddles(p)) {
            let at = &mut fill[p[1] as usize];
            cross[*at as usize] = k as u32;
            slot[k] = *at;
            *at += 1;
        }
    }
}

/// A build chunk's pairs, sorted, with their contact states and formed bytes.
type ChunkList = (Vec<[u32; 2]>, Vec<ContactState>, Vec<bool>);

/// The sphere whose neighbours a build is looking for.
#[derive(Clone, Copy)]
struct Probe {
    centre: Vec3,
    radius: f64,
    index: usize,
    body: u32,
    skin: f64,
}

/// Writes to the front of `js` the index of each sphere in `runs` of the grid's cell order that
/// comes after `probe`, belongs to another body and is within the skin of it, and returns how
/// many it wrote; `js` has room for every sphere of the runs.
///
/// Every candidate is tested without a branch: its index is written and the count advanced by the
/// test. Whether a candidate comes after the probe, and whether it is in reach, are close to coin
/// tosses, and as branches they were mispredicted about as often as taken. A function of its own,
/// with nothing else alive, so that every value of the test stays in a register: inside the
/// build's closure the count went to the stack and back for every candidate (at 80,000 spheres on
/// 2 threads, builds took 22 ms before the grid's copies and this loop, 16 ms after).
#[inline(never)]
fn scan(grid: &Grid, runs: &[(u32, u32)], probe: Probe, js: &mut [u32]) -> usize {
    let Probe { centre, radius, index, body, skin } = probe;
    let mut kept = 0;
    for &(a, b) in runs {
        let run = a as usize..b as usize;
        let near = grid.packed[run.clone()].iter().zip(&grid.items[run.clone()]).zip(&grid.body[run]);
        for ((q, &j), &bj) in near {
            let reach = radius + q.r + skin;
            let d = centre - Vec3::new(q.x, q.y, q.z);
            js[kept] = j;
            kept += usize::from((j as usize > index) & (bj != body) & (d.norm_squared() < reach * reach));
        }
    }
    kept
}

/// The contact state of each of `new` pairs: that of the same pair in `old` (both sorted, `state`
/// beside `old`), or a fresh one.
fn carry_state(old: &[[u32; 2]], state: &[ContactState], new: &[[u32; 2]]) -> Vec<ContactState> {
    let mut out = vec![ContactState::default(); new.len()];
    let (mut a, mut b) = (0, 0);
    while a < old.len() && b < new.len() {
        match old[a].cmp(&new[b]) {
            std::cmp::Ordering::Less => a += 1,
            std::cmp::Ordering::Greater => b += 1,
            std::cmp::Ordering::Equal => {
                out[b] = state[a];
                a += 1;
                b += 1;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(n: usize, spacing: f64, seed: u64) -> Vec<Vec3> {
        let mut rng = crate::factory::SplitMix64::new(seed);
        let mut rnd = || rng.next_f64();
        (0..n * n * n)
            .map(|k| {
                let (x, y, z) = (k % n, (k / n) % n, k / (n * n));
                Vec3::new(x as f64, y as f64, z as f64) * spacing + Vec3::new(rnd(), rnd(), rnd()) * 0.3 * spacing
            })
            .collect()
    }

    #[test]
    fn verlet_list_equals_brute_force_for_polydisperse_spheres() {
        let pos = lattice(8, 2.0e-3, 5);
        let radius: Vec<f64> = (0..pos.len()).map(|i| 0.6e-3 + 0.5e-3 * ((i * 7919) % 13) as f64 / 13.0).collect();
        let body: Vec<u32> = (0..pos.len() as u32).map(|i| i / 2).collect(); // pairs of spheres share a body
        let mut list = NeighborList::new(0.2e-3);
        list.rebuild(&pos, &radius, &body);
        let mut brute = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                if body[i] != body[j] && (pos[i] - pos[j]).norm() < radius[i] + radius[j] + 0.2e-3 {
                    brute.push([i as u32, j as u32]);
                }
            }
        }
        assert_eq!(list.pairs, brute);
        // 512 spheres make two blocks of 256; each block's pairs are those of its first spheres.
        assert_eq!(list.block, 256);
        assert_eq!(list.block_pairs.len(), 3);
        for b in 0..2 {
            let range = list.block_pairs[b] as usize..list.block_pairs[b + 1] as usize;
            assert!(list.pairs[range].iter().all(|p| p[0] as usize / 256 == b));
        }
        assert_eq!(list.block_pairs[2] as usize, brute.len());
        // The cross CSR lists exactly the straddling pairs, under their second sphere, in order.
        let straddling: Vec<usize> = (0..brute.len()).filter(|&k| brute[k][0] < 256 && brute[k][1] >= 256).collect();
        assert!(!straddling.is_empty() && straddling.len() < brute.len() / 2, "{} straddle", straddling.len());
        let mut listed = Vec::new();
        for s in 0..pos.len() {
            for &k in &list.cross[list.cross_start[s] as usize..list.cross_start[s + 1] as usize] {
                assert_eq!(brute[k as usize][1] as usize, s);
                listed.push(k as usize);
            }
        }
        listed.sort_unstable();
        assert_eq!(listed, straddling);
    }

    #[test]
    fn a_particle_far_away_leaves_the_list_exact_and_small() {
        // One sphere 90 m below a compact sample (a clump that fell off a plate): the grid goes
        // sparse, and the list is still exactly the brute-force one.
        let mut pos = lattice(8, 2.0e-3, 9);
        let radius = vec![0.9e-3; pos.len() + 2];
        pos.push(Vec3::new(0.86, 0.0, -93.0));
        pos.push(Vec3::new(0.86, 0.0, -93.0019)); // and its partner, touching
        let body: Vec<u32> = (0..pos.len() as u32).collect();
        let mut list = NeighborList::new(0.2e-3);
        list.rebuild(&pos, &radius, &body);
        let mut brute = Vec::new();
        for i in 0..pos.len() {
            for j in i + 1..pos.len() {
                if (pos[i] - pos[j]).norm() < radius[i] + radius[j] + 0.2e-3 {
                    brute.push([i as u32, j as u32]);
                }
            }
        }
        assert_eq!(list.pairs, brute);
        let grid = Grid::new(&pos, &radius, &body, 0.2e-3);
        assert!(matches!(grid.cells(), grid::Cells::Sparse { .. }), "a 93 m span must not allocate a dense grid");
        // A sphere in the bulk sees only its neighbourhood, not the whole sample.
        let mut near = 0;
        grid.for_each_near(&pos[200], |_| near += 1);
        assert!(near < 60, "{near} candidates");
    }

    #[test]
    fn state_survives_a_rebuild_for_pairs_still_listed() {
        let pos = vec![Vec3::zeros(), Vec3::new(2.05e-3, 0.0, 0.0), Vec3::new(10e-3, 0.0, 0.0)];
        let radius = vec![1e-3; 3];
        let body = vec![0, 1, 2];
        let mut list = NeighborList::new(0.2e-3);
        list.rebuild(&pos, &radius, &body);
        assert_eq!(list.pairs, vec![[0, 1]]);
        list.state[0].root_contact_radius = 42.0;
        let moved = vec![pos[0], pos[1], Vec3::new(4.1e-3, 0.0, 0.0)];
        assert!(list.needs_rebuild(&moved));
        list.rebuild(&moved, &radius, &body);
        assert_eq!(list.pairs, vec![[0, 1], [1, 2]]);
        assert_eq!(list.state[0].root_contact_radius, 42.0);
        assert_eq!(list.state[1], ContactState::default());
    }
}
