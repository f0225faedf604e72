//! A step's parallel passes: each thread takes its own share of the tasks, then what is left of
//! the others', and the end of a pass is awaited by polling.
//!
//! A step's passes (the opening pass, the pair pass and the gather) each split the bodies or
//! spheres into tasks in the same order. A thread's share is the same contiguous stretch of them
//! in every pass, by its index in the pool, so the state a thread wrote in one pass is in its own
//! core's cache in the next. Taken from one queue, each task went to whichever thread came
//! first, and the lines moved between the cores' caches at every pass (measured on the peer
//! benchmark on 2 threads, in alternation: shares ran 10 % faster at 5,000 spheres, 6 % at
//! 20,000 and 9 % at 80,000).
//!
//! A rayon pass ends with its caller waiting on a latch, and a thread that waits there for more
//! than a few tens of microseconds goes to sleep; on a virtual machine its core may then be
//! handed to another guest, and waking it took milliseconds (see [`crate::keep_awake`], which
//! keeps the other threads polling between passes). Here the caller takes tasks like any other
//! thread and then polls until the last task has ended. Which thread runs a task does not change
//! what the task computes, so the bits do not depend on the thread count.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runs `f` on every task on the current pool's threads (from outside a pool, on the global
/// pool's and the caller's), each with a scratch value from `init`: thread t of T first takes,
/// in order, the tasks of the t-th of T equal stretches of the list, then those left of the
/// next stretches. On one thread, in order on the caller's.
pub(super) fn for_each_task<T: Send, S>(tasks: Vec<T>, init: impl Fn() -> S + Sync, f: impl Fn(&mut S, T) + Sync) {
    let threads = rayon::current_num_threads();
    if threads <= 1 || tasks.len() <= 1 {
        let mut scratch = init();
        tasks.into_iter().for_each(|t| f(&mut scratch, t));
        return;
    }
    let n = tasks.len();
    // Each task in a slot of its own, taken once; `next[r]` is the next untaken task of share r.
    let slots: Vec<Mutex<Option<T>>> = tasks.into_iter().map(|t| Mutex::new(Some(t))).collect();
    let share = |r: usize| r * n / threads..(r + 1) * n / threads;
    let next: Vec<AtomicUsize> = (0..threads).map(|r| AtomicUsize::new(share(r).start)).collect();
    let ended = AtomicUsize::new(0);
    // Counts a task as ended however it ends, so that a panic in one reaches the scope's end
    // (which raises it here) instead of leaving the caller polling for ever.
    struct Ended<'a>(&'a AtomicUsize);
    impl Drop for Ended<'_> {
        fn drop(&mut self) {
            self.0.fetch_add(1, Ordering::AcqRel);
        }
    }
    let work = || {
        let mut scratch = None;
        let own = rayon::current_thread_index().unwrap_or(0) % threads;
        for r in (0..threads).map(|k| (own + k) % threads) {
            let end = share(r).end;
            loop {
                let i = next[r].fetch_add(1, Ordering::AcqRel);
                if i >= end {
                    break;
                }
                let task = slots[i].lock().unwrap_or_else(|e| e.into_inner()).take();
                let task = task.expect("each slot is claimed once, by the counter of its share");
                let _ended = Ended(&ended);
                f(scratch.get_or_insert_with(&init), task);
            }
        }
    };
    rayon::in_place_scope(|s| {
        for _ in 1..threads {
            s.spawn(|_| work());
        }
        work();
        while ended.load(Ordering::Acquire) < n {
            std::thread::yield_now();
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_task_runs_once_on_any_pool() {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let seen: Vec<AtomicUsize> = (0..100).map(|_| AtomicUsize::new(0)).collect();
            pool.install(|| {
                for_each_task(
                    (0..100).collect(),
                    || (),
                    |_, t: usize| {
                        seen[t].fetch_add(1, Ordering::Relaxed);
                    },
                )
            });
            assert!(seen.iter().all(|s| s.load(Ordering::Relaxed) == 1), "{threads} threads");
        }
    }

    #[test]
    fn from_outside_a_pool_the_global_pool_takes_tasks_too() {
        let seen: Vec<AtomicUsize> = (0..64).map(|_| AtomicUsize::new(0)).collect();
        let on_pool = AtomicUsize::new(0);
        for_each_task(
            (0..64).collect(),
            || (),
            |_, t: usize| {
                seen[t].fetch_add(1, Ordering::Relaxed);
                if rayon::current_thread_index().is_some() {
                    on_pool.fetch_add(1, Ordering::Relaxed);
                } else {
                    // The caller holds on until a pool thread has taken a task (or 2 s, for a
                    // global pool busy with other tests).
                    let t0 = std::time::Instant::now();
                    while on_pool.load(Ordering::Relaxed) == 0 && t0.elapsed().as_secs_f64() < 2.0 {
                        std::thread::sleep(std::time::Duration::from_millis(1));
                    }
                }
            },
        );
        assert!(seen.iter().all(|s| s.load(Ordering::Relaxed) == 1));
        if rayon::current_num_threads() > 1 {
            assert!(on_pool.load(Ordering::Relaxed) > 0, "the caller ran every task alone");
        }
    }

    #[test]
    fn a_panicking_task_reaches_the_caller() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            pool.install(|| {
                for_each_task(
                    (0..10).collect(),
                    || (),
                    |_, t: usize| {
                        if t == 7 {
                            panic!("task 7");
                        }
                    },
                )
            })
        }));
        assert!(r.is_err());
    }
}
