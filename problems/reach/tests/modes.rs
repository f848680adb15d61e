//! Discrete modes: nearest-goal assignment, and modes that switch between solves as the arm
//! swings past the bisector of two goals.

mod common;

use mpc_core::{
    check_solve_arguments, CoreError, DiscreteModes, ModeLoop, ModeLoopSettings, ModeLoopStop,
    Problem, SolveReport, SolveStatus, Solver, SolverSettings,
};
use mpc_reach::{Limits, ReachConfig, ReachProblem, Weights};

/// Projected gradient with Armijo backtracking on the bounds only (the tests below leave the
/// state limits off), enough to drive `ModeLoop` on these small problems.
struct BoxGradient;

impl Solver for BoxGradient {
    fn name(&self) -> &'static str {
        "box-gradient"
    }

    fn solve<P: Problem>(
        &mut self,
        problem: &P,
        ws: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> Result<SolveReport, CoreError> {
        check_solve_arguments(problem, mu, settings)?;
        let set = problem.constraints();
        let m = mu.len();
        let (mut gradient, mut trial) = (vec![0.0; m], vec![0.0; m]);
        let mut report = SolveReport::new(SolveStatus::IterationLimit);
        let mut cost = problem.cost_gradient(ws, mu, &mut gradient);
        let mut step = 1.0;
        for _ in 0..settings.max_iterations {
            report.iterations += 1;
            loop {
                for ((t, x), g) in trial.iter_mut().zip(&*mu).zip(&gradient) {
                    *t = x - step * g;
                }
                set.project_onto_bounds(&mut trial);
                let moved: f64 = trial.iter().zip(&*mu).map(|(t, x)| (t - x).powi(2)).sum();
                if problem.cost(ws, &trial) <= cost - 1e-4 * moved / step || step < 1e-12 {
                    break;
                }
                step *= 0.5;
            }
            let moved = trial
                .iter()
                .zip(&*mu)
                .map(|(t, x)| (t - x).abs())
                .fold(0.0, f64::max);
            mu.copy_from_slice(&trial);
            cost = problem.cost_gradient(ws, mu, &mut gradient);
            step *= 2.0;
            report.optimality = moved / step;
            if moved / step < settings.tolerance {
                report.status = SolveStatus::Converged;
                break;
            }
        }
        report.cost = cost;
        report.max_violation = set.max_violation(mu);
        Ok(report)
    }
}

/// One link of 1 m; goal 0 at angle 0, goal 1 at angle `goal_angle` on the unit circle.
fn pendulum(goal_angle: f64, weights: Weights, input_max: f64) -> ReachProblem {
    let goals = vec![[1.0, 0.0], [goal_angle.cos(), goal_angle.sin()]];
    ReachConfig::new(vec![1.0], goals)
        .with_horizon(3)
        .with_dt(0.1)
        .with_weights(weights)
        .with_limits(Limits::uniform(
            1,
            [f64::NEG_INFINITY, f64::INFINITY],
            f64::INFINITY,
            input_max,
        ))
        .build()
        .unwrap()
}

#[test]
fn modes_are_the_nearest_goals() {
    let mut rng = common::rng(4);
    for _ in 0..200 {
        let problem = common::random_problem(&mut rng);
        let mut ws = problem.workspace();
        let (joints, m) = (problem.joints(), problem.dimension());
        let mu = common::random_vector(&mut rng, m, 10.0);
        let mut modes = vec![usize::MAX; problem.mode_count()];
        problem.modes_for(&mut ws, &mu, &mut modes);

        let (mut q, mut qd) = (vec![0.0; m], vec![0.0; m]);
        problem.predict(&mu, &mut q, &mut qd);
        for (mode, q) in modes.iter().zip(q.chunks_exact(joints)) {
            let p = problem.end_effector(q);
            let d = |g: &[f64; 2]| (p[0] - g[0]).hypot(p[1] - g[1]);
            let chosen = d(&problem.goals()[*mode]);
            for (w, g) in problem.goals().iter().enumerate() {
                assert!(chosen < d(g) || (chosen == d(g) && *mode <= w));
            }
        }
    }
}

