//! Analytic gradients (per term and total) and Gauss-Newton residuals against central finite
//! differences at random points, states and mode assignments: first with a finite-difference loop
//! written out here, then with the framework's checkers from mpc-solvers.

mod common;

use mpc_core::{CostTerms, DenseMatrix, Problem};
use mpc_reach::{ReachProblem, ReachWorkspace, TERM_NAMES};
use mpc_solvers::{check_gauss_newton, check_gradient, GradientCheckOptions};

const POINTS: usize = 250;
const STEP: f64 = 1e-6;

/// Central finite differences of `f` at `mu`.
fn finite_difference(mu: &[f64], mut f: impl FnMut(&[f64]) -> f64) -> Vec<f64> {
    let mut x = mu.to_vec();
    (0..mu.len())
        .map(|k| {
            x[k] = mu[k] + STEP;
            let plus = f(&x);
            x[k] = mu[k] - STEP;
            let minus = f(&x);
            x[k] = mu[k];
            (plus - minus) / (2.0 * STEP)
        })
        .collect()
}

/// Asserts `|a − b| ≤ tol · max(1, |b|)` entry by entry.
fn assert_close(what: &str, point: usize, a: &[f64], b: &[f64], tol: f64) {
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * y.abs().max(1.0),
            "{what}, point {point}, entry {k}: {x} vs {y}"
        );
    }
}

fn term_value(problem: &ReachProblem, ws: &mut ReachWorkspace, term: usize, mu: &[f64]) -> f64 {
    let mut scratch = vec![0.0; mu.len()];
    problem.term_cost_gradient(ws, term, mu, &mut scratch)
}

#[test]
fn term_and_total_gradients_match_finite_differences() {
    let mut rng = common::rng(1);
    for point in 0..POINTS {
        let problem = common::random_problem(&mut rng);
        let mut ws = problem.workspace();
        let mu = common::random_vector(&mut rng, problem.dimension(), 4.0);
        let terms = problem.cost_terms().expect("reach offers cost terms");
        assert_eq!(terms.term_count(), TERM_NAMES.len());

        let mut total = vec![0.0; mu.len()];
        let cost = problem.cost_gradient(&mut ws, &mu, &mut total);
        assert!((cost - problem.cost(&mut ws, &mu)).abs() <= 1e-12 * cost.max(1.0));
        let fd = finite_difference(&mu, |x| problem.cost(&mut ws, x));
        assert_close("total", point, &total, &fd, 1e-6);

        let mut sum_cost = 0.0;
        let mut sum_gradient = vec![0.0; mu.len()];
        for term in 0..terms.term_count() {
            let mut gradient = vec![0.0; mu.len()];
            let value = terms.term_cost_gradient(&mut ws, term, &mu, &mut gradient);
            let fd = finite_difference(&mu, |x| term_value(&problem, &mut ws, term, x));
            assert_close(terms.term_name(term), point, &gradient, &fd, 1e-6);
            sum_cost += value;
            for (s, g) in sum_gradient.iter_mut().zip(&gradient) {
                *s += g;
            }
        }
        assert!(
            (sum_cost - cost).abs() <= 1e-12 * cost.max(1.0),
            "terms sum to the cost"
        );
        assert_close("sum of terms", point, &sum_gradient, &total, 1e-12);
    }
}

#[test]
fn gauss_newton_residuals_reproduce_cost_and_gradient() {
    let mut rng = common::rng(2);
    for point in 0..POINTS {
        let problem = common::random_problem(&mut rng);
        let mut ws = problem.workspace();
        let mu = common::random_vector(&mut rng, problem.dimension(), 4.0);
        let gn = problem
            .gauss_newton()
            .expect("reach offers Gauss-Newton residuals");
        let (r, m) = (gn.residual_count(), problem.dimension());
        let mut residuals = vec![0.0; r];
        let mut jacobian = DenseMatrix::zeros(r, m);
        gn.residuals(&mut ws, &mu, &mut residuals, &mut jacobian);

        // ½‖r‖² + c = f
        let mut gradient = vec![0.0; m];
        let cost = problem.cost_gradient(&mut ws, &mu, &mut gradient);
        let half_norm = 0.5 * residuals.iter().map(|v| v * v).sum::<f64>() + gn.cost_offset();
        assert!(
            (half_norm - cost).abs() <= 1e-12 * cost.max(1.0),
            "point {point}: ½‖r‖² = {half_norm}, f = {cost}"
        );
        // Jᵀ r = ∇f
        let mut jt_r = vec![0.0; m];
        jacobian.mul_transpose_vec(&residuals, &mut jt_r);
        assert_close("Jᵀr", point, &jt_r, &gradient, 1e-10);
        // J = ∂r/∂µ, column by column
        let mut r_plus = vec![0.0; r];
        let mut r_minus = vec![0.0; r];
        let mut scratch = DenseMatrix::zeros(r, m);
        let mut x = mu.clone();
        for col in 0..m {
            x[col] = mu[col] + STEP;
            gn.residuals(&mut ws, &x, &mut r_plus, &mut scratch);
            x[col] = mu[col] - STEP;
            gn.residuals(&mut ws, &x, &mut r_minus, &mut scratch);
            x[col] = mu[col];
            let fd: Vec<f64> = r_plus
                .iter()
                .zip(&r_minus)
                .map(|(p, q)| (p - q) / (2.0 * STEP))
                .collect();
            assert_close("Jacobian column", point, jacobian.column(col), &fd, 1e-6);
        }
    }
}

#[test]
fn the_framework_checkers_pass() {
    let mut rng = common::rng(5);
    let options = GradientCheckOptions::default();
    for point in 0..POINTS {
        let problem = common::random_problem(&mut rng);
        let mut ws = problem.workspace();
        let mu = common::random_vector(&mut rng, problem.dimension(), 4.0);
        let report = check_gradient(&problem, &mut ws, &mu, &options).unwrap();
        assert!(report.passed, "point {point}: {report}");
        assert_eq!(
            report.terms.len(),
            TERM_NAMES.len(),
            "every term is checked"
        );
        assert!(report.unchecked.is_empty());
        let report = check_gauss_newton(&problem, &mut ws, &mu, &options)
            .unwrap()
            .expect("reach offers Gauss-Newton residuals");
        assert!(report.passed, "point {point}: {report}");
    }
}
