//! Output arrays that threads fill at once: touched first in parallel, then
//! written in disjoint ranges.

use rayon::prelude::*;

/// An output array that threads fill in disjoint ranges.
pub(crate) struct Scatter<'a, T> {
    ptr: *mut T,
    len: usize,
    _borrow: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: a `Scatter` only hands out the ranges its callers promise are
// disjoint ([`Scatter::range`]); writes through them from several threads are
// then to different elements, as with `split_at_mut`.
unsafe impl<T: Send> Sync for Scatter<'_, T> {}

impl<'a, T> Scatter<'a, T> {
    pub(crate) fn new(v: &'a mut [T]) -> Self {
        Scatter {
            ptr: v.as_mut_ptr(),
            len: v.len(),
            _borrow: std::marker::PhantomData,
        }
    }

    /// Elements `at..at + len`.
    ///
    /// # Safety
    /// No two ranges in use at once may overlap.
    #[allow(
        clippy::mut_from_ref,
        reason = "disjoint ranges of one exclusive borrow, as split_at_mut gives"
    )]
    pub(crate) unsafe fn range(&self, at: usize, len: usize) -> &mut [T] {
        assert!(at <= self.len && len <= self.len - at, "a range is outside its array");
        // SAFETY: in bounds (checked); not aliased, by the caller's promise.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(at), len) }
    }

    /// Element `i` ([`Scatter::range`] of one).
    ///
    /// # Safety
    /// As for [`Scatter::range`].
    #[allow(clippy::mut_from_ref, reason = "as for `range`")]
    pub(crate) unsafe fn at(&self, i: usize) -> &mut T {
        // SAFETY: the caller's promise, passed on.
        unsafe { &mut self.range(i, 1)[0] }
    }
}

/// `len` copies of `x`, written in stretches of 64 k elements by the threads of
/// the current pool, so that the fresh pages are touched here, each stretch front
/// to back, and not first by scattered writes (measured at 10⁶ Voronoi cells on
/// this project's machine: 0.6 s to fill and 1.5 s to scatter, against 4.0 s
/// scattering into untouched zeroed pages).
pub(crate) fn filled<T: Clone + Send + Sync>(len: usize, x: T) -> Vec<T> {
    let mut v = Vec::new();
    refill(&mut v, len, x);
    v
}

/// `v` made `len` copies of `x` as [`filled`] writes them, in its own
/// allocation where that is large enough (an array reset before each parallel
/// pass, whose pages are then not fresh again).
pub(crate) fn refill<T: Clone + Send + Sync>(v: &mut Vec<T>, len: usize, x: T) {
    v.clear();
    v.reserve(len);
    v.spare_capacity_mut()[..len].par_chunks_mut(1 << 16).for_each(|c| {
        for e in c {
            e.write(x.clone());
        }
    });
    // SAFETY: the first `len` elements were written just now.
    unsafe { v.set_len(len) };
}

/// `out[perm[v]] = value(v)` for every `v`, where `perm` is a permutation of
/// `0..perm.len()`: on the threads of `pool` (each element written once, the
/// pages touched in order first), or on this thread.
pub(crate) fn permuted<T, F>(perm: &[u32], pool: Option<&rayon::ThreadPool>, zero: T, value: F) -> Vec<T>
where
    T: Clone + Send + Sync,
    F: Fn(usize) -> T + Sync,
{
    let n = perm.len();
    debug_assert!({
        let mut seen = vec![false; n];
        perm.iter().all(|&i| !std::mem::replace(&mut seen[i as usize], true))
    });
    match pool {
        Some(pool) => pool.install(|| {
            let mut out = filled(n, zero);
            let to = Scatter::new(&mut out);
            perm.par_iter().enumerate().for_each(|(v, &i)| {
                // SAFETY: `perm` is a permutation, so no element is written twice.
                unsafe { *to.at(i as usize) = value(v) }
            });
            out
        }),
        None => {
            let mut out = vec![zero; n];
            for (v, &i) in perm.iter().enumerate() {
                out[i as usize] = value(v);
            }
            out
        }
    }
}
