//! One OCP solved from a state on the path, with every solver through Algorithm 2.

use std::sync::Arc;

use mpc_core::{ModeLoop, ModeLoopSettings, Problem, Solver, SolverSettings};
use mpc_kinematics::{Chain, PANDA_READY};
use mpc_solvers::{ClarabelSqp, ClarabelSqpSettings, CurvatureSource, PgSqp, QpForm};
use nalgebra::{Isometry3, Vector3};
use ppfc::{DesiredPath, PpfcParameters, PpfcProblem};

fn problem_on_a_line() -> (PpfcProblem, Vector3<f64>) {
    let chain = Chain::panda().with_tool(Isometry3::translation(0.0, 0.0, 0.1));
    let mut ws = chain.workspace();
    chain.update(&PANDA_READY, &mut ws).unwrap();
    let start = *ws.position();
    let normal = ws.tool_axis();
    let direction = Vector3::y();
    let points = (0..160)
        .map(|k| start + direction * (2.5e-4 * k as f64))
        .collect();
    let path = Arc::new(DesiredPath::new(points, vec![normal; 160]).unwrap());
    let mut problem = PpfcProblem::new(chain, path, PpfcParameters::default()).unwrap();
    problem
        .set_state(&PANDA_READY, &[0.0; 7], &[0.0; 7], 0)
        .unwrap();
    (problem, direction)
}

fn solve<S: Solver>(solver: &mut S) -> (Vec<f64>, f64, PpfcProblem) {
    let (mut problem, _) = problem_on_a_line();
    let mut ws = problem.workspace();
    let mut mu = vec![0.0; problem.dimension()];
    let settings = SolverSettings::default().with_tolerance(1e-9);
    let report = ModeLoop::new()
        .run(
            &mut problem,
            &mut ws,
            solver,
            &mut mu,
            &settings,
            &ModeLoopSettings::default(),
        )
        .unwrap();
    assert!(report.solve.status.is_converged(), "{report:?}");
    assert!(report.solve.max_violation <= 1e-9);
    (mu, report.solve.cost, problem)
}

#[test]
fn every_solver_finds_the_same_optimum_heading_along_the_path() {
    let (mu_pg, cost_pg, problem) = solve(&mut PgSqp::new());
    let (mu_cl, cost_cl, _) = solve(&mut ClarabelSqp::new());
    let shift = -mpc_core::GaussNewton::cost_offset(&problem);
    assert!(
        ((cost_pg + shift) - (cost_cl + shift)).abs() <= 1e-6 * (cost_pg + shift),
        "pg-sqp {cost_pg} vs clarabel-sqp {cost_cl}"
    );
    let gap = mu_pg
        .iter()
        .zip(&mu_cl)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(gap < 1e-4, "solutions differ by {gap}");

    // The predicted tool motion heads along the path (+y) and speeds up towards ṗ_d.
    let (_, direction) = problem_on_a_line();
    let mut ws = problem.workspace();
    let mut positions = vec![Vector3::zeros(); problem.horizon()];
    problem.predicted_tool_positions(&mut ws, &mu_pg, &mut positions);
    let start = problem.path().points()[0];
    let dt = problem.parameters().dt;
    let mut previous_progress = 0.0;
    for (i, p) in positions.iter().enumerate() {
        let progress = direction.dot(&(p - start));
        assert!(progress > previous_progress, "stage {i} does not advance");
        let lateral = (p - start - direction * progress).norm();
        assert!(lateral < 1e-6, "stage {i} leaves the path by {lateral} m");
        previous_progress = progress;
    }
    let last_speed = direction.dot(&(positions[7] - positions[6])) / dt;
    assert!(
        last_speed > 0.0 && last_speed < 6.0e-3,
        "speed {last_speed}"
    );
}

/// Clarabel-SQP's QP forms and unconstrained steps change how each subproblem is solved, not its
/// solution: the same SQP iterations to the same optimum.
#[test]
fn clarabel_sqp_takes_the_same_steps_in_every_qp_form() {
    let mut results = Vec::new();
    for (form, unconstrained_steps) in [
        (QpForm::Condensed, false),
        (QpForm::MultipleShooting, false),
        (QpForm::Condensed, true),
        (QpForm::MultipleShooting, true),
    ] {
        let settings = ClarabelSqpSettings::default()
            .with_qp_form(form)
            .with_unconstrained_steps(unconstrained_steps);
        let mut solver = ClarabelSqp::with_settings(settings).unwrap();
        let (problem, _) = problem_on_a_line();
        let mut ws = problem.workspace();
        let mut mu = vec![0.0; problem.dimension()];
        let report = solver
            .solve(
                &problem,
                &mut ws,
                &mut mu,
                &SolverSettings::default().with_tolerance(1e-9),
            )
            .unwrap();
        assert!(report.status.is_converged(), "{form:?}: {report:?}");
        let expected_source = if form == QpForm::MultipleShooting {
            CurvatureSource::StageModel
        } else {
            CurvatureSource::SemidefiniteCurvature
        };
        assert_eq!(solver.curvature_source(), Some(expected_source));
        // No constraint is active on the line: an unconstrained step solves every QP.
        assert_eq!(
            solver.interior_point_solves() == 0,
            unconstrained_steps,
            "{form:?}"
        );
        results.push((mu, report.iterations));
    }
    for (mu, iterations) in &results[1..] {
        assert_eq!(*iterations, results[0].1, "SQP iterations");
        let gap = mu
            .iter()
            .zip(&results[0].0)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(gap < 1e-7, "solutions differ by {gap}");
    }
}
