//! glibc malloc settings for training processes: keep freed memory in the process.
//!
//! By default glibc serves a block above its mmap threshold (128 KiB at first, raised on the
//! fly) with its own `mmap` and unmaps it when freed, and returns the heap's free top to the
//! kernel once it exceeds the trim threshold. A training step allocates and frees the same large
//! tensors every step, so each step can page-fault them in again: in a profile of the critic's
//! benchmark (`cargo bench -p eda-critic`, one thread) the kernel's page-fault and unmap paths
//! took about a fifth of the samples. Serving every block below 32 MiB (glibc's largest allowed
//! threshold) from the heap and trimming only beyond 512 MiB keeps those pages mapped. The cost:
//! a process holds on to up to that much freed heap until it exits. Measured in
//! docs/performance.md ("Keeping freed memory").

/// glibc's largest accepted `M_MMAP_THRESHOLD` on 64-bit targets (half its arena heap size).
const MMAP_THRESHOLD: i32 = 32 << 20;

/// Free heap top kept before glibc returns it to the kernel: 512 MiB, so in practice never.
const TRIM_THRESHOLD: i32 = 512 << 20;

/// Applies the settings to this process; call it first thing in `main`. Returns whether the
/// allocator took both (glibc refuses a threshold beyond its limits and keeps its own); elsewhere
/// than glibc it does nothing and returns false.
pub fn retain_freed_memory() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes the allocator's parameters, under the allocator's own lock.
    unsafe {
        let mmap = libc::mallopt(libc::M_MMAP_THRESHOLD, MMAP_THRESHOLD);
        let trim = libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD);
        mmap == 1 && trim == 1
    }
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    false
}

#[cfg(test)]
mod tests {
    /// glibc accepts both values (it silently keeps its defaults for a refused one, as it did
    /// for a 256 MiB mmap threshold, which is above its limit).
    #[test]
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    fn glibc_accepts_the_thresholds() {
        assert!(super::retain_freed_memory());
    }
}
