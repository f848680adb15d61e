//! Evaluation after workspace creation performs no heap allocation, checked
//! with a global allocator that counts this thread's allocations.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use mpc_kinematics::{Chain, PANDA_READY};
use nalgebra::{Isometry3, Vector3};

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

struct CountingAllocator;

// SAFETY: every call is forwarded unchanged to the system allocator; the
// counter is a const-initialised thread-local that itself never allocates.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|count| count.set(count.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|count| count.set(count.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn update_and_rate_derivative_do_not_allocate() {
    let chain = Chain::panda().with_tool(Isometry3::new(
        Vector3::new(0.0, 0.01, 0.1),
        Vector3::new(0.1, 0.0, 0.2),
    ));
    let mut ws = chain.workspace();
    let qdot = [0.3, -0.2, 0.1, 0.4, -0.5, 0.6, -0.7];
    let mut q = PANDA_READY;

    let before = allocations();
    for step in 0..1000 {
        q[step % 7] += 1e-3;
        chain.update(&q, &mut ws).unwrap();
        chain.jacobian_rate_derivative(&qdot, &mut ws).unwrap();
    }
    let after = allocations();

    assert_eq!(after - before, 0, "evaluation allocated");
    assert!(ws
        .linear_rate_derivative()
        .iter()
        .all(|value| value.is_finite()));
}
