//! Every solver on the chained Rosenbrock function in 2, 10 and 50 dimensions, unconstrained and
//! with the bounds `µᵢ ≤ 0.5` that cut off the optimum, with every curvature source (Gauss-Newton,
//! exact Hessian, BFGS) and on finite-difference gradients.
//!
//! Unconstrained, the optimum is `f(1, …, 1) = 0`. With bounds it is known for `n = 2`
//! (`f(0.5, 0.25) = 0.25`); for `n = 10, 50` the reference is the projected-gradient SQP with the
//! exact Hessian at a tight tolerance, certified by its projected-gradient KKT residual, and every
//! other solver and curvature source must agree with it.
//!
//! From the standard start, (regularised) Newton steps on the exact Hessian of the unconstrained
//! problem in 10 and 50 dimensions end at the chained Rosenbrock's other local minimiser near
//! `(−1, 1, …, 1)`, `f ≈ 3.9866` (Gauss-Newton and BFGS reach the global one). For that case the
//! reference is that local minimiser, certified the same way, and both solvers must reach it.
//!
//! The solver runs use the default optimality tolerance: Clarabel's interior-point steps are
//! accurate to its own tolerance only, which the curvature (‖B‖ ~ 10³ here) amplifies in the KKT
//! residual.

use mpc_core::{Problem, SolveReport, Solver, SolverSettings};
use mpc_solvers::{
    AnySolver, CurvatureSource, FiniteDifference, FiniteDifferenceScheme, PgSqp, SolverKind,
};
use mpc_tests::rosenbrock::Rosenbrock;

const DIMENSIONS: [usize; 3] = [2, 10, 50];

fn settings() -> SolverSettings {
    SolverSettings::default().with_max_iterations(3000)
}

/// The three curvature sources of the same problem.
fn variants(problem: &Rosenbrock) -> [(CurvatureSource, Rosenbrock); 3] {
    [
        (CurvatureSource::GaussNewton, problem.clone()),
        (
            CurvatureSource::ExactHessian,
            problem.clone().without_gauss_newton().with_exact_hessian(),
        ),
        (
            CurvatureSource::Bfgs,
            problem.clone().without_gauss_newton(),
        ),
    ]
}

fn solve<P: Problem>(kind: SolverKind, problem: &P, start: &[f64]) -> (Vec<f64>, SolveReport) {
    let mut mu = start.to_vec();
    let mut workspace = problem.workspace();
    let report = AnySolver::new(kind)
        .solve(problem, &mut workspace, &mut mu, &settings())
        .expect("valid arguments");
    (mu, report)
}

