//! Algorithm 2's mode search (`DiscreteModes::modes_for`) takes the predicted positions of the
//! last evaluation when it was at the same µ of the same problem data: the modes must be those
//! the forward kinematics give, and a changed state or µ must not see stale positions.

use mpc_core::{DiscreteModes, Problem};
use mpc_tests::ppfc_cases::{kinds, random_case};

/// The modes at `mu` from a workspace that has never evaluated anything.
fn fresh_modes(problem: &ppfc::PpfcProblem, mu: &[f64]) -> Vec<usize> {
    let mut modes = vec![0; problem.mode_count()];
    problem.modes_for(&mut problem.workspace(), mu, &mut modes);
    modes
}

#[test]
fn cached_positions_give_the_modes_of_the_forward_kinematics() {
    for (seed, kind) in kinds().into_iter().enumerate() {
        let case = random_case(seed as u64, kind);
        let (mut problem, mu) = (case.problem, case.mu);
        let mut ws = problem.workspace();
        let mut gradient = vec![0.0; problem.dimension()];
        let mut modes = vec![0; problem.mode_count()];
        // After an evaluation at µ: the cached positions.
        problem.cost_gradient(&mut ws, &mu, &mut gradient);
        problem.modes_for(&mut ws, &mu, &mut modes);
        assert_eq!(modes, fresh_modes(&problem, &mu), "case {seed}");
        // Another µ: not the cached positions.
        let moved: Vec<f64> = mu.iter().map(|u| 0.5 * u).collect();
        problem.modes_for(&mut ws, &moved, &mut modes);
        assert_eq!(modes, fresh_modes(&problem, &moved), "case {seed}, moved µ");
        // Same µ, new state (the last stage of the prediction moves): not the cached ones.
        problem.cost(&mut ws, &mu);
        let n = problem.dof();
        let far = vec![0.3; n];
        problem
            .set_state(&far, &vec![0.0; n], &vec![0.0; n], 0)
            .unwrap();
        problem.modes_for(&mut ws, &mu, &mut modes);
        assert_eq!(modes, fresh_modes(&problem, &mu), "case {seed}, new state");
    }
}
