//! Keeping the pool's threads awake through a run of steps.
//!
//! A step is a handful of parallel passes with short serial stretches between them. A rayon
//! worker that finds no work for a few tens of microseconds goes to sleep, and on a virtual
//! machine a sleeping thread's core may be handed to another guest: waking it then took
//! milliseconds. On the 2-core development machine, two threads stepping the peer benchmark ran
//! only 1.0–1.2 times as fast as one while two processes each kept their full speed, and a pair
//! of threads meeting at a futex barrier after every 1 ms pass took 6 ms a pass (1.4 ms with a
//! spinning barrier). MPI ranks, as LIGGGHTS runs, poll instead of sleeping.
//!
//! [`keep_awake`] runs a closure with every other thread of the current pool held in a polling
//! loop that takes the pool's work as it comes (`rayon::yield_now`) and otherwise yields its core
//! to whatever else is runnable. Which thread runs a task does not change what it computes, so
//! the bits of a run do not depend on it.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How long a run waits for the pool's other threads to start polling: a sleeping thread's wake,
/// even a slow one, is well within it, and a run of steps takes far longer.
const START_WAIT: Duration = Duration::from_millis(20);

/// Runs `f` with the other threads of the current rayon pool polling for its parallel work
/// instead of sleeping between passes. On a pool of one thread, or called from outside a pool
/// (its tasks then wait for the pool's threads as they would anyway), just runs `f`.
pub fn keep_awake<R>(f: impl FnOnce() -> R) -> R {
    let threads = rayon::current_num_threads();
    if threads <= 1 || rayon::current_thread_index().is_none() {
        return f();
    }
    let done = AtomicBool::new(false);
    let started = AtomicUsize::new(0);
    rayon::in_place_scope(|s| {
        for _ in 1..threads {
            s.spawn(|_| {
                started.fetch_add(1, Ordering::AcqRel);
                while !done.load(Ordering::Acquire) {
                    if !matches!(rayon::yield_now(), Some(rayon::Yield::Executed)) {
                        std::thread::yield_now();
                    }
                }
            });
        }
        // The pollers are on this thread's queue until the others take them; `f`'s joins could
        // otherwise run one here, and it would poll until `f` ends: never. A thread busy with
        // other work of the pool (another run on it) may not come for a long time: then `f`
        // runs without the pollers, and any that starts later stops at once.
        let asked = Instant::now();
        while started.load(Ordering::Acquire) < threads - 1 {
            if asked.elapsed() > START_WAIT {
                done.store(true, Ordering::Release);
                break;
            }
            std::thread::yield_now();
        }
        // Set on the way out, panic or not, so that the scope's end finds the pollers stopped.
        struct Done<'a>(&'a AtomicBool);
        impl Drop for Done<'_> {
            fn drop(&mut self) {
                self.0.store(true, Ordering::Release);
            }
        }
        let _done = Done(&done);
        f()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn the_closure_runs_once_and_its_parallel_work_is_done() {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let calls = AtomicUsize::new(0);
            let sum: u64 = pool.install(|| {
                keep_awake(|| {
                    calls.fetch_add(1, Ordering::Relaxed);
                    (0..100_000u64).into_par_iter().map(|i| i * i).sum()
                })
            });
            assert_eq!(calls.load(Ordering::Relaxed), 1);
            assert_eq!(sum, (0..100_000u64).map(|i| i * i).sum::<u64>(), "{threads} threads");
        }
    }

    #[test]
    fn a_panic_in_the_closure_stops_the_pollers_and_reaches_the_caller() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let r =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| pool.install(|| keep_awake(|| panic!("inside")))));
        assert!(r.is_err());
        // The pool still works: no poller was left running.
        assert_eq!(pool.install(|| (0..10).into_par_iter().sum::<i32>()), 45);
    }

    #[test]
    fn a_pool_busy_with_another_run_does_not_hold_the_closure_up() {
        // Two runs on a pool of two threads, at once: each finds the other thread busy.
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let (a, b) = pool.install(|| {
            rayon::join(
                || keep_awake(|| (0..1000u64).into_par_iter().sum::<u64>()),
                || keep_awake(|| (0..1000u64).into_par_iter().sum::<u64>()),
            )
        });
        assert_eq!((a, b), (499_500, 499_500));
    }

    #[test]
    fn outside_a_pool_the_closure_just_runs() {
        assert_eq!(keep_awake(|| (0..10).into_par_iter().sum::<i32>()), 45);
    }
}