/// `‖P(µ − ∇f) − µ‖∞` for the bounds of `problem`: zero exactly at a KKT point.
fn projected_gradient(problem: &Rosenbrock, mu: &[f64]) -> f64 {
    let mut gradient = vec![0.0; mu.len()];
    problem.cost_gradient(&mut (), mu, &mut gradient);
    let mut stepped: Vec<f64> = mu.iter().zip(&gradient).map(|(m, g)| m - g).collect();
    problem.constraints().project_onto_bounds(&mut stepped);
    stepped
        .iter()
        .zip(mu)
        .fold(0.0, |m, (s, x)| m.max((s - x).abs()))
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// PG-SQP with the exact Hessian at a tight tolerance from the standard start, checked by its
/// KKT residual.
fn tight_exact_solution(problem: &Rosenbrock) -> (Vec<f64>, f64) {
    let exact = problem.clone().without_gauss_newton().with_exact_hessian();
    let mut mu = exact.start();
    let report = PgSqp::new()
        .solve(&exact, &mut (), &mut mu, &settings().with_tolerance(1e-13))
        .expect("valid arguments");
    assert!(report.status.is_regular_stop(), "reference: {report:?}");
    let residual = projected_gradient(&exact, &mu);
    assert!(residual <= 1e-9, "reference KKT residual {residual:e}");
    let value = exact.cost(&mut (), &mu);
    (mu, value)
}

/// The reference optimum of `problem`: the published one, or [`tight_exact_solution`].
fn reference(problem: &Rosenbrock) -> (Vec<f64>, f64) {
    match (problem.optimum_point(), problem.optimum_value()) {
        (Some(point), Some(value)) => (point, value),
        _ => tight_exact_solution(problem),
    }
}

/// The reference for one curvature source: the exact Hessian of the unconstrained problem in
/// `n ≥ 4` dimensions leads to the local minimiser `f ≈ 3.9866` (see the module documentation).
fn reference_for(problem: &Rosenbrock, source: CurvatureSource, bounded: bool) -> (Vec<f64>, f64) {
    if source == CurvatureSource::ExactHessian && !bounded && problem.dimension() >= 4 {
        let (point, value) = tight_exact_solution(problem);
        assert!(
            (3.98..3.99).contains(&value) && point[0] < -0.9,
            "not the known local minimiser: f = {value}, µ₀ = {}",
            point[0]
        );
        return (point, value);
    }
    reference(problem)
}

#[test]
fn every_solver_and_curvature_source_finds_the_optimum() {
    let mut failures = Vec::new();
    for n in DIMENSIONS {
        for bounded in [false, true] {
            let problem = if bounded {
                Rosenbrock::bounded(n, 0.5)
            } else {
                Rosenbrock::new(n)
            }
            .expect("valid dimension");
            for (source, variant) in variants(&problem) {
                let (point, value) = reference_for(&problem, source, bounded);
                for kind in SolverKind::ALL {
                    let (mu, report) = solve(kind, &variant, &variant.start());
                    let cost = variant.cost(&mut (), &mu);
                    let cost_ok = if value == 0.0 {
                        cost <= 1e-8
                    } else {
                        (cost - value).abs() <= 1e-6 * value.abs()
                    };
                    let residual = projected_gradient(&variant, &mu);
                    let violation = variant.constraints().max_violation(&mu);
                    let distance = max_difference(&mu, &point);
                    if !(report.status.is_converged()
                        && cost_ok
                        && violation <= 1e-9
                        && residual <= 1e-5
                        && distance <= 1e-5)
                    {
                        failures.push(format!(
                            "n = {n}, bounded = {bounded}, {source}, {kind}: f = {cost:e} \
                             (reference {value:e}), |µ − µ*| = {distance:e}, KKT {residual:e}, \
                             violation {violation:e}, {report:?}"
                        ));
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_solver_on_finite_difference_gradients() {
    let mut failures = Vec::new();
    for problem in [
        Rosenbrock::new(2).expect("valid dimension"),
        Rosenbrock::bounded(2, 0.5).expect("valid dimension"),
        Rosenbrock::bounded(10, 0.5).expect("valid dimension"),
    ] {
        let (point, value) = reference(&problem);
        let numeric = FiniteDifference::new(
            problem.clone().without_gauss_newton(),
            FiniteDifferenceScheme::Central,
        );
        for kind in SolverKind::ALL {
            let mut mu = problem.start();
            let mut workspace = numeric.workspace();
            let report = AnySolver::new(kind)
                .solve(
                    &numeric,
                    &mut workspace,
                    &mut mu,
                    &SolverSettings::default().with_max_iterations(3000),
                )
                .expect("valid arguments");
            let cost = problem.cost(&mut (), &mu);
            let cost_ok = if value == 0.0 {
                cost <= 1e-8
            } else {
                (cost - value).abs() <= 1e-6 * value.abs()
            };
            let distance = max_difference(&mu, &point);
            if !(report.status.is_converged() && cost_ok && distance <= 1e-4) {
                failures.push(format!(
                    "n = {}, {kind} on central differences: f = {cost:e} (reference {value:e}), \
                     |µ − µ*| = {distance:e}, {report:?}",
                    problem.dimension()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
