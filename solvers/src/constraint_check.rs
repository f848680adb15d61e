//! The constraint-Jacobian checker: `∂g/∂µ` of [`mpc_core::NonlinearConstraints`] against
//! difference quotients of `g`, naming the worst row and variable.

use std::fmt;

use mpc_core::{CoreError, DenseMatrix, NonlinearConstraints, Problem};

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
    /// When the problem offers the sparse-row form
    /// ([`mpc_core::NonlinearConstraints::jacobian_pattern`]): the first entry (row, column)
    /// where it differs from `values_jacobian` beyond the consistency tolerance, with the sparse and the
    /// dense value (an entry outside the pattern counts as a sparse zero), or where
    /// `values_sparse_jacobian` declined to write ((0, 0) with NaN for both).
    pub sparse_mismatch: Option<(usize, usize, f64, f64)>,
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
        if let Some((row, column, sparse, dense)) = self.sparse_mismatch {
            write!(
                f,
                "\n  entry ({row}, {column}): values_sparse_jacobian gives {sparse:e}, \
                 values_jacobian gives {dense:e}"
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
/// (scaled by `max(1, ‖g‖∞)`), `values_jacobian`'s values against `values`, and, when the
/// problem offers a sparse-row Jacobian, its entries against the dense ones.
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
    let sparse_mismatch = sparse_mismatch(nonlinear, workspace, mu, &jacobian, options);
    let worst = tally.worst.map(|w| EntryError::from_flat(w, rows));
    let worst_row_name = worst
        .as_ref()
        .and_then(|w| nonlinear.row_name(w.row))
        .map(str::to_owned);
    Ok(Some(ConstraintCheckReport {
        passed: tally.failures == 0 && inconsistent_value.is_none() && sparse_mismatch.is_none(),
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
        sparse_mismatch,
    }))
}

/// The first entry where the sparse-row Jacobian (when offered) differs from the dense one.
fn sparse_mismatch<W>(
    nonlinear: &dyn NonlinearConstraints<Workspace = W>,
    workspace: &mut W,
    mu: &[f64],
    dense: &DenseMatrix,
    options: &GradientCheckOptions,
) -> Option<(usize, usize, f64, f64)> {
    let pattern = nonlinear.jacobian_pattern()?;
    let mut values = vec![0.0; nonlinear.constraint_count()];
    let mut entries = vec![0.0; pattern.nonzeros()];
    if !nonlinear.values_sparse_jacobian(workspace, mu, &mut values, &mut entries) {
        return Some((0, 0, f64::NAN, f64::NAN));
    }
    let mut sparse_row = vec![0.0; mu.len()];
    for row in 0..pattern.rows() {
        sparse_row.fill(0.0);
        let start = pattern.row_start(row);
        for (offset, &column) in pattern.row(row).iter().enumerate() {
            sparse_row[column] = entries[start + offset];
        }
        for (column, &sparse) in sparse_row.iter().enumerate() {
            let value = dense.get(row, column);
            let agree =
                (sparse - value).abs() <= options.consistency(sparse.abs().max(value.abs()));
            if !agree {
                return Some((row, column, sparse, value));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use mpc_core::{Constraints, DenseMatrix, JacobianPattern, NonlinearConstraints, Problem};

    use super::check_constraint_jacobian;
    use crate::GradientCheckOptions;

    /// g(µ) = [µ₀ µ₁, µ₂²] with the sparse pattern {0, 1}, {2}; `sparse_error` is added to the
    /// sparse form's ∂g₁/∂µ₂ only.
    struct Rows {
        constraints: Constraints,
        sides: [f64; 2],
        pattern: JacobianPattern,
        sparse_error: f64,
    }

    impl Rows {
        fn new(sparse_error: f64) -> Self {
            Self {
                constraints: Constraints::unconstrained(3),
                sides: [1.0, 1.0],
                pattern: JacobianPattern::new(3, vec![vec![0, 1], vec![2]]).unwrap(),
                sparse_error,
            }
        }
    }

    impl Problem for Rows {
        type Workspace = ();
        fn dimension(&self) -> usize {
            3
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.constraints
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            mu.iter().sum()
        }
        fn cost_gradient(&self, _: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
            gradient.fill(1.0);
            mu.iter().sum()
        }
        fn nonlinear_constraints(&self) -> Option<&dyn NonlinearConstraints<Workspace = ()>> {
            Some(self)
        }
    }

    impl NonlinearConstraints for Rows {
        type Workspace = ();
        fn constraint_count(&self) -> usize {
            2
        }
        fn lower(&self) -> &[f64] {
            &self.sides
        }
        fn upper(&self) -> &[f64] {
            &self.sides
        }
        fn values(&self, _: &mut (), mu: &[f64], values: &mut [f64]) {
            values.copy_from_slice(&[mu[0] * mu[1], mu[2] * mu[2]]);
        }
        fn values_jacobian(
            &self,
            workspace: &mut (),
            mu: &[f64],
            values: &mut [f64],
            jacobian: &mut DenseMatrix,
        ) {
            self.values(workspace, mu, values);
            jacobian.fill_zero();
            jacobian.set(0, 0, mu[1]);
            jacobian.set(0, 1, mu[0]);
            jacobian.set(1, 2, 2.0 * mu[2]);
        }
        fn jacobian_pattern(&self) -> Option<&JacobianPattern> {
            Some(&self.pattern)
        }
        fn values_sparse_jacobian(
            &self,
            workspace: &mut (),
            mu: &[f64],
            values: &mut [f64],
            jacobian_values: &mut [f64],
        ) -> bool {
            self.values(workspace, mu, values);
            jacobian_values.copy_from_slice(&[mu[1], mu[0], 2.0 * mu[2] + self.sparse_error]);
            true
        }
    }

    #[test]
    fn a_sparse_jacobian_that_differs_from_the_dense_one_fails() {
        let options = GradientCheckOptions::default();
        let mu = [0.5, -1.5, 2.0];
        let right = check_constraint_jacobian(&Rows::new(0.0), &mut (), &mu, &options)
            .unwrap()
            .unwrap();
        assert!(right.passed, "{right}");
        let wrong = check_constraint_jacobian(&Rows::new(1e-6), &mut (), &mu, &options)
            .unwrap()
            .unwrap();
        assert!(!wrong.passed && wrong.failures == 0, "{wrong}");
        let (row, column, sparse, dense) = wrong.sparse_mismatch.unwrap();
        assert_eq!((row, column, dense), (1, 2, 4.0));
        assert!((sparse - 4.000001).abs() < 1e-12);
        assert!(
            wrong.to_string().contains("values_sparse_jacobian"),
            "{wrong}"
        );
    }
}
