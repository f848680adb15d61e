//! The Riccati interior point allocates nothing after its first solve of a size: a second solve
//! of a refilled QP with bounds and rows active; nor does the multiple-shooting SQP after its
//! construction, in solves and real-time iterations (a counting global allocator).

use mpc_core::SolverSettings;
use mpc_solvers::{
    MultipleShootingSqp, OcpQp, OcpQpDimensions, OcpQpIpm, OcpQpSolution, OcpQpStatus,
};
use mpc_test_problems::{allocations, CountingAllocator, ToGoal};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// A double integrator over 20 stages pushed from x_0 = (2, 0) towards the origin, |u| ≤ 0.5,
/// the position kept above `floor` by a row and the velocity bounded.
fn fill(qp: &mut OcpQp, floor: f64) {
    qp.initial_state_mut().copy_from_slice(&[2.0, 0.0]);
    for k in 0..=20 {
        let stage = qp.stage_mut(k);
        stage.q_matrix.copy_from_slice(&[1.0, 0.0, 0.0, 0.1]);
        if k < 20 {
            stage.r_matrix[0] = 0.01;
            stage.a_matrix.copy_from_slice(&[1.0, 0.0, 0.1, 1.0]);
            stage.b_matrix.copy_from_slice(&[0.005, 0.1]);
            (stage.u_lower[0], stage.u_upper[0]) = (-0.5, 0.5);
            stage.c_matrix.copy_from_slice(&[1.0, 0.0]);
            stage.g_lower[0] = floor;
        }
        if k > 0 {
            (stage.x_lower[1], stage.x_upper[1]) = (-0.6, 0.6);
        }
    }
}

#[test]
fn a_second_solve_does_not_allocate() {
    let dimensions = OcpQpDimensions::uniform(20, 2, 1, 1, 0);
    let mut qp = OcpQp::new(dimensions.clone()).expect("sizes");
    let mut ipm = OcpQpIpm::new(Default::default()).expect("valid settings");
    let mut solution = OcpQpSolution::new(&dimensions);
    fill(&mut qp, 0.5);
    let first = ipm.solve(&qp, &mut solution).expect("valid data");
    assert_eq!(first.status, OcpQpStatus::Solved, "{first:?}");
    fill(&mut qp, 0.8);
    let before = allocations();
    let second = ipm.solve(&qp, &mut solution).expect("valid data");
    let allocated = allocations() - before;
    assert_eq!(second.status, OcpQpStatus::Solved, "{second:?}");
    assert_eq!(allocated, 0, "the second solve allocated {allocated} times");
    // The input bounds are active, and a fresh solver gives the same solution.
    assert!(solution
        .input_bound_multipliers
        .iter()
        .any(|m| m.abs() > 1e-3));
    let mut fresh = OcpQpSolution::new(&dimensions);
    OcpQpIpm::new(Default::default())
        .expect("valid settings")
        .solve(&qp, &mut fresh)
        .expect("valid data");
    assert_eq!(fresh, solution);
}

#[test]
fn multiple_shooting_solves_and_real_time_iterations_do_not_allocate() {
    let model = ToGoal::new(15);
    let mut sqp = MultipleShootingSqp::new(&model).expect("sizes");
    sqp.set_guess(&model.chapter_guess(), None)
        .expect("fitting guess");
    let settings = SolverSettings::default();
    let before = allocations();
    let report = sqp
        .solve(&model, &[0.0; 3], &settings)
        .expect("valid set-up");
    sqp.shift();
    sqp.prepare(&model).expect("valid set-up");
    let feedback = sqp.feedback(&[0.05, 0.0, 0.0]).expect("valid set-up");
    let allocated = allocations() - before;
    assert!(report.status.is_converged(), "{report:?}");
    assert_eq!(feedback.iterations, 1, "{feedback:?}");
    assert_eq!(
        allocated, 0,
        "the solve and the RTI cycle allocated {allocated} times"
    );
}
