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

    /// Stores zeros: the pair does not touch.
    #[inline(always)]
    pub fn clear(&self) {
        self.set(&Vec3::zeros(), &Vec3::zeros(), 0.0);
    }

    /// The force, torque and rolling torque stored.
    #[inline(always)]
    pub fn get(&self) -> (Vec3, Vec3, f64) {
        let at = |a: &[AtomicU64; 3]| Vec3::from_fn(|c, _| f64::from_bits(a[c].load(Ordering::Relaxed)));
        (at(&self.force), at(&self.torque), f64::from_bits(self.roll.load(Ordering::Relaxed)))
    }
}

/// The straddling pairs' records of the current list build. A pair whose contact has not formed
/// has a zero record: the pair pass writes zeros for a straddling pair that was a candidate and
/// does not touch, and every record is zeroed when the list is built again (a place then names
/// another pair). The gather can then add up every record of a sphere without asking whether its
/// pair touches: it reads neither the pair's index nor its formed byte, a load at an index it
/// cannot guess, and takes no branch that goes either way about as often. Adding a zero record
/// leaves the sums' bits as they were (x − 0 = x, also for x = −0; the rolling sums are never −0).
#[derive(Debug, Default)]
pub(super) struct CrossOuts {
    records: Vec<CrossOut>,
    /// The list build they are for (`None`: none yet).
    build: Option<u64>,
}

impl CrossOuts {
    /// The records for the `n` straddling pairs of list build `build`: all zero if the list was
    /// built again since the last call (or `fresh`: its formed bytes were made again from outside),
    /// as the last pass left them otherwise.
    pub fn for_build(&mut self, n: usize, build: u64, fresh: bool) -> &[CrossOut] {
        if fresh || self.build != Some(build) || self.records.len() != n {
            self.records.clear();
            self.records.resize_with(n, CrossOut::default);
            self.build = Some(build);
        }
        &self.records
    }

    /// The records as the last pair pass left them.
    pub fn records(&self) -> &[CrossOut] {
        &self.records
    }
}
