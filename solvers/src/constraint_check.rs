//! The constraint-Jacobian checker: `∂g/∂µ` of [`mpc_core::NonlinearConstraints`] against
//! difference quotients of `g`, naming the worst row and variable.

use std::fmt;

use mpc_core::{CoreError, DenseMatrix, Problem};

use crate::check_support::{check_arguments, Differencer, Tally};
use crate::comparison::EntryError;
use crate::gradient_check::GradientCheckOptions;

/// What [`check_constraint_jacobian`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct ConstraintCheckReport {
    /// Whether every checked entry of the Jacobian passed and `values_jacobian` gave the same
    /// values as `values`.
    pub passed: bool,
    /// Number of rows `p`.
    pub row_count: usize,
    /// The entry of `∂g/∂µ` with the largest error/tolerance ratio against differences of `g`
    /// (`row` is the constraint row, `column` the component of µ).
    pub worst: Option<EntryError>,
    /// The problem's name for the worst entry's row ([`mpc_core::NonlinearConstraints::row_name`]).
    pub worst_row_name: Option<String>,
    /// Number of entries out of tolerance.
    pub failures: usize,
    /// Every entry out of tolerance as (row, column of µ), column by column.
    pub failing_entries: Vec<(usize, usize)>,
    /// The first row whose value from `values_jacobian` differs from `values` (they must agree
    /// exactly: the same function), with both values.
    pub inconsistent_value: Option<(usize, f64, f64)>,
    /// Columns left unchecked because the bounds fix them (`lo = hi`).
    pub unchecked: Vec<usize>,
}

impl fmt::Display for ConstraintCheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = if self.passed { "passed" } else { "FAILED" };
        write!(
            f,
            "constraint Jacobian check {verdict} (p = {}): {} entries out of tolerance",
            self.row_count, self.failures
        )?;
        if let Some(worst) = &self.worst {
            write!(f, ", worst {worst}")?;
            if let Some(name) = &self.worst_row_name {
                write!(f, " (row \"{name}\")")?;
            }
        }
        if let Some((row, from_jacobian, alone)) = self.inconsistent_value {
            write!(
                f,
                "\n  row {row}: values_jacobian gives {from_jacobian:e}, values gives {alone:e}"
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

/// Checks the [`Problem::nonlinear_constraints`] of `problem` at `mu`: every entry of `∂g/∂µ`
/// against difference quotients of `g` under the acceptance test of [`GradientCheckOptions`]
/// (scaled by `max(1, ‖g‖∞)`), and `values_jacobian`'s values against `values`.
///
/// Returns `Ok(None)` when the problem has no nonlinear constraints.
///
/// # Errors
/// As [`crate::check_gradient`].
///
/// # Example
/// ```
/// use mpc_core::{Constraints, DenseMatrix, NonlinearConstraints, Problem};
/// use mpc_solvers::{check_constraint_jacobian, GradientCheckOptions};
///
/// /// min µ₀ + µ₁ on the circle µ₀² + µ₁² = 2, with a wrong ∂g/∂µ₁.
/// struct Circle { constraints: Constraints, side: [f64; 1] }
///
/// impl Problem for Circle {
///     type Workspace = ();
///     fn dimension(&self) -> usize { 2 }
///     fn workspace(&self) {}
///     fn constraints(&self) -> &Constraints { &self.constraints }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { mu[0] + mu[1] }
///     fn cost_gradient(&self, _: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
///         g.fill(1.0);
///         mu[0] + mu[1]
///     }
///     fn nonlinear_constraints(&self) -> Option<&dyn NonlinearConstraints<Workspace = ()>> {
///         Some(self)
///     }
/// }
///
/// impl NonlinearConstraints for Circle {
///     type Workspace = ();
///     fn constraint_count(&self) -> usize { 1 }
///     fn lower(&self) -> &[f64] { &self.side }
///     fn upper(&self) -> &[f64] { &self.side }
///     fn row_name(&self, _: usize) -> Option<&str> { Some("circle") }
///     fn values(&self, _: &mut (), mu: &[f64], v: &mut [f64]) { v[0] = mu[0] * mu[0] + mu[1] * mu[1]; }
///     fn values_jacobian(&self, w: &mut (), mu: &[f64], v: &mut [f64], j: &mut DenseMatrix) {
///         self.values(w, mu, v);
///         j.set(0, 0, 2.0 * mu[0]);
///         j.set(0, 1, mu[1]); // should be 2 µ₁
///     }
/// }
///
/// let problem = Circle { constraints: Constraints::unconstrained(2), side: [2.0] };
/// let report = check_constraint_jacobian(&problem, &mut (), &[0.5, 1.5], &GradientCheckOptions::default())?
///     .expect("the problem has nonlinear constraints");
/// assert!(!report.passed);
/// let worst = report.worst.unwrap();
/// assert_eq!((worst.row, worst.column), (0, 1));
/// assert!(report.to_string().contains("circle"), "{report}");
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub fn check_constraint_jacobian<P: Problem>(
    problem: &P,
    workspace: &mut P::Workspace,
    mu: &[f64],
    options: &GradientCheckOptions,
) -> Result<Option<ConstraintCheckReport>, CoreError> {
    check_arguments(problem, mu, options)?;
    let Some(nonlinear) = problem.nonlinear_constraints() else {
        return Ok(None);
    };
    let (m, rows) = (mu.len(), nonlinear.constraint_count());
    let mut values = vec![0.0; rows];
    let mut jacobian = DenseMatrix::zeros(rows, m);
    nonlinear.values_jacobian(workspace, mu, &mut values, &mut jacobian);
    let mut alone = vec![0.0; rows];
    nonlinear.values(workspace, mu, &mut alone);
    let inconsistent_value = values
        .iter()
        .zip(&alone)
        .enumerate()
        .find(|(_, (a, b))| a.to_bits() != b.to_bits() && !(a.is_nan() && b.is_nan()))
        .map(|(row, (a, b))| (row, *a, *b));

    let scale = values.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    let mut differencer = Differencer::new(problem, mu, options);
    let mut scratch = vec![0.0; rows];
    let mut column = vec![0.0; rows];
    let mut tally = Tally::default();
    let mut unchecked = Vec::new();
    for i in 0..m {
        let differenced =
            differencer.vector(i, &values, &mut scratch, &mut column, |point, out| {
                nonlinear.values(workspace, point, out);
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
    let worst = tally.worst.map(|w| EntryError::from_flat(w, rows));
    let worst_row_name = worst
        .as_ref()
        .and_then(|w| nonlinear.row_name(w.row))
        .map(str::to_owned);
    Ok(Some(ConstraintCheckReport {
        passed: tally.failures == 0 && inconsistent_value.is_none(),
        row_count: rows,
        worst,
        worst_row_name,
        failures: tally.failures,
        failing_entries: tally
            .failing
            .iter()
            .map(|flat| (flat % rows, flat / rows))
            .collect(),
        inconsistent_value,
        unchecked,
    }))
}
