//! The Gauss-Newton checker: residuals consistent with the cost, Jacobian against differences.

use std::fmt;

use mpc_core::{CoreError, DenseMatrix, Problem};

use crate::check_support::{check_arguments, Differencer, IdentityTally, Tally};
use crate::comparison::{Discrepancy, EntryError};
use crate::gradient_check::GradientCheckOptions;

/// What [`check_gauss_newton`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussNewtonCheckReport {
    /// Whether the cost, the gradient and the Jacobian passed.
    pub passed: bool,
    /// Number of residuals `r`.
    pub residual_count: usize,
    /// `½‖r(µ)‖² + c` (value) against `f(µ)` (reference).
    pub cost: Discrepancy,
    /// The worst component of `Jᵀr` (value) against `∇f(µ)` (reference).
    pub gradient: Option<Discrepancy>,
    /// Whether every component of `Jᵀr` matched `∇f`.
    pub gradient_passed: bool,
    /// The entry of `J` with the largest error/tolerance ratio against differences of `r`.
    pub jacobian_worst: Option<EntryError>,
    /// Number of entries of `J` out of tolerance.
    pub jacobian_failures: usize,
    /// Columns left unchecked because the bounds fix them (`lo = hi`).
    pub unchecked: Vec<usize>,
}

impl fmt::Display for GaussNewtonCheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = |passed: bool| if passed { "passed" } else { "FAILED" };
        write!(
            f,
            "Gauss-Newton check {} (r = {}): ½‖r‖² + c vs f {}: {}",
            verdict(self.passed),
            self.residual_count,
            verdict(self.cost.passed()),
            self.cost
        )?;
        if let Some(gradient) = &self.gradient {
            write!(
                f,
                "\n  Jᵀr vs ∇f {}: worst {gradient}",
                verdict(self.gradient_passed)
            )?;
        }
        if let Some(worst) = &self.jacobian_worst {
            write!(
                f,
                "\n  Jacobian vs differences of r {}: {} entries out of tolerance, worst {worst}",
                verdict(self.jacobian_failures == 0),
                self.jacobian_failures
            )?;
        }
        if !self.unchecked.is_empty() {
            write!(
                f,
                "\n  unchecked columns (fixed by the bounds): {:?}",
                self.unchecked
            )?;
        }
        Ok(())
    }
}

/// Checks the [`Problem::gauss_newton`] capability of `problem` at `mu`: `½‖r‖² + c` equals the
/// cost, `Jᵀr` equals the gradient (both up to rounding, see
/// [`GradientCheckOptions::consistency_tolerance`]), and `J` matches difference quotients of `r`
/// under the acceptance test of [`GradientCheckOptions`] (scaled by `max(1, ‖r‖∞)`).
///
/// Returns `Ok(None)` when the problem offers no Gauss-Newton residuals.
///
/// # Errors
/// As [`crate::check_gradient`].
///
/// # Example
/// ```
/// use mpc_core::{Constraints, DenseMatrix, GaussNewton, Problem};
/// use mpc_solvers::{check_gauss_newton, GradientCheckOptions};
///
/// /// f(µ) = ½ (µ₀ µ₁ − 1)² + 2, as one residual.
/// struct Product { constraints: Constraints }
///
/// impl Problem for Product {
///     type Workspace = ();
///     fn dimension(&self) -> usize { 2 }
///     fn workspace(&self) {}
///     fn constraints(&self) -> &Constraints { &self.constraints }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { 0.5 * (mu[0] * mu[1] - 1.0).powi(2) + 2.0 }
///     fn cost_gradient(&self, ws: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
///         let r = mu[0] * mu[1] - 1.0;
///         g[0] = r * mu[1];
///         g[1] = r * mu[0];
///         self.cost(ws, mu)
///     }
///     fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ()>> { Some(self) }
/// }
///
/// impl GaussNewton for Product {
///     type Workspace = ();
///     fn residual_count(&self) -> usize { 1 }
///     fn cost_offset(&self) -> f64 { 2.0 }
///     fn residuals(&self, _: &mut (), mu: &[f64], r: &mut [f64], j: &mut DenseMatrix) {
///         r[0] = mu[0] * mu[1] - 1.0;
///         j.set(0, 0, mu[1]);
///         j.set(0, 1, mu[0]);
///     }
/// }
///
/// let problem = Product { constraints: Constraints::unconstrained(2) };
/// let options = GradientCheckOptions::default();
/// let report = check_gauss_newton(&problem, &mut (), &[0.5, 3.0], &options)?.unwrap();
/// assert!(report.passed, "{report}");
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub fn check_gauss_newton<P: Problem>(
    problem: &P,
    workspace: &mut P::Workspace,
    mu: &[f64],
    options: &GradientCheckOptions,
) -> Result<Option<GaussNewtonCheckReport>, CoreError> {
    check_arguments(problem, mu, options)?;
    let Some(gauss_newton) = problem.gauss_newton() else {
        return Ok(None);
    };
    let (m, rows) = (mu.len(), gauss_newton.residual_count());
    let mut residuals = vec![0.0; rows];
    let mut jacobian = DenseMatrix::zeros(rows, m);
    gauss_newton.residuals(workspace, mu, &mut residuals, &mut jacobian);

    let cost = problem.cost(workspace, mu);
    let half_square: f64 = 0.5 * residuals.iter().map(|r| r * r).sum::<f64>();
    let offset = gauss_newton.cost_offset();
    let cost_check = Discrepancy::new(
        0,
        half_square + offset,
        cost,
        options.consistency(half_square + offset.abs() + cost.abs()),
    );

    let mut gradient = vec![0.0; m];
    problem.cost_gradient(workspace, mu, &mut gradient);
    let mut gradient_check = IdentityTally::default();
    for (i, reference) in gradient.iter().enumerate() {
        let column = jacobian.column(i);
        let value: f64 = column.iter().zip(&residuals).map(|(j, r)| j * r).sum();
        let magnitude: f64 = column
            .iter()
            .zip(&residuals)
            .map(|(j, r)| (j * r).abs())
            .sum();
        gradient_check.add(
            i,
            value,
            *reference,
            options.consistency(magnitude + reference.abs()),
        );
    }

    let scale = residuals.iter().fold(0.0_f64, |s, r| s.max(r.abs()));
    let mut differencer = Differencer::new(problem, mu, options);
    let mut scratch = vec![0.0; rows];
    let mut column = vec![0.0; rows];
    let mut scratch_jacobian = DenseMatrix::zeros(rows, m);
    let mut tally = Tally::default();
    let mut unchecked = Vec::new();
    for i in 0..m {
        let differenced =
            differencer.vector(i, &residuals, &mut scratch, &mut column, |point, out| {
                gauss_newton.residuals(workspace, point, out, &mut scratch_jacobian);
            });
        if !differenced {
            unchecked.push(i);
            continue;
        }
        for (k, (analytic, numeric)) in jacobian.column(i).iter().zip(&column).enumerate() {
            let tolerance = options.tolerance(scale, *analytic, *numeric);
            tally.add(i * rows + k, *analytic, *numeric, tolerance);
        }
    }

    let gradient_passed = gradient_check.failures == 0;
    Ok(Some(GaussNewtonCheckReport {
        passed: cost_check.passed() && gradient_passed && tally.failures == 0,
        residual_count: rows,
        cost: cost_check,
        gradient: gradient_check.worst,
        gradient_passed,
        jacobian_worst: tally.worst.map(|w| EntryError::from_flat(w, rows)),
        jacobian_failures: tally.failures,
        unchecked,
    }))
}

