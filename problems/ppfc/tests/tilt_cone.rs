//! The optional tool-tilt cone `n_iᵀ n_{d,t,i} ≥ cos α_max` of the OCP, solved by both solvers.

use std::sync::Arc;

use mpc_core::{NonlinearConstraints, Problem, Solver, SolverSettings};
use mpc_kinematics::{Chain, PANDA_READY};
use mpc_solvers::{ClarabelSqp, PgSqp};
use nalgebra::{Isometry3, Rotation3, Vector3};
use ppfc::{DesiredPath, PpfcParameters, PpfcProblem};

/// The tool's initial tilt from the desired normal (degrees).
const START_TILT_DEG: f64 = 2.0;

/// A straight path along +y from the tool at the ready pose, whose normals are the tool axis
/// turned by [`START_TILT_DEG`] about the path, with k_a so small that the cost alone hardly
/// turns the tool: every predicted step stays about 2° off the desired normal.
fn tilted_problem(tilt_cone_deg: Option<f64>) -> PpfcProblem {
    let chain = Chain::panda().with_tool(Isometry3::translation(0.0, 0.0, 0.1));
    let mut ws = chain.workspace();
    chain.update(&PANDA_READY, &mut ws).unwrap();
    let start = *ws.position();
    let direction = Vector3::y();
    let normal = Rotation3::from_axis_angle(&Vector3::y_axis(), START_TILT_DEG.to_radians())
        * ws.tool_axis();
    let points = (0..160)
        .map(|k| start + direction * (2.5e-4 * k as f64))
        .collect();
    let path = Arc::new(DesiredPath::new(points, vec![normal; 160]).unwrap());
    let parameters = PpfcParameters {
        k_a: 6.0,
        tilt_cone_deg,
        ..PpfcParameters::default()
    };
    let mut problem = PpfcProblem::new(chain, path, parameters).unwrap();
    problem
        .set_state(&PANDA_READY, &[0.0; 7], &[0.0; 7], 0)
        .unwrap();
    problem
}

/// The predicted tilts (degrees) of `mu`, from the cone's rows.
fn predicted_tilts(mu: &[f64]) -> Vec<f64> {
    let problem = tilted_problem(Some(90.0));
    let mut ws = problem.workspace();
    let mut cosines = vec![0.0; problem.horizon()];
    problem.values(&mut ws, mu, &mut cosines);
    cosines
        .iter()
        .map(|c| c.clamp(-1.0, 1.0).acos().to_degrees())
        .collect()
}

fn solve<S: Solver>(solver: &mut S, problem: &PpfcProblem) -> (Vec<f64>, mpc_core::SolveReport) {
    let mut ws = problem.workspace();
    let mut mu = vec![0.0; problem.dimension()];
    let settings = SolverSettings::default().with_tolerance(1e-9);
    let report = solver.solve(problem, &mut ws, &mut mu, &settings).unwrap();
    (mu, report)
}

#[test]
fn without_the_cone_the_tool_stays_tilted_and_the_cone_is_off_by_default() {
    let problem = tilted_problem(None);
    assert!(problem.nonlinear_constraints().is_none());
    assert!(PpfcParameters::default().tilt_cone_deg.is_none());
    let (mu, report) = solve(&mut PgSqp::new(), &problem);
    assert!(report.status.is_converged(), "{report:?}");
    let tilts = predicted_tilts(&mu);
    assert!(tilts.iter().all(|t| *t > 1.99), "{tilts:?}");
}

#[test]
fn the_cone_bounds_every_predicted_tilt() {
    let limit = 1.99;
    let problem = tilted_problem(Some(limit));
    let rows = problem.nonlinear_constraints().expect("the cone is on");
    assert_eq!(rows.constraint_count(), problem.horizon());
    assert_eq!(rows.row_name(2), Some("tilt cone, step 3"));
    let (mu, report) = solve(&mut PgSqp::new(), &problem);
    assert!(report.status.is_converged(), "{report:?}");
    assert!(report.max_violation <= 1e-9, "{report:?}");
    let tilts = predicted_tilts(&mu);
    assert!(tilts.iter().all(|t| *t <= limit + 1e-6), "{tilts:?}");
    // The cone is active: some step sits on it.
    assert!(tilts.iter().any(|t| (t - limit).abs() < 1e-6), "{tilts:?}");
}

/// Clarabel-SQP does not solve this OCP with the cone: its interior-point QPs leave the cone rows
/// (coefficients of order ∆t²) violated by ~4e-6 (a known limitation, see the solver's notes).
/// What is asserted is that it says so: no converged status, and the row named.
#[test]
fn clarabel_sqp_does_not_claim_a_solve_it_does_not_have() {
    let problem = tilted_problem(Some(1.99));
    let (_, report) = solve(&mut ClarabelSqp::new(), &problem);
    if !report.status.is_converged() {
        let row = report.worst_constraint.expect("the violated row is named");
        assert_eq!(row.kind, mpc_core::ConstraintKind::Nonlinear, "{report:?}");
    } else {
        assert!(report.max_violation <= 1e-9, "{report:?}");
    }
}

#[test]
fn a_cone_outside_its_range_is_an_error_naming_the_key() {
    for angle in [0.0, -1.0, 91.0, f64::NAN] {
        let parameters = PpfcParameters {
            tilt_cone_deg: Some(angle),
            ..PpfcParameters::default()
        };
        let error = parameters.validate().unwrap_err().to_string();
        assert!(error.contains("[controller] tilt_cone_deg"), "{error}");
    }
}
