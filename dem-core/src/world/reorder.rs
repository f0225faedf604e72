//! Bodies reordered in memory along a space-filling curve, before a run and during it.
//!
//! The pair pass sums forces per block of consecutive spheres, and a pair whose spheres share a
//! block never travels through memory twice; the gathers hit the cache when neighbours in space
//! are neighbours in memory. A factory places bodies in random order, and a flowing bed mixes any
//! order it started with, so the world sorts its bodies along a Morton (Z-order) curve of their
//! positions when asked and again every [`DEFAULT_SORT_INTERVAL`] steps, at a neighbour-list
//! build, as LAMMPS and LIGGGHTS do (`atom_modify sort`). Every contact keeps its state
//! (tangential spring, JKR warm start, break-off overlap) through the relabelling, so sorting
//! changes no physics, only the order of sums (results agree to rounding with an unsorted run,
//! and bit for bit between runs and thread counts, since the sort depends on positions alone).

use super::World;

/// Steps between two sorts of a running world: LAMMPS' default for `atom_modify sort`. A sort is
/// a few permutations of the body, sphere and pair arrays, noise against 1000 steps; soil thrown
/// by the field trial's rotor mixes its order within that time (re-sorted, its steps took 7 % less,
/// README).
pub const DEFAULT_SORT_INTERVAL: u64 = 1000;

impl World {
    /// Reorders the bodies (and their spheres) along a Morton curve of their positions, so that
    /// bodies close in space are close in memory. Contacts with spheres and walls keep their
    /// state, and bodies keep their ids and tags, by which callers should follow them (see
    /// [`World::body_index`]). Returns, for each old body index, its new index.
    pub fn sort_spatially(&mut self) -> Vec<usize> {
        let order = self.morton_order();
        self.reorder(&order)
    }

    /// Sorts the running world every `steps` steps (0: never; default
    /// [`DEFAULT_SORT_INTERVAL`]), at the first neighbour-list build after that many steps.
    pub fn set_sort_interval(&mut self, steps: u64) {
        self.sort_interval = steps;
    }

    /// Whether the list build of this step should sort the bodies first.
    pub(super) fn sort_due(&self) -> bool {
        self.sort_interval > 0 && self.step >= self.sorted_at + self.sort_interval && self.bodies.len() > 1
    }

    /// Body indices in Morton order of their positions (ties by index).
    fn morton_order(&self) -> Vec<usize> {
        let n = self.bodies.len();
        if n == 0 {
            return Vec::new();
        }
        let b = &self.bodies;
        let (mut lo, mut hi) = (b.position[0], b.position[0]);
        for p in &b.position {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let span = (hi - lo).max().max(1e-300);
        // Interleave 21 bits per axis into a 63-bit key.
        let spread = |mut v: u64| {
            v &= 0x1f_ffff;
            v = (v | v << 32) & 0x1f_0000_0000_ffff;
            v = (v | v << 16) & 0x1f_0000_ff00_00ff;
            v = (v | v << 8) & 0x100f_00f0_0f00_f00f;
            v = (v | v << 4) & 0x10c3_0c30_c30c_30c3;
            (v | v << 2) & 0x1249_2492_4924_9249
        };
        let key = |p: &crate::math::Vec3| {
            let q = (p - lo) / span * 2_097_151.0;
            spread(q.x as u64) | spread(q.y as u64) << 1 | spread(q.z as u64) << 2
        };
        let mut keyed: Vec<(u64, usize)> = b.position.iter().map(key).zip(0..).collect();
        keyed.sort_unstable();
        keyed.into_iter().map(|(_, i)| i).collect()
    }

    /// Puts body `order[k]` at index k, with its spheres, its wall contacts and the contact
    /// state of its listed pairs; returns, for each old body index, its new index.
    fn reorder(&mut self, order: &[usize]) -> Vec<usize> {
        let n = order.len();
        self.bodies.permute(order);
        self.wall_contacts = order.iter().map(|&i| std::mem::take(&mut self.wall_contacts[i])).collect();
        let old = std::mem::take(&mut self.spheres);
        let old_start = std::mem::replace(&mut self.body_spheres, vec![0]);
        let mut new_sphere = vec![None; old.position.len()];
        for (new_b, &i) in order.iter().enumerate() {
            let range = old_start[i] as usize..old_start[i + 1] as usize;
            for (k, slot) in new_sphere[range.clone()].iter_mut().enumerate().map(|(d, v)| (range.start + d, v)) {
                let s = &mut self.spheres;
                *slot = Some(s.position.len() as u32);
                s.body.push(new_b as u32);
                s.offset.push(old.offset[k]);
                s.radius.push(old.radius[k]);
                s.material.push(old.material[k]);
                s.position.push(old.position[k]);
            }
            self.body_spheres.push(self.spheres.len() as u32);
        }
        self.mark_plain_chunks();
        self.renumber_sphere_contacts(&new_sphere);
        self.sorted_at = self.step;
        let mut new_index = vec![0; n];
        for (new_b, &i) in order.iter().enumerate() {
            new_index[i] = new_b;
        }
        new_index
    }
}
