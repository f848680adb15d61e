//! Lagrange multipliers of bounds, linear rows and nonlinear rows from both SQP solvers
//! (`multipliers`, a least-squares estimate on the active constraints): the KKT residual computed
//! from them at every Hock–Schittkowski solution both solvers reach (within 1e-6 relative, or
//! the solver's own optimality residual where that is larger), HS71's against the
//! nonlinear-constraint SQP's own QP multipliers, and hand-checked values.

use mpc_core::{Problem, Solver, SolverSettings};
use mpc_solvers::{ClarabelSqp, Multipliers, PgSqp};
use mpc_tests::corridor::{Corridor, N};
use mpc_tests::hock_schittkowski::{self, HsProblem, Offer};

fn settings() -> SolverSettings {
    SolverSettings::default()
        .with_tolerance(1e-9)
        .with_max_iterations(200)
}

/// One solver's solve: its name, whether it converged, its reported optimality residual, the
/// multipliers at the returned point, and the point.
type Solved = (&'static str, bool, f64, Multipliers, Vec<f64>);

/// Solves `problem` from its start with PG-SQP and Clarabel-SQP.
fn solve_both(problem: &HsProblem) -> Vec<Solved> {
    let mut out = Vec::new();
    let mut pg = PgSqp::new();
    let mut mu = problem.start().to_vec();
    let report = pg
        .solve(problem, &mut (), &mut mu, &settings())
        .expect("valid arguments");
    let multipliers = pg
        .multipliers(problem, &mut (), &mu)
        .expect("finite")
        .clone();
    out.push((
        "pg-sqp",
        report.status.is_converged(),
        report.optimality,
        multipliers,
        mu,
    ));
    let mut clarabel = ClarabelSqp::new();
    let mut mu = problem.start().to_vec();
    let report = clarabel
        .solve(problem, &mut (), &mut mu, &settings())
        .expect("valid arguments");
    let multipliers = clarabel
        .multipliers(problem, &mut (), &mu)
        .expect("finite")
        .clone();
    out.push((
        "clarabel-sqp",
        report.status.is_converged(),
        report.optimality,
        multipliers,
        mu,
    ));
    out
}

#[test]
fn every_hock_schittkowski_solution_is_a_kkt_point_of_its_multipliers() {
    let mut failures = Vec::new();
    let mut checked = 0;
    for case in hock_schittkowski::all()
        .into_iter()
        .chain(hock_schittkowski::nonlinear())
    {
        let problem = case.offering(Offer::ExactHessian).unwrap_or(case);
        for (solver, converged, optimality, multipliers, mu) in solve_both(&problem) {
            if !converged {
                continue;
            }
            checked += 1;
            let mut gradient = vec![0.0; mu.len()];
            problem.cost_gradient(&mut (), &mu, &mut gradient);
            let scale = gradient.iter().fold(1.0_f64, |s, g| s.max(g.abs()));
            // Within 1e-6 relative, or no worse than the solver's own optimality residual (HS38's
            // flat valley ends with a gradient of 3e-6 the solvers accept).
            if multipliers.kkt_residual > (1e-6 * scale).max(optimality * (1.0 + 1e-6)) {
                failures.push(format!(
                    "{} with {solver}: {multipliers:?} at {mu:?}",
                    problem.name()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    assert!(checked >= 90, "only {checked} converged solves");
}

#[test]
fn hs71_estimates_agree_with_the_qp_multipliers() {
    let case = hock_schittkowski::by_name("HS71").expect("in the collection");
    let problem = case.offering(Offer::ExactHessian).expect("offered");
    let mut pg = PgSqp::new();
    let mut mu = problem.start().to_vec();
    let report = pg.solve(&problem, &mut (), &mut mu, &settings()).unwrap();
    assert!(report.status.is_converged(), "{report:?}");
    let from_qp = pg.nonlinear_multipliers().to_vec();
    let estimate = pg.multipliers(&problem, &mut (), &mu).unwrap();
    for (a, b) in estimate.nonlinear.iter().zip(&from_qp) {
        assert!(
            (a - b).abs() < 1e-6 * b.abs().max(1.0),
            "{estimate:?} vs {from_qp:?}"
        );
    }
    // x₁ = 1 is the active lower bound: a positive bound multiplier; the others are free.
    assert!(estimate.bounds[0] > 0.1, "{estimate:?}");
    assert!(
        estimate.bounds[1..].iter().all(|&y| y == 0.0),
        "{estimate:?}"
    );
}

#[test]
fn hs35_linear_row_multiplier_is_the_hand_computed_one() {
    // HS35 (Beale): at x* = (4/3, 7/9, 4/9) the gradient is −(2/9)(1, 1, 2), the gradient of the
    // active row x₁ + x₂ + 2x₃ ≤ 3 scaled by the multiplier −2/9 (an upper side); no bound is
    // active.
    let case = hock_schittkowski::by_name("HS35").expect("in the collection");
    let problem = case.offering(Offer::ExactHessian).expect("offered");
    for (solver, converged, _, multipliers, _) in solve_both(&problem) {
        assert!(converged, "{solver}");
        assert_eq!(multipliers.linear.len(), 1);
        assert!(
            (multipliers.linear[0] + 2.0 / 9.0).abs() < 1e-7,
            "{solver}: {multipliers:?}"
        );
        assert!(
            multipliers.bounds.iter().all(|&y| y == 0.0),
            "{solver}: {multipliers:?}"
        );
        assert!(multipliers.kkt_residual < 1e-7, "{solver}: {multipliers:?}");
    }
}

#[test]
fn away_from_a_solution_the_residual_says_so() {
    // The corridor MPC at its zero input, which is not optimal: nothing is active, so the
    // multipliers are zero and the KKT residual is the gradient's largest entry.
    let corridor = Corridor::new([0.2, 0.0]);
    let mu = vec![0.0; N];
    let mut gradient = vec![0.0; N];
    corridor.cost_gradient(&mut (), &mu, &mut gradient);
    let mut pg = PgSqp::new();
    let multipliers = pg.multipliers(&corridor, &mut (), &mu).unwrap();
    assert!(multipliers
        .linear
        .iter()
        .chain(&multipliers.bounds)
        .all(|&y| y == 0.0));
    let largest = gradient.iter().fold(0.0_f64, |s, g| s.max(g.abs()));
    assert!(largest > 0.1);
    assert_eq!(multipliers.kkt_residual, largest);
    assert!(
        pg.multipliers(&corridor, &mut (), &[0.0; 3]).is_err(),
        "wrong size"
    );
    assert!(
        pg.multipliers(&corridor, &mut (), &[f64::NAN; N]).is_err(),
        "NaN"
    );
}
