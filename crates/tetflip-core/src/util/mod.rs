//! Small helpers: a seeded generator, a fast hasher, a k-d tree, output arrays that threads fill.

pub(crate) mod hash;
pub(crate) mod kdtree;
pub(crate) mod pages;
pub(crate) mod radix;
pub mod rng;
pub(crate) mod scatter;

/// A rayon pool of `threads` threads (at most 256: a parallel pass has at most 63
/// regions, and any count of 2 or more gives the same output), or `None` when
/// one thread is asked for, the work is too small (`worth` false), or the pool
/// cannot be built (then the caller runs on this thread).
pub(crate) fn thread_pool(threads: usize, worth: bool) -> Option<rayon::ThreadPool> {
    (threads > 1 && worth)
        .then(|| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads.min(256))
                .build()
                .ok()
        })
        .flatten()
}
