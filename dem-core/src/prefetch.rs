//! A hint to the CPU to start loading a cache line before it is needed.
//!
//! The pair pass reads the second sphere of each pair at an index the hardware prefetcher cannot
//! guess; on 80,000 spheres four in ten of the pass's samples sat on that one load. Asking for the
//! record a few pairs ahead lets the wait overlap the force of the pairs in between.

/// Starts loading the cache line that holds `*r` into every level of cache, without waiting for
/// it: no architectural effect, never a fault, a no-op on targets without the instruction.
#[inline(always)]
pub fn prefetch<T>(r: &T) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        // SAFETY: a prefetch only hints the cache; `r` is a valid reference in any case. One of the
        // workspace's three unsafe blocks (with the vectorised contact batch and the passes'
        // x86-64-v3 twins); it denies unsafe code elsewhere.
        #[allow(unsafe_code)]
        unsafe {
            _mm_prefetch::<_MM_HINT_T0>((r as *const T).cast::<i8>())
        };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = r;
}