#[test]
fn hand_checked_modes_and_ties() {
    // One link at rest; goals at angles 0 and π/2: the bisector is at π/4.
    let mut problem = pendulum(std::f64::consts::FRAC_PI_2, Weights::default(), 1.0);
    let mut ws = problem.workspace();
    let mut modes = [9; 3];
    for (angle, expected) in [
        (0.7, 0),
        (0.9, 1),
        (-0.5, 0),
        (2.0, 1),
        (std::f64::consts::PI + 0.8, 0),
    ] {
        problem.set_state(&[angle], &[0.0]).unwrap();
        problem.modes_for(&mut ws, &[0.0; 3], &mut modes);
        assert_eq!(modes, [expected; 3], "angle {angle}");
    }
    // Exact tie: the tip at (1, 0) is as far from (0, 1) as from (0, −1): the lower index wins.
    problem.set_goals(&[[0.0, 1.0], [0.0, -1.0]]).unwrap();
    problem.set_state(&[0.0], &[0.0]).unwrap();
    problem.modes_for(&mut ws, &[0.0; 3], &mut modes);
    assert_eq!(modes, [0; 3]);
    // Duplicate goals: the lower index again.
    problem
        .set_goals(&[[5.0, 5.0], [0.5, 0.0], [0.5, 0.0]])
        .unwrap();
    problem.modes_for(&mut ws, &[0.0; 3], &mut modes);
    assert_eq!(modes, [1; 3]);
    // Predicted motion: accelerating counter-clockwise carries the later steps past π/4.
    problem.set_goals(&[[1.0, 0.0], [0.0, 1.0]]).unwrap();
    problem.set_state(&[0.5], &[2.0]).unwrap();
    // Angles 0.7, 0.9, 1.1 with zero input; braking hard keeps them all below π/4.
    problem.modes_for(&mut ws, &[0.0; 3], &mut modes);
    assert_eq!(modes, [0, 1, 1]);
    problem.modes_for(&mut ws, &[-40.0; 3], &mut modes);
    assert_eq!(modes, [0, 0, 0]);
}

#[test]
fn the_mode_loop_switches_goal_when_the_solution_swings_past_the_bisector() {
    // At 0.5 rad, moving at 5 rad/s toward goal 1 (at 1.2 rad; the bisector is at 0.6 rad).
    // Inputs are expensive, so the solution hardly brakes and passes the bisector.
    let weights = Weights {
        goal: 1.0,
        velocity: 0.0,
        input: 1.0,
    };
    let mut problem = pendulum(1.2, weights, f64::INFINITY);
    problem.set_state(&[0.5], &[5.0]).unwrap();
    let mut ws = problem.workspace();
    // The warm start brakes hard, so its predicted tips all stay on goal 0's side.
    let mut mu = vec![-100.0; 3];
    let mut modes = [9; 3];
    problem.modes_for(&mut ws, &mu, &mut modes);
    assert_eq!(modes, [0, 0, 0]);

    let report = ModeLoop::new()
        .run(
            &mut problem,
            &mut ws,
            &mut BoxGradient,
            &mut mu,
            &SolverSettings::default().with_tolerance(1e-10),
            &ModeLoopSettings::default(),
        )
        .unwrap();
    assert_eq!(report.stop, ModeLoopStop::ModesStable);
    assert_eq!(report.outer_iterations, 2, "one solve per assignment");
    assert_eq!(report.solve.status, SolveStatus::Converged);
    assert_eq!(problem.modes(), &[1, 1, 1]);
}

#[test]
fn modes_switch_between_closed_loop_solves() {
    // At 0 rad moving at 3 rad/s, inputs limited to 0.5 rad/s²: the predicted angles are about
    // 0.3 i + 0.3 k after k closed-loop steps, whatever the solver does (±0.03 rad), and the
    // bisector between the goals at 0 and π/2 is at π/4.
    let mut problem = pendulum(std::f64::consts::FRAC_PI_2, Weights::default(), 0.5);
    problem.set_state(&[0.0], &[3.0]).unwrap();
    let mut ws = problem.workspace();
    let mut outer = ModeLoop::new();
    let mut mu = vec![0.0; 3];
    let (mut q, mut qd) = (vec![0.0; 3], vec![0.0; 3]);
    for expected in [[0, 0, 1], [0, 1, 1], [1, 1, 1]] {
        let report = outer
            .run(
                &mut problem,
                &mut ws,
                &mut BoxGradient,
                &mut mu,
                &SolverSettings::default().with_max_iterations(50),
                &ModeLoopSettings::default(),
            )
            .unwrap();
        assert!(report.solve.status.is_regular_stop());
        assert_eq!(problem.modes(), &expected);
        // Apply the first input: the plant is the prediction model.
        problem.predict(&mu, &mut q, &mut qd);
        problem.set_state(&q[..1], &qd[..1]).unwrap();
        problem.shift_warm_start(&mut mu);
    }
}
