//! Evaluation after workspace creation performs no heap allocation, checked
//! with a global allocator that counts this thread's allocations.

use mpc_kinematics::{Chain, PANDA_READY};
use mpc_test_problems::{allocations, CountingAllocator};
use nalgebra::{Isometry3, Vector3};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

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
