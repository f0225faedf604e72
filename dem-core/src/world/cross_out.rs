//! What a straddling pair gives its second sphere, kept in the order the gather reads it.
//!
//! A pair whose spheres lie in two blocks is evaluated by its first sphere's block, and its second
//! sphere's share is summed by the gather, sphere by sphere, from the list of each sphere's
//! straddling pairs ([`crate::neighbor::NeighborList::cross`]). The records used to sit at their
//! pairs' places in the list, a record per listed pair: the gather then read them all over an
//! array of 64 bytes per listed pair, and at 20,000 spheres on one thread an eighth of its samples
//! waited on those loads. Here each record sits at its place in that list instead, so the gather
//! reads them in order from an array of the straddling pairs alone, and the pair pass's blocks
//! write them where they go. Blocks write disjoint records but not disjoint ranges, so the
//! numbers are atomics stored and loaded relaxed: plain moves on x86-64 and ARM, and the pass's
//! end orders them before the gather's loads. The same numbers, summed in the same order: the
//! same bits.

use crate::math::Vec3;
use std::sync::atomic::{AtomicU64, Ordering};

/// One straddling pair's share for its second sphere: a cache line.
#[derive(Debug, Default)]
#[repr(align(64))]
pub(super) struct CrossOut {
    /// Force on the first sphere, N (the second gets its negative).
    force: [AtomicU64; 3],
    /// Subtracted from the second sphere's torque sum, N·m: l·(n × F), with l its centre's
    /// distance to the contact point.
    torque: [AtomicU64; 3],
    /// Added to the second sphere's rolling-torque sum, N·m: μr·|F_n,elastic| times the distance
    /// from its body's centre of mass to the contact point.
    roll: AtomicU64,
}

impl CrossOut {
    /// Stores a pair's force, torque and rolling torque for its second sphere.
    #[inline(always)]
    pub fn set(&self, force: &Vec3, torque: &Vec3, roll: f64) {
        for c in 0..3 {
            self.force[c].store(force[c].to_bits(), Ordering::Relaxed);
            self.torque[c].store(torque[c].to_bits(), Ordering::Relaxed);
        }
        self.roll.store(roll.to_bits(), Ordering::Relaxed);
    }

    /// The force, torque and rolling torque stored.
    #[inline(always)]
    pub fn get(&self) -> (Vec3, Vec3, f64) {
        let at = |a: &[AtomicU64; 3]| Vec3::from_fn(|c, _| f64::from_bits(a[c].load(Ordering::Relaxed)));
        (at(&self.force), at(&self.torque), f64::from_bits(self.roll.load(Ordering::Relaxed)))
    }
}

/// Records for `n` straddling pairs in `out`, reusing what it holds (their numbers are stale until
/// the pair pass sets them).
pub(super) fn resize(out: &mut Vec<CrossOut>, n: usize) {
    if out.len() != n {
        out.resize_with(n, CrossOut::default);
    }
}
