//! The pair pass: the contact force of every listed sphere pair, summed block by block.
//!
//! Spheres come in blocks of consecutive indices ([`crate::neighbor::block_size`]). One task per
//! block evaluates the pairs whose first sphere is in it, in list order, and adds each force to
//! both spheres' sums when the second sphere is in the block too. A pair that straddles two
//! blocks adds to its first sphere here and leaves a [`CrossOut`] record for its second, which the
//! body gather reads. Most pairs are inside one block (spheres are sorted along a space-filling
//! curve), so most forces go straight into sums that stay in a core's cache. Before this pass
//! every pair wrote a 64-byte record that both ends then read back, and on 80,000 spheres that
//! stream through main memory was what bound a step. Each sphere's sum is in a fixed order: its
//! in-block pairs in list order, then, in the gather, its straddling pairs in list order. That
//! order depends on the sphere count alone, so 1 and 2 threads give the same bits.
//!
//! Within a block, the pairs that may touch are gathered into a [`PairBatch`] and evaluated many
//! at a time in vector lanes; their forces are then added up in list order as before, with the
//! same bits. Measured on the peer benchmark (20,000 spheres, 1 and 2 threads), that ran at
//! 1.18–1.39 times the rate of the pass that evaluated one pair at a time.

use super::cross_out::{CrossOut, CrossOuts};
use super::isa::v3_twin;
use super::pair_batch::PairBatch;
use super::tasks::for_each_task;
use super::{PairOut, SphereAt, SphereKin};
use crate::contact::{ContactState, PairConstants};
use crate::math::Vec3;
use crate::neighbor::NeighborList;
use crate::prefetch::prefetch;
use std::sync::atomic::{AtomicBool, Ordering};

/// How many pairs ahead the pass asks for the second sphere's record: enough to cover a load from
/// main memory behind the force of the pairs in between, few enough that the line is still in
/// the first-level cache when its pair comes.
const PREFETCH_AHEAD: usize = 8;

/// Listed pairs screened per run before their candidates are pushed: enough that the pushes'
/// loop is long, few enough that the run's records are still in the first-level cache.
const SCREEN: usize = 64;

/// One sphere's sphere–sphere contact sums this step: a cache line, in the block that owns it.
#[derive(Debug, Clone, Copy, Default)]
#[repr(align(64))]
pub(super) struct SphereSum {
    /// Sum of the contact forces on the sphere, N.
    pub force: Vec3,
    /// Sum of their torques about the sphere's centre, N·m.
    pub torque: Vec3,
    /// Sum of the rolling-friction torque magnitudes μr·|F_n|·R, N·m, with R the distance from
    /// the body's centre of mass to each contact point (EDEM's type A).
    pub roll: f64,
}

/// One block's work: its first sphere, its pairs, and their states, records (empty unless every
/// touching pair's is kept), formed flags and places among the straddling pairs, and its spheres'
/// sums.
type Task<'a> =
    (usize, &'a [[u32; 2]], &'a mut [ContactState], &'a mut [PairOut], &'a mut [bool], &'a [u32], &'a mut [SphereSum]);

/// What one block's pairs read besides their own states: the block's first sphere, its pairs,
/// their places among the straddling pairs, and the straddling pairs' records.
#[derive(Clone, Copy)]
struct Block<'a> {
    base: usize,
    pairs: &'a [[u32; 2]],
    slots: &'a [u32],
    cross: &'a [CrossOut],
}

/// What the pass reads.
pub(super) struct PairPass<'a> {
    /// Each sphere's state, packed.
    pub kin: &'a [SphereKin],
    /// Each sphere's centre and radius.
    pub at: &'a [SphereAt],
    /// Each sphere's arm (centre less its body's centre of mass, m), for the spheres that are
    /// not plain.
    pub arm: &'a [Vec3],
    /// Pair constants, n×n by material.
    pub constants: &'a [Option<PairConstants>],
    /// Number of materials.
    pub nmat: usize,
    /// Time step, s.
    pub dt: f64,
    /// Overlap, as a fraction of the smaller radius, that raises `alarm`.
    pub limit: f64,
    /// Raised when a pair overlaps beyond `limit`.
    pub alarm: &'a AtomicBool,
    /// Write the record of every touching pair, not only of the straddling ones (for outputs that
    /// report contact forces).
    pub record_all: bool,
}