#[cfg(test)]
mod tests {
    use mpc_core::Constraints;

    use super::*;
    use mpc_test_problems::sum_of_squares::{Fault, SumOfSquares, POINTS};

    fn check(problem: &SumOfSquares, mu: &[f64]) -> GaussNewtonCheckReport {
        check_gauss_newton(problem, &mut (), mu, &GradientCheckOptions::default())
            .unwrap()
            .unwrap()
    }

    #[test]
    fn consistent_residuals_pass() {
        let problem = SumOfSquares::new(4);
        for mu in &POINTS {
            let report = check(&problem, mu);
            assert!(report.passed, "{report}");
            assert_eq!(report.residual_count, 4);
            assert!(report.to_string().starts_with("Gauss-Newton check passed"));
        }
    }

    #[test]
    fn a_wrong_jacobian_entry_is_named() {
        let mut problem = SumOfSquares::new(4);
        problem.fault = Fault::Jacobian(1, 2);
        let report = check(&problem, &POINTS[0]);
        assert!(!report.passed && report.cost.passed());
        assert!(!report.gradient_passed, "Jᵀr no longer matches ∇f");
        assert_eq!(report.jacobian_failures, 1);
        let worst = report.jacobian_worst.unwrap();
        assert_eq!((worst.row, worst.column), (1, 2));
        assert!(report.to_string().contains("entry (1, 2)"), "{report}");
    }

    #[test]
    fn a_wrong_offset_fails_the_cost_identity() {
        let mut problem = SumOfSquares::new(4);
        problem.fault = Fault::Offset;
        let report = check(&problem, &POINTS[1]);
        assert!(!report.passed && !report.cost.passed());
        assert!((report.cost.error - 0.5).abs() < 1e-12);
        assert!(report.gradient_passed && report.jacobian_failures == 0);
    }

    #[test]
    fn a_fixed_column_is_unchecked() {
        let mut problem = SumOfSquares::new(4);
        problem.constraints =
            Constraints::with_bounds(vec![-5.0, 0.5, -5.0, -5.0], vec![5.0, 0.5, 5.0, 5.0])
                .unwrap();
        let report = check(&problem, &[0.3, 0.5, 1.1, 0.2]);
        assert!(report.passed, "{report}");
        assert_eq!(report.unchecked, vec![1]);
    }

    #[test]
    fn problems_without_residuals_give_none() {
        struct Plain(Constraints);
        impl Problem for Plain {
            type Workspace = ();
            fn dimension(&self) -> usize {
                1
            }
            fn workspace(&self) {}
            fn constraints(&self) -> &Constraints {
                &self.0
            }
            fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
                mu[0]
            }
            fn cost_gradient(&self, _: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
                g[0] = 1.0;
                mu[0]
            }
        }
        let problem = Plain(Constraints::unconstrained(1));
        let options = GradientCheckOptions::default();
        assert_eq!(
            check_gauss_newton(&problem, &mut (), &[1.0], &options),
            Ok(None)
        );
        assert!(check_gauss_newton(&problem, &mut (), &[1.0, 2.0], &options).is_err());
    }
}
