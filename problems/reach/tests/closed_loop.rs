//! The example's closed loop with every solver of mpc-solvers: the arm swings past the bisector,
//! the modes switch from goal 0 to goal 1, the state limits hold and the arm reaches goal 1.

use mpc_core::{
    DiscreteModes, ModeLoop, ModeLoopSettings, Problem, RecedingHorizon, SolverSettings,
};
use mpc_reach::{Limits, ReachConfig, ReachProblem, Weights};
use mpc_solvers::{AnySolver, SolverKind};

/// Three links swinging past the bisector of two goals, from (q₀, q̇₀) = ((0.2, 0.6, 0.3),
/// (2.5, 0.5, 0)) rad, rad/s.
fn swinging_arm() -> ReachProblem {
    let mut problem = ReachConfig::new(vec![0.5, 0.4, 0.3], vec![[0.75, 0.8], [-0.8, 0.6]])
        .with_horizon(10)
        .with_dt(0.05)
        .with_weights(Weights {
            goal: 10.0,
            velocity: 0.05,
            input: 0.001,
        })
        .with_limits(Limits::uniform(3, [-2.8, 2.8], 3.0, 8.0))
        .build()
        .unwrap();
    problem
        .set_state(&[0.2, 0.6, 0.3], &[2.5, 0.5, 0.0])
        .unwrap();
    problem
}

#[test]
fn every_solver_reaches_the_goal_it_swings_toward() {
    for kind in SolverKind::ALL {
        let mut problem = swinging_arm();
        let m = problem.dimension();
        let mut ws = problem.workspace();
        let mut solver = AnySolver::new(kind);
        let mut outer = ModeLoop::new();
        let settings = SolverSettings::default().with_tolerance(1e-6);
        let (mut mu, mut q, mut qd) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let mut first_modes = None;
        for step in 0..40 {
            let report = outer
                .run(
                    &mut problem,
                    &mut ws,
                    &mut solver,
                    &mut mu,
                    &settings,
                    &ModeLoopSettings::default(),
                )
                .unwrap();
            assert!(
                report.solve.status.is_regular_stop(),
                "{kind}, step {step}: {report:?}"
            );
            assert!(
                problem.constraints().is_feasible(&mu, 1e-6),
                "{kind}, step {step}"
            );
            first_modes.get_or_insert_with(|| problem.modes().to_vec());
            problem.predict(&mu, &mut q, &mut qd);
            problem.set_state(&q[..3], &qd[..3]).unwrap();
            problem.shift_warm_start(&mut mu);
        }
        let first_modes = first_modes.unwrap();
        assert_eq!(first_modes[0], 0, "{kind}: the first step starts on goal 0");
        assert_eq!(problem.modes(), &[1; 10], "{kind}: ends on goal 1");
        let tip = problem.end_effector(problem.position());
        let distance = (tip[0] + 0.8).hypot(tip[1] - 0.6);
        assert!(distance < 1e-3, "{kind}: {distance} m from goal 1");
    }
}

#[test]
fn the_receding_horizon_runner_drives_the_same_closed_loop() {
    // The loop above written with the runner: shift, mode loop, solve, apply u₁ (here the
    // prediction of the applied solution gives the next state).
    let mut problem = swinging_arm();
    let m = problem.dimension();
    let mut ws = problem.workspace();
    let settings = SolverSettings::default().with_tolerance(1e-6);
    let mut runner = RecedingHorizon::new(AnySolver::new(SolverKind::PgSqp), settings);
    let (mut q, mut qd) = (vec![0.0; m], vec![0.0; m]);
    for step in 0..40 {
        let cycle = runner.step_with_modes(&mut problem, &mut ws).unwrap();
        assert!(!cycle.fell_back, "step {step}: {cycle:?}");
        assert_eq!(runner.input(), &runner.solution()[..3]);
        problem.predict(runner.solution(), &mut q, &mut qd);
        problem.set_state(&q[..3], &qd[..3]).unwrap();
    }
    let statistics = runner.statistics();
    assert_eq!((statistics.cycles, statistics.fallbacks), (40, 0));
    assert!(statistics.iterations >= 40 && statistics.max_solve_time > std::time::Duration::ZERO);
    assert_eq!(problem.modes(), &[1; 10], "ends on goal 1");
    let tip = problem.end_effector(problem.position());
    let distance = (tip[0] + 0.8).hypot(tip[1] - 0.6);
    assert!(distance < 1e-3, "{distance} m from goal 1");
}
