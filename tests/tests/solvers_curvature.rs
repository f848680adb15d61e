//! Both solvers with every curvature source (exact Hessian, Gauss-Newton, BFGS) on problems whose
//! curvature is singular, nearly singular or indefinite: the HS-style problems of
//! [`mpc_tests::hock_schittkowski::curvature`] and the Hock–Schittkowski problems that carry their
//! exact Hessian (HS3, HS4, HS28 and HS41 have singular Hessians; HS5, HS24, HS36, HS37, HS41, HS44
//! and HS45 indefinite ones).
//!
//! Every run must converge to the known solution. On the HS-style problems, built so that the
//! solution is a strict minimiser with a positive definite reduced Hessian, SQP with the exact
//! Hessian converges superlinearly, so the iteration count is asserted (loosely: at most 30).

use mpc_core::{Problem, SolveReport, Solver, SolverSettings};
use mpc_solvers::{AnySolver, SolverKind};
use mpc_tests::hock_schittkowski::{self, curvature, HsProblem, Offer};

/// Iterations any run on the HS-style problems may take.
const ITERATION_BOUND: usize = 30;

fn settings() -> SolverSettings {
    SolverSettings::default()
        .with_tolerance(1e-10)
        .with_max_iterations(200)
}

fn solve(kind: SolverKind, problem: &HsProblem) -> (Vec<f64>, SolveReport) {
    let mut mu = problem.start().to_vec();
    let report = AnySolver::new(kind)
        .solve(problem, &mut (), &mut mu, &settings())
        .expect("valid arguments");
    (mu, report)
}

/// Whether `value` matches the optimum: 1e-6 relative, 1e-8 absolute.
fn matches_optimum(value: f64, optimum: f64) -> bool {
    (value - optimum).abs() <= 1e-6 * optimum.abs() + 1e-8
}

/// Runs every solver with every curvature source the problem offers; returns the failures.
fn run(case: &HsProblem, iteration_bound: Option<usize>) -> Vec<String> {
    let mut failures = Vec::new();
    for offer in case.offers() {
        let problem = case.offering(offer).expect("offered");
        for kind in SolverKind::ALL {
            let (mu, report) = solve(kind, &problem);
            let cost = problem.cost(&mut (), &mu);
            let violation = problem.constraints().max_violation(&mu);
            let close = case.optimum_point().is_none_or(|point| {
                mu.iter()
                    .zip(point)
                    .all(|(m, p)| (m - p).abs() <= 1e-6 * p.abs().max(1.0))
            });
            let fast = iteration_bound.is_none_or(|bound| report.iterations <= bound);
            let ok = report.status.is_converged()
                && violation <= 1e-9
                && matches_optimum(cost, case.optimum_value())
                && close
                && fast;
            if !ok {
                failures.push(format!(
                    "{} with {kind} ({offer:?}): µ = {mu:?}, f = {cost:.12e} (optimum {:.12e}), \
                     violation {violation:e}, {report:?}",
                    case.name(),
                    case.optimum_value()
                ));
            }
        }
    }
    failures
}

fn run_all(cases: Vec<HsProblem>, iteration_bound: Option<usize>) {
    let failures: Vec<String> = cases
        .iter()
        .flat_map(|case| run(case, iteration_bound))
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The HS-style singular problems and the collection's problems whose Hessian is singular
/// everywhere: HS3 (`x₂ + 10⁻⁵(x₂ − x₁)²`, linear along the null space), HS4 (linear in `x₂`)
/// and HS28 (rank 2 in three variables, with an equality row).
#[test]
fn singular_curvature_with_every_source() {
    let mut cases = curvature::singular();
    for name in ["HS3", "HS4", "HS28"] {
        cases.push(hock_schittkowski::by_name(name).expect("in the collection"));
    }
    run_all(cases, Some(ITERATION_BOUND));
}

/// Issue #17, item 1: with its exact (singular) Hessian, PG-SQP stopped `Stalled` at HS3's start
/// (the Cholesky factorisation accepted a pivot that rounding had left of zero) while
/// Clarabel-SQP converged in one iteration.
#[test]
fn hs3_with_its_singular_exact_hessian_converges_with_both_solvers() {
    let case = hock_schittkowski::by_name("HS3")
        .and_then(|case| case.offering(Offer::ExactHessian))
        .expect("HS3 has its exact Hessian");
    for kind in SolverKind::ALL {
        let (mu, report) = solve(kind, &case);
        assert!(report.status.is_converged(), "{kind}: {mu:?} {report:?}");
        assert!(mu.iter().all(|m| m.abs() <= 1e-6), "{kind}: {mu:?}");
    }
}

/// Issue #17, item 2: HS37 (`−x₁x₂x₃`, an indefinite Hessian, positive definite on the active
/// row) took both solvers to the iteration limit within 1e-6 of the solution: the shift that
/// made the full Hessian positive definite never vanished, so convergence was linear.
#[test]
fn hs37_with_its_indefinite_exact_hessian_converges_fast_with_both_solvers() {
    let case = hock_schittkowski::by_name("HS37")
        .and_then(|case| case.offering(Offer::ExactHessian))
        .expect("HS37 has its exact Hessian");
    for kind in SolverKind::ALL {
        let (mu, report) = solve(kind, &case);
        assert!(
            report.status.is_converged() && report.iterations <= ITERATION_BOUND,
            "{kind}: {mu:?} {report:?}"
        );
    }
}

#[test]
fn near_singular_curvature_with_every_source() {
    run_all(curvature::near_singular(), Some(ITERATION_BOUND));
}

#[test]
fn indefinite_curvature_converges_fast_with_every_source() {
    run_all(curvature::indefinite(), Some(ITERATION_BOUND));
}

#[test]
fn collection_problems_with_their_exact_hessians() {
    let cases: Vec<HsProblem> = hock_schittkowski::all()
        .into_iter()
        .filter(|case| case.offers().contains(&Offer::ExactHessian))
        .collect();
    assert!(cases.len() >= 12, "{}", cases.len());
    // Not bounded: BFGS (also offered) takes 43 iterations on HS1's Rosenbrock valley, and
    // Clarabel-SQP 36 on HS41 with its exact Hessian.
    run_all(cases, None);
}