impl PairPass<'_> {
    /// Evaluates every listed pair, updating its contact state and formed flag, into `sums` (one
    /// per sphere), `cross` (one per straddling pair, in the order of [`NeighborList::cross`]) and,
    /// with `record_all`, `out` (one per listed pair). A pair touches this step, and has its
    /// records, when its contact has formed after the pass; a straddling pair that does not
    /// touch has a zero record ([`CrossOuts`]).
    pub fn run(&self, nl: &mut NeighborList, out: &mut Vec<PairOut>, cross: &mut CrossOuts, sums: &mut Vec<SphereSum>) {
        let n = self.kin.len();
        if self.record_all {
            out.resize(nl.pairs.len(), PairOut::default());
        } else {
            out.clear();
        }
        sums.resize(n, SphereSum::default());
        let NeighborList { pairs, state, formed, block, block_pairs, cross_slot, cross: straddling, builds, .. } = nl;
        assert_eq!(cross_slot.len(), pairs.len(), "a neighbour list used before it was built");
        let fresh = formed.len() != state.len();
        if fresh {
            // A list whose states were set from outside (the builds and renumberings keep both).
            *formed = state.iter().map(ContactState::formed).collect();
        }
        let cross = cross.for_build(straddling.len(), *builds, fresh);
        let block = *block;
        // Each block's pairs, states, records and sums: disjoint pieces, one task each.
        let (mut st, mut o, mut fo, mut su) = (&mut state[..], &mut out[..], &mut formed[..], &mut sums[..]);
        let mut tasks: Vec<Task<'_>> = Vec::with_capacity(block_pairs.len());
        for b in 0..block_pairs.len().saturating_sub(1) {
            let range = block_pairs[b] as usize..block_pairs[b + 1] as usize;
            let len = range.len();
            let (st_b, st_r) = std::mem::take(&mut st).split_at_mut(len);
            let (o_b, o_r) = std::mem::take(&mut o).split_at_mut(if self.record_all { len } else { 0 });
            let (fo_b, fo_r) = std::mem::take(&mut fo).split_at_mut(len);
            let spheres = block.min(su.len());
            let (su_b, su_r) = std::mem::take(&mut su).split_at_mut(spheres);
            (st, o, fo, su) = (st_r, o_r, fo_r, su_r);
            tasks.push((b * block, &pairs[range.clone()], st_b, o_b, fo_b, &cross_slot[range], su_b));
        }
        // The blocks in sphere order: each thread's share of them is then the spheres it placed
        // in the opening pass and gathers after, in its own cache, and a thread done early takes
        // what is left of the other's, a block at a time. (Sorted largest first, for balance, a
        // share's blocks lie all over the pile: that ran about 4 % slower at 5,000 spheres on 2
        // threads.)
        for_each_task(tasks, PairBatch::boxed, |batch, task| self.block(batch, cross, task));
    }

    v3_twin!(
        /// One block's pairs, from sphere `base`, into its sums (and records), with a batch that
        /// it leaves empty.
        block,
        block_v3,
        block_any,
        (batch: &mut PairBatch, cross: &[CrossOut], task: Task<'_>)
    );

    /// [`PairPass::block`], for either build.
    #[inline(always)]
    fn block_any(&self, batch: &mut PairBatch, cross: &[CrossOut], task: Task<'_>) {
        let (base, pairs, states, outs, formed, slots, sums) = task;
        let block = Block { base, pairs, slots, cross };
        sums.fill(SphereSum::default());
        // The constants of the batch's pairs.
        let mut batch_constants = usize::MAX;
        // The pairs that may touch, a run of the list at a time: whether a listed pair
        // touches is close to a coin toss, so a branch on it was mispredicted about as often
        // as taken. Each pair's index is written and the count advanced by the test instead,
        // and the pushes then run over the list of candidates.
        // Two runs in flight: while one run is screened, its candidates' records are asked for,
        // and the run before it is pushed, so that those loads have a run's work to arrive in.
        let mut candidates = [[0u32; SCREEN]; 2];
        let mut counts = [0usize; 2];
        let runs = pairs.len().div_ceil(SCREEN);
        for r in 0..=runs {
            if r < runs {
                let (run, end) = (r * SCREEN, ((r + 1) * SCREEN).min(pairs.len()));
                let cands = &mut candidates[r % 2];
                let mut count = 0;
                for k in run..end {
                    if let Some(ahead) = pairs.get(k + PREFETCH_AHEAD) {
                        // Its centre and radius: all a pair that is not touching reads.
                        prefetch(&self.at[ahead[1] as usize]);
                    }
                    let p = &pairs[k];
                    let (ai, aj) = (&self.at[p[0] as usize], &self.at[p[1] as usize]);
                    let d = ai.position - aj.position;
                    let (ri, rj) = (ai.radius, aj.radius);
                    // Written as the negation of "apart" so that a NaN distance is a candidate.
                    let apart = d.norm_squared() >= (ri + rj) * (ri + rj);
                    cands[count] = k as u32;
                    count += usize::from(formed[k] | !apart);
                }
                counts[r % 2] = count;
                for &k in &cands[..count] {
                    let j = pairs[k as usize][1] as usize;
                    prefetch(&self.kin[j]);
                }
            }
            if r == 0 {
                continue;
            }
            let prev = (r - 1) % 2;
            for &k in &candidates[prev][..counts[prev]] {
                let k = k as usize;
                let p = &pairs[k];
                let (i, j) = (p[0] as usize, p[1] as usize);
                let (ki, kj) = (&self.kin[i], &self.kin[j]);
                let ci = ki.material as usize * self.nmat + kj.material as usize;
                if self.constants[ci].is_none() {
                    continue;
                }
                if batch.is_full() || (ci != batch_constants && !batch.is_empty()) {
                    self.apply(batch, batch_constants, block, states, outs, formed, sums);
                }
                batch_constants = ci;
                let zero = Vec3::zeros();
                let oi = if ki.plain { &zero } else { &self.arm[i] };
                let oj = if kj.plain { &zero } else { &self.arm[j] };
                let (ai, aj) = (&self.at[i], &self.at[j]);
                batch.push(k, (ai, ki, oi), (aj, kj, oj), &(ai.position - aj.position), &states[k]);
            }
        }
        if !batch.is_empty() {
            self.apply(batch, batch_constants, block, states, outs, formed, sums);
        }
    }

    /// Evaluates the pairs of `batch` (constants `ci`; slots name pairs by their index into this
    /// block's `pairs`, `states`, `outs`, `formed` and places among the straddling pairs) and
    /// adds their forces, in slot order, to `sums` (the block's, from sphere `base`), then empties
    /// the batch.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn apply(
        &self,
        batch: &mut PairBatch,
        ci: usize,
        block: Block<'_>,
        states: &mut [ContactState],
        outs: &mut [PairOut],
        formed: &mut [bool],
        sums: &mut [SphereSum],
    ) {
        let Block { base, pairs, slots, cross } = block;
        let c = self.constants[ci].as_ref().expect("batched pairs have constants");
        if batch.evaluate(c, self.dt, self.limit) {
            self.alarm.store(true, Ordering::Relaxed);
        }
        let end = base + sums.len();
        for slot in 0..batch.len() {
            let k = batch.pair(slot);
            let result = batch.result(slot, c, &mut states[k], self.dt);
            formed[k] = result.is_some();
            let (i, j) = (pairs[k][0] as usize, pairs[k][1] as usize);
            let inside = j < end;
            let Some(r) = result else {
                if !inside {
                    cross[slots[k] as usize].clear(); // the gather adds every record up
                }
                continue;
            };
            let si = &mut sums[i - base];
            si.force += r.force;
            si.torque -= r.ti;
            si.roll += r.roll_i;
            if inside {
                let sj = &mut sums[j - base];
                sj.force -= r.force;
                sj.torque -= r.tj;
                sj.roll += r.roll_j;
            } else {
                cross[slots[k] as usize].set(&r.force, &r.tj, r.roll_j);
            }
            if self.record_all {
                outs[k] = PairOut { force: r.force, overlap: r.overlap };
            }
        }
        batch.clear();
    }
}
