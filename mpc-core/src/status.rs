//! How a solve ended.

use std::fmt;

/// The outcome of one solve. Every status comes with the best finite iterate found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SolveStatus {
    /// The first-order optimality residual and the constraint violation are below tolerance.
    Converged,
    /// Progress stalled (no decrease possible within the step tolerance) short of the tolerance.
    Stalled,
    /// The iteration limit was reached.
    IterationLimit,
    /// The wall-time budget ran out.
    TimeLimit,
    /// The start could not be made feasible (the constraint set looks empty).
    InfeasibleStart,
    /// The iterates stopped at a point that locally minimises the constraint violation without
    /// satisfying the constraints (the nonlinear constraints look inconsistent near it);
    /// [`crate::SolveReport::worst_constraint`] names the most violated row.
    LocallyInfeasible,
    /// A non-finite cost or gradient, or a failed factorization, stopped the solver.
    NumericalFailure,
}

impl SolveStatus {
    /// Whether the returned iterate is a converged solution.
    pub fn is_converged(self) -> bool {
        self == SolveStatus::Converged
    }

    /// Whether the solve stopped by its own test or a budget (converged, stalled, iteration or
    /// time limit) rather than by a failure, so the iterate returned is the solver's best. It
    /// says nothing about feasibility: a budget can cut a solve short far from the constraints.
    /// Whether a controller may apply the iterate is [`crate::SolveReport::is_usable`].
    pub fn is_regular_stop(self) -> bool {
        matches!(
            self,
            SolveStatus::Converged
                | SolveStatus::Stalled
                | SolveStatus::IterationLimit
                | SolveStatus::TimeLimit
        )
    }
}

impl fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let text = match self {
            SolveStatus::Converged => "converged",
            SolveStatus::Stalled => "stalled",
            SolveStatus::IterationLimit => "iteration limit",
            SolveStatus::TimeLimit => "time limit",
            SolveStatus::InfeasibleStart => "infeasible start",
            SolveStatus::LocallyInfeasible => "locally infeasible",
            SolveStatus::NumericalFailure => "numerical failure",
        };
        f.write_str(text)
    }
}
