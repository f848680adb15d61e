//! Evaluations and between-solve updates do not allocate (counted by a global allocator).
//!
//! This file holds a single test, so no other test allocates concurrently.

use mpc_core::{DenseMatrix, DiscreteModes, Problem};
use mpc_reach::{Limits, ReachConfig};
use mpc_test_problems::{allocations, CountingAllocator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn evaluations_do_not_allocate() {
    let mut problem = ReachConfig::new(vec![0.5, 0.4, 0.3], vec![[0.6, 0.3], [-0.2, 0.7]])
        .with_horizon(8)
        .with_limits(Limits::uniform(3, [-2.5, 2.5], 3.0, 20.0))
        .build()
        .unwrap();
    let mut ws = problem.workspace();
    let m = problem.dimension();
    let r = problem.gauss_newton().unwrap().residual_count();
    let mu: Vec<f64> = (0..m).map(|k| (k as f64 * 0.7).sin()).collect();
    let mut mu_shift = mu.clone();
    let (mut gradient, mut q, mut qd) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    let mut residuals = vec![0.0; r];
    let mut jacobian = DenseMatrix::zeros(r, m);
    let mut modes = vec![0; problem.mode_count()];
    let goals = [[0.1, 0.8], [0.7, 0.0]];

    let before = allocations();
    problem
        .set_state(&[0.1, 0.2, 0.3], &[0.5, -0.5, 0.0])
        .unwrap();
    problem.set_goals(&goals).unwrap();
    let mut sum = problem.cost(&mut ws, &mu);
    sum += problem.cost_gradient(&mut ws, &mu, &mut gradient);
    let terms = problem.cost_terms().unwrap();
    for term in 0..terms.term_count() {
        sum += terms.term_cost_gradient(&mut ws, term, &mu, &mut gradient);
    }
    problem
        .gauss_newton()
        .unwrap()
        .residuals(&mut ws, &mu, &mut residuals, &mut jacobian);
    problem.modes_for(&mut ws, &mu, &mut modes);
    problem.set_modes(&modes).unwrap();
    problem.predict(&mu, &mut q, &mut qd);
    problem.shift_warm_start(&mut mu_shift);
    let after = allocations();

    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "allocations during evaluation");
}
