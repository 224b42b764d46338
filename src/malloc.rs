//! The allocator setting of the `bolus` executable (docs/performance.md, "Memory over a long
//! run").
//!
//! glibc maps a block of at least its mmap threshold with its own `mmap` and unmaps it when
//! freed, but by default the threshold is dynamic: freeing a mapped block raises it to that
//! block's size (up to 32 MiB). After the first checkpoint or output frame of a run, blocks of
//! a few MB are then carved from the heap, and the small long-lived allocations made while
//! they are live pin the heap above them: the resident size of a long run grows by about a
//! checkpoint's buffers per checkpoint. A fixed threshold turns the adjustment off, so every
//! large transient block returns to the system when freed. The step's node- and cell-sized
//! arrays are reused (`IbIntegrator`'s step buffers, the transfer's scratch pool), so mapping
//! the remaining large blocks afresh costs no step time.

/// The fixed mmap threshold (bytes): below every checkpoint, output and step buffer that
/// lives for a step or less, above the small allocations of the stencils and the pool's
/// bookkeeping.
pub const MMAP_THRESHOLD: usize = 64 * 1024;

/// Fixes glibc's mmap threshold at [`MMAP_THRESHOLD`] (turning its dynamic adjustment off),
/// unless the environment sets one itself (`GLIBC_TUNABLES` naming
/// `glibc.malloc.mmap_threshold`, which then stands). Call at the start of `main`, before any
/// other thread exists. Returns whether bolus set it (always `false` off glibc, where the
/// system allocator has no such adjustment).
pub fn fix_mmap_threshold() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        let tunables = std::env::var("GLIBC_TUNABLES").unwrap_or_default();
        if tunables.contains("glibc.malloc.mmap_threshold") {
            return false;
        }
        // SAFETY: mallopt only sets an allocator parameter; called before other threads
        // exist, so no allocation runs concurrently with it.
        unsafe { libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD as libc::c_int) == 1 }
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    {
        false
    }
}

/// Returns the allocator's free pages to the system (glibc's `malloc_trim(0)`: the heap's top
/// and every free page inside it). Called after each output step and checkpoint, whose
/// transient buffers leave free pages between live blocks. Does nothing off glibc.
pub fn release_free_pages() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only walks the allocator's own free lists under its lock.
    unsafe {
        libc::malloc_trim(0);
    }
}
