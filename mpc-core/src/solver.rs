//! The solver interface.

use std::time::Duration;

use crate::constraints::check_interval;
use crate::{CoreError, Problem, SolveReport, SolverSettings};

/// A solver for [`Problem`]s: `solve(problem, warm start, settings) → report`.
///
/// A solver owns its buffers and sizes them on the first solve of a given problem size; later
/// solves of that size do not allocate. Solvers are generic over the problem at compile time; the
/// `mpc-solvers` crate offers a run-time choice by name.
///
/// # Contract
/// - `mu` holds the warm start on entry and the returned iterate on exit; the iterate is always
///   finite (on failure, the best finite iterate seen, or the warm start).
/// - Set-up mistakes (a `mu` of the wrong length, invalid settings) are `Err`; everything that
///   happens during the solve is a [`crate::SolveStatus`] in the report.
pub trait Solver {
    /// A short, stable name (e.g. `"pg-sqp"`).
    fn name(&self) -> &'static str;

    /// Solves `problem` from the warm start in `mu`, writing the result back into `mu`.
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] when `mu` does not have [`Problem::dimension`] entries
    /// (or the nonlinear constraints' sides or Jacobian pattern not one per row);
    /// [`CoreError::InvalidSetting`] for invalid settings; [`CoreError::NonFinite`] or
    /// [`CoreError::EmptyInterval`] for a nonlinear row's sides (a NaN, `l > u`).
    fn solve<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> Result<SolveReport, CoreError>;

    /// The preparation phase of a real-time iteration scheme: the work of the next
    /// [`Solver::solve`] from `mu` that does not depend on the data the caller sets between the
    /// two (the measured state), done now, with the problem's data set to a prediction of it.
    /// Returns the phase's wall time, or `None` (the default, doing nothing) for a solver
    /// without such a split.
    ///
    /// # Errors
    /// As [`Solver::solve`].
    fn prepare<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
    ) -> Result<Option<Duration>, CoreError> {
        let _ = (problem, workspace, mu);
        Ok(None)
    }
}

/// Checks the arguments every [`Solver::solve`] receives.
///
/// # Errors
/// As [`Solver::solve`].
pub fn check_solve_arguments<P: Problem>(
    problem: &P,
    mu: &[f64],
    settings: &SolverSettings,
) -> Result<(), CoreError> {
    settings.validate()?;
    let dimension = problem.dimension();
    if mu.len() != dimension {
        return Err(CoreError::DimensionMismatch {
            what: "warm start µ",
            expected: dimension,
            found: mu.len(),
        });
    }
    if problem.constraints().dimension() != dimension {
        return Err(CoreError::DimensionMismatch {
            what: "constraint set",
            expected: dimension,
            found: problem.constraints().dimension(),
        });
    }
    if let Some(index) = mu.iter().position(|m| !m.is_finite()) {
        return Err(CoreError::NonFinite {
            what: "warm start µ",
            index,
            value: mu[index],
        });
    }
    if let Some(nonlinear) = problem.nonlinear_constraints() {
        let rows = nonlinear.constraint_count();
        check_interval(
            "nonlinear constraints",
            nonlinear.lower(),
            nonlinear.upper(),
            rows,
        )?;
        if let Some(pattern) = nonlinear.jacobian_pattern() {
            for (what, expected, found) in [
                (
                    "nonlinear constraint Jacobian pattern rows",
                    rows,
                    pattern.rows(),
                ),
                (
                    "nonlinear constraint Jacobian pattern columns",
                    dimension,
                    pattern.cols(),
                ),
            ] {
                if expected != found {
                    return Err(CoreError::DimensionMismatch {
                        what,
                        expected,
                        found,
                    });
                }
            }
        }
    }
    Ok(())
}
