//! Wall-clock time per phase of the step, as LAMMPS and LIGGGHTS print theirs after each run
//! ("Pair", "Neigh", "Modify", "Other"): where a slow run spends its time, without a profiler.

use std::time::Instant;

/// Seconds spent in each phase of [`super::World::step`] since the world was made (the force
/// evaluation that prepares the first step included); [`PhaseTimes::since`] gives a stretch of
/// steps. Reading the clock costs some 20 ns, about eight times a step: noise next to a step of
/// even a hundred spheres.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PhaseTimes {
    /// The opening half kick, the drift and the placing of the spheres, s.
    pub integrate: f64,
    /// Neighbour-list builds (with the deletion of bodies that left the domain), s.
    pub neighbor: f64,
    /// The sphere–sphere pair pass, s.
    pub pairs: f64,
    /// The per-body gather: straddling pairs, wall contacts and the closing half kick, s.
    pub bodies: f64,
    /// Everything else: wall poses and far marks, wall-force sums, divergence checks, s.
    pub other: f64,
}

impl PhaseTimes {
    /// The sum of all phases, s.
    pub fn total(&self) -> f64 {
        self.integrate + self.neighbor + self.pairs + self.bodies + self.other
    }

    /// The phases as (name, seconds), in step order.
    pub fn phases(&self) -> [(&'static str, f64); 5] {
        [
            ("integrate", self.integrate),
            ("neighbor", self.neighbor),
            ("pairs", self.pairs),
            ("bodies", self.bodies),
            ("other", self.other),
        ]
    }

    /// The time from `since` to now into `phase`; returns now, the start of the next phase.
    #[inline]
    pub(super) fn lap(phase: &mut f64, since: Instant) -> Instant {
        let now = Instant::now();
        *phase += now.saturating_duration_since(since).as_secs_f64();
        now
    }

    /// The difference `self − earlier`, phase by phase (the times of the steps in between).
    pub fn since(&self, earlier: &PhaseTimes) -> PhaseTimes {
        PhaseTimes {
            integrate: self.integrate - earlier.integrate,
            neighbor: self.neighbor - earlier.neighbor,
            pairs: self.pairs - earlier.pairs,
            bodies: self.bodies - earlier.bodies,
            other: self.other - earlier.other,
        }
    }
}
