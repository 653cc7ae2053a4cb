//! Keeping freed memory in the process between training steps (glibc only).
//!
//! Every activation of the full-size network is a 74 MB tensor (32 × 64 × 8,999 f32),
//! allocated and freed again several times per step. glibc's `malloc` serves blocks
//! above its mmap threshold (at most 32 MiB) with a fresh `mmap` and gives them back
//! with `munmap` on free, so every step faults in and zeroes some 2 million pages
//! again: measured on the 2-core machine, a third of the step is the kernel's page
//! fault path (`clear_page_erms`, memcg accounting). Serving those blocks from the heap
//! and never trimming it below 2 GiB (the step's peak is ≈ 1.3 GB) keeps the pages
//! mapped, which took about a third off the step when it was measured (the step
//! benchmark, `train/benches/step.rs`, with `MOORFARM_BENCH_GLIBC_MMAP=1` for glibc's
//! default). jemalloc and mimalloc as global allocators did less: they still return
//! the pages of huge blocks.
//!
//! The setting is process-wide and stays: [`TrainingHeap::enter`] makes it when a
//! training starts, and hands the heap's free pages back to the system when the
//! training ends (the coordinator is a long-lived process).
//!
//! It covers glibc's main arena only. A thread other than the main one allocates from
//! an arena of its own, made of 64 MiB heaps that glibc maps and unmaps as they fill
//! and empty: a training on such a thread (the coordinator's, a cross-validation fold)
//! faults its pages in again every step (≈ 16× the page faults of the main thread and a
//! markedly slower step; `… --bench step -- N thread` with `MOORFARM_BENCH_ARENAS=1`
//! shows it). [`one_arena`], called by a binary before it starts
//! any thread, keeps every thread on the main arena (the `train` binary and the
//! coordinator's training processes, `coordinator train-run`, do; the coordinator's
//! server does not: there one arena slows the worker protocol under load, which is why its trainings run in a process of their own).

/// Largest heap top glibc keeps without trimming [bytes] (the C `int` maximum).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
const TRIM_THRESHOLD_BYTES: libc::c_int = libc::c_int::MAX;

/// Serve large blocks from the heap and keep freed pages mapped (no-op off glibc).
#[allow(unsafe_code)]
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only changes malloc parameters; glibc takes the arena locks,
    // so it may be called at any time from any thread. Blocks already mmapped are
    // still freed with munmap (glibc records how each block was allocated).
    unsafe {
        libc::mallopt(libc::M_MMAP_MAX, 0);
        libc::mallopt(libc::M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES);
    }
}

/// Every thread allocates from glibc's main arena, where [`keep_freed_memory`] holds
/// (no-op off glibc). Call it at the start of `main`, before any thread exists: a
/// thread keeps the arena it first allocated from. Small blocks still come from each
/// thread's cache without a lock; a large one takes the arena's lock, a cost far below
/// the page faults it saves.
#[allow(unsafe_code)]
pub fn one_arena() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only changes malloc parameters and takes the arena locks.
    unsafe {
        libc::mallopt(libc::M_ARENA_MAX, 1);
    }
}

/// Give the heap's free pages back to the system (no-op off glibc).
#[allow(unsafe_code)]
pub fn release_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `malloc_trim` only releases free memory and takes the arena locks.
    unsafe {
        libc::malloc_trim(0);
    }
}

/// Held while a training runs: created with the settings above, releases the heap's
/// free pages when dropped.
#[derive(Debug)]
pub struct TrainingHeap(());

impl TrainingHeap {
    /// Applies [`keep_freed_memory`] for the training to come.
    #[must_use]
    pub fn enter() -> Self {
        keep_freed_memory();
        Self(())
    }
}

impl Drop for TrainingHeap {
    fn drop(&mut self) {
        release_freed_memory();
    }
}
