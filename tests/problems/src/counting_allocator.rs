//! A global allocator that counts the allocations of each thread, for the allocation tests of
//! every crate (a test binary installs it with `#[global_allocator]`).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

/// Forwards every call to the system allocator and counts `alloc` and `realloc` calls of the
/// calling thread ([`allocations`]), so that tests running in parallel do not see each other's.
///
/// # Example
/// ```
/// use mpc_test_problems::{allocations, CountingAllocator};
///
/// #[global_allocator]
/// static GLOBAL: CountingAllocator = CountingAllocator;
///
/// let before = allocations();
/// let v = vec![1.0_f64; 4];
/// assert_eq!(allocations() - before, 1);
/// # drop(v);
/// ```
pub struct CountingAllocator;

// SAFETY: every call is forwarded to the system allocator unchanged; the counter is a
// thread-local `Cell` that never allocates (`try_with`: nothing is counted while the thread's
// locals are being torn down).
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|count| count.set(count.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// Allocations (`alloc` and `realloc` calls) of the calling thread so far, when
/// [`CountingAllocator`] is the global allocator (0 otherwise).
pub fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}
