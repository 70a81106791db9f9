//! Memory the kernel maps in ahead, many pages a call, instead of a page
//! fault a page.
//!
//! The tetrahedron arrays are reserved as zeroed room the allocator hands out
//! unmapped ([`crate::mesh::Mesh::reserve`]): each 4 KiB page is mapped on the
//! first write to it, by a fault. On the machine measured (a VM) a fault costs
//! about 3 µs, so that a million points' 6.75 million tetrahedra (216 MB of
//! rows, 55 k pages) spend 0.15–0.2 s in faults; `MADV_POPULATE_WRITE` (Linux
//! 5.14) maps a range in one call for about half that (see
//! docs/benchmarks.md). Where it is not available (another system, an older
//! kernel) nothing is done and the pages fault in as before: the contents are
//! the same either way.

/// Rows of a tetrahedron array mapped in by one call ([`populate`]): 1 MiB of
/// 16-byte rows, so that the pages mapped but not (yet) written stay below
/// 1 MiB an array.
pub(crate) const AHEAD_ROWS: usize = 1 << 16;

/// Ask the kernel to map the pages under `rows` now (writable, as a write
/// would), without changing a byte of them (so a shared borrow will do, and
/// other threads may be writing other rows of the pages). A hint: its failure
/// is ignored.
#[inline(never)]
pub(crate) fn populate<T>(rows: &[T]) {
    #[cfg(target_os = "linux")]
    {
        const PAGE: usize = 4096;
        let start = rows.as_ptr() as usize;
        let end = start + std::mem::size_of_val(rows);
        // Whole pages of the range: the first page may hold bytes before the
        // slice (another part of the same mapping), which populating leaves
        // as they are.
        let from = start & !(PAGE - 1);
        if end > from {
            // SAFETY: the range lies in pages of this process's mapping of the
            // slice's buffer; MADV_POPULATE_WRITE only maps pages in (a page
            // never written reads zero, as it did before), it writes no data.
            unsafe {
                libc::madvise(from as *mut libc::c_void, end - from, libc::MADV_POPULATE_WRITE);
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = rows;
}

/// Hand the memory freed so far back to the system: after a step that freed
/// large buffers (the parallel passes' arrays) and before the mesh grows to
/// its peak. The allocator keeps freed memory mapped for reuse, and buffers
/// freed in the middle of its heap stay resident; at 10⁶ points on two
/// threads the passes' keys and slot states are 16 MB of the peak otherwise.
/// Only glibc's allocator has the call; elsewhere nothing is done.
pub(crate) fn release_freed() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `malloc_trim` has no preconditions: it only returns whole free
    // pages of the allocator's heaps to the system.
    unsafe {
        libc::malloc_trim(0);
    }
}
