//! Exponential backoff with jitter for transient HTTP errors (connection refused or reset,
//! timeouts, 5xx, 429).
//!
//! The nominal wait starts at 0.5 s and doubles after each failure up to 30 s; the actual wait is
//! drawn uniformly from the upper half of the nominal one ("equal jitter"), so workers that failed
//! together spread out while none waits longer than the cap or hammers with near-zero waits.

use crate::jitter::Rng;
use std::time::Duration;

/// The first nominal wait: short, since most transient errors (a server restart, a dropped
/// connection) clear within a second.
pub(crate) const START: Duration = Duration::from_millis(500);
/// Growth of the nominal wait per failure.
pub(crate) const FACTOR: f64 = 2.0;
/// The longest wait: a restarted server is noticed within half a minute.
pub(crate) const CAP: Duration = Duration::from_secs(30);

/// The waits between retries of one request.
#[derive(Debug, Clone)]
pub(crate) struct Backoff {
    nominal: Duration,
    rng: Rng,
}

impl Backoff {
    /// A fresh schedule, jittered from the operating system's randomness.
    pub(crate) fn new() -> Backoff {
        Backoff::with_rng(Rng::from_os())
    }

    /// A fresh schedule drawing its jitter from `rng`.
    pub(crate) fn with_rng(rng: Rng) -> Backoff {
        Backoff { nominal: START, rng }
    }

    /// The next wait, in (nominal / 2, nominal]; the nominal wait then grows.
    pub(crate) fn next_wait(&mut self) -> Duration {
        let nominal = self.nominal;
        self.nominal = nominal.mul_f64(FACTOR).min(CAP);
        nominal.mul_f64(1.0 - 0.5 * self.rng.unit())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nominal(k: i32) -> Duration {
        START.mul_f64(FACTOR.powi(k)).min(CAP)
    }

    #[test]
    fn waits_double_from_half_a_second_and_stay_in_the_upper_half_of_the_nominal_wait() {
        let mut b = Backoff::with_rng(Rng::seeded(3));
        for k in 0..8 {
            let w = b.next_wait();
            let n = nominal(k);
            assert!(w > n / 2 && w <= n, "wait {k}: {w:?} not in ({:?}, {n:?}]", n / 2);
        }
        assert_eq!(nominal(0), Duration::from_millis(500));
        assert_eq!(nominal(3), Duration::from_secs(4));
    }

    #[test]
    fn waits_are_capped_at_thirty_seconds() {
        let mut b = Backoff::with_rng(Rng::seeded(11));
        let waits: Vec<Duration> = (0..40).map(|_| b.next_wait()).collect();
        assert!(waits.iter().all(|w| *w <= CAP));
        // From the 7th failure on (0.5 s · 2⁶ = 32 s) the nominal wait is the cap.
        assert!(waits[7..].iter().all(|w| *w > CAP / 2));
    }

    #[test]
    fn jitter_differs_between_workers() {
        let mut a = Backoff::with_rng(Rng::seeded(1));
        let mut b = Backoff::with_rng(Rng::seeded(2));
        let (wa, wb): (Vec<_>, Vec<_>) = (0..5).map(|_| (a.next_wait(), b.next_wait())).unzip();
        assert_ne!(wa, wb);
    }
}
