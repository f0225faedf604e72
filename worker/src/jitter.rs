//! Randomness for spreading retries and polls, so that a hundred workers started together by a
//! Slurm array do not knock on the server in lockstep.
//!
//! SplitMix64 (Steele, Lea & Flood 2014): statistical quality is ample for jitter, and a seed
//! makes tests reproducible. Production generators are seeded from a random UUID (the OS's
//! randomness, through `uuid`'s `getrandom`), so no extra dependency is needed.

use std::time::Duration;

/// A small random number generator.
#[derive(Debug, Clone)]
pub(crate) struct Rng(u64);

impl Rng {
    /// A generator seeded from the operating system's randomness.
    pub(crate) fn from_os() -> Rng {
        Rng(uuid::Uuid::new_v4().as_u64_pair().0)
    }

    /// A generator with a fixed seed (tests).
    #[cfg(test)]
    pub(crate) fn seeded(seed: u64) -> Rng {
        Rng(seed)
    }

    /// A uniform number in [0, 1).
    pub(crate) fn unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        // The top 53 bits fill an f64's mantissa exactly.
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    /// `d` scaled by a uniform factor in [1 − spread, 1 + spread).
    pub(crate) fn spread(&mut self, d: Duration, spread: f64) -> Duration {
        d.mul_f64(1.0 + spread * (2.0 * self.unit() - 1.0))
    }
}

/// The wait before polling again after an empty claim: `poll` ± 25 %.
pub(crate) const POLL_SPREAD: f64 = 0.25;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poll_waits_stay_within_a_quarter_of_the_period_and_vary() {
        let mut rng = Rng::seeded(7);
        let poll = Duration::from_secs(2);
        let waits: Vec<Duration> = (0..1000).map(|_| rng.spread(poll, POLL_SPREAD)).collect();
        assert!(waits.iter().all(|w| *w >= Duration::from_millis(1500) && *w < Duration::from_millis(2500)));
        let (min, max) = (waits.iter().min().unwrap(), waits.iter().max().unwrap());
        // 1000 uniform draws cover the 1 s wide range to within a few percent of its ends.
        assert!(*min < Duration::from_millis(1550) && *max > Duration::from_millis(2450), "{min:?}..{max:?}");
    }

    #[test]
    fn unit_draws_lie_in_the_half_open_unit_interval() {
        let mut rng = Rng::seeded(0);
        assert!((0..10_000).map(|_| rng.unit()).all(|u| (0.0..1.0).contains(&u)));
    }
}
