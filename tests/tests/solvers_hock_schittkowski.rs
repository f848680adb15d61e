//! Every solver on the Hock–Schittkowski problems with bounds and linear constraints, from the
//! collection's standard starts: the published optimum, feasibility, agreement between solvers,
//! and the same on finite-difference gradients.

use mpc_core::{Problem, SolveReport, Solver, SolverSettings};
use mpc_solvers::{AnySolver, FiniteDifference, FiniteDifferenceScheme, SolverKind};
use mpc_tests::hock_schittkowski::{self, HsProblem};

const REQUIRED: [&str; 7] = ["HS21", "HS35", "HS38", "HS44", "HS45", "HS76", "HS110"];

/// Problems whose minimum is too flat for the point to be compared: HS49's `(x₄ − 1)⁴` and
/// `(x₅ − 1)⁶` terms keep `f ≤ 1e-13` up to ~1e-3 away from `x*`; only the cost identifies it.
const FLAT: [&str; 1] = ["HS49"];

fn settings() -> SolverSettings {
    SolverSettings::default()
        .with_tolerance(1e-10)
        .with_max_iterations(500)
}

/// Whether `value` matches the published optimum: 1e-6 relative, 1e-8 absolute at 0.
fn matches_optimum(value: f64, optimum: f64) -> bool {
    if optimum == 0.0 {
        value.abs() <= 1e-8
    } else {
        (value - optimum).abs() <= 1e-6 * optimum.abs()
    }
}

fn solve<P: Problem>(kind: SolverKind, problem: &P, start: &[f64]) -> (Vec<f64>, SolveReport) {
    let mut mu = start.to_vec();
    let mut workspace = problem.workspace();
    let report = AnySolver::new(kind)
        .solve(problem, &mut workspace, &mut mu, &settings())
        .expect("valid arguments");
    (mu, report)
}

/// The problems' own check, as a failure message.
fn check(case: &HsProblem, kind: SolverKind, mu: &[f64], report: &SolveReport) -> Option<String> {
    let violation = case.constraints().max_violation(mu);
    let cost = case.cost(&mut (), mu);
    let ok = report.status.is_converged()
        && violation <= 1e-9
        && mu.iter().all(|m| m.is_finite())
        && matches_optimum(cost, case.optimum_value());
    (!ok).then(|| {
        format!(
            "{} with {kind}: f = {cost:.12e} (published {:.12e}), violation {violation:e}, {report:?}",
            case.name(),
            case.optimum_value()
        )
    })
}

#[test]
fn the_collection_has_the_required_problems() {
    let names: Vec<String> = hock_schittkowski::all()
        .iter()
        .map(|p| p.name().to_owned())
        .collect();
    assert!(names.len() >= 8, "{names:?}");
    for name in REQUIRED {
        assert!(
            names.iter().any(|n| n == name),
            "{name} missing from {names:?}"
        );
    }
}

#[test]
fn every_solver_reaches_every_published_optimum() {
    let mut failures = Vec::new();
    for case in hock_schittkowski::all() {
        let mut solutions = Vec::new();
        for kind in SolverKind::ALL {
            let (mu, report) = solve(kind, &case, case.start());
            failures.extend(check(&case, kind, &mu, &report));
            solutions.push((kind, mu));
        }
        // Every solver gives the same optimum: the same cost, and the same point where the
        // collection publishes a (unique) solution.
        let (reference_kind, reference) = &solutions[0];
        let reference_cost = case.cost(&mut (), reference);
        for (kind, mu) in &solutions[1..] {
            let cost = case.cost(&mut (), mu);
            let same_cost = (cost - reference_cost).abs() <= 1e-8 * reference_cost.abs().max(1.0);
            let same_point = case.optimum_point().is_none()
                || FLAT.contains(&case.name())
                || mu
                    .iter()
                    .zip(reference)
                    .all(|(a, b)| (a - b).abs() <= 1e-5 * b.abs().max(1.0));
            if !(same_cost && same_point) {
                failures.push(format!(
                    "{}: {kind} found {mu:?} (f = {cost:e}), {reference_kind} found {reference:?} \
                     (f = {reference_cost:e})",
                    case.name()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_solver_on_finite_difference_gradients() {
    let mut failures = Vec::new();
    for name in ["HS21", "HS35", "HS44", "HS76"] {
        let case = hock_schittkowski::by_name(name).expect("in the collection");
        let numeric = FiniteDifference::new(case.clone(), FiniteDifferenceScheme::Central);
        for kind in SolverKind::ALL {
            let mut mu = case.start().to_vec();
            let mut workspace = numeric.workspace();
            let report = AnySolver::new(kind)
                .solve(
                    &numeric,
                    &mut workspace,
                    &mut mu,
                    &SolverSettings::default().with_max_iterations(500),
                )
                .expect("valid arguments");
            failures.extend(check(&case, kind, &mu, &report));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
