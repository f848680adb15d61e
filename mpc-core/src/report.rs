//! What a solve reports.

use std::time::Duration;

use crate::{ConstraintRow, SolveStatus};

/// The report of one solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveReport {
    /// How the solve ended.
    pub status: SolveStatus,
    /// Cost `f(µ)` at the returned iterate.
    pub cost: f64,
    /// First-order optimality residual at the returned iterate (∞-norm of the projected gradient
    /// or of the Lagrangian gradient, as the solver documents).
    pub optimality: f64,
    /// Largest constraint violation at the returned iterate (bounds, linear and nonlinear rows).
    pub max_violation: f64,
    /// The most violated constraint at the returned iterate, when the violation exceeds the
    /// solve's `constraint_tolerance` (solvers that do not track rows leave it `None`).
    pub worst_constraint: Option<ConstraintRow>,
    /// Major iterations taken.
    pub iterations: usize,
    /// Cost-only evaluations.
    pub cost_evaluations: usize,
    /// Gradient evaluations (including those that also returned the cost or curvature).
    pub gradient_evaluations: usize,
    /// Wall time of the solve.
    pub elapsed: Duration,
    /// The `constraint_tolerance` the solve ran with: [`SolveReport::is_usable`] asks
    /// `max_violation` to be within it. 0 from [`SolveReport::new`], for a solver that sets none.
    pub constraint_tolerance: f64,
}

impl SolveReport {
    /// A report for a solve that has not taken any iteration yet.
    pub fn new(status: SolveStatus) -> Self {
        Self {
            status,
            cost: f64::NAN,
            optimality: f64::INFINITY,
            max_violation: f64::INFINITY,
            worst_constraint: None,
            iterations: 0,
            cost_evaluations: 0,
            gradient_evaluations: 0,
            elapsed: Duration::ZERO,
            constraint_tolerance: 0.0,
        }
    }

    /// Whether a controller may apply the returned iterate: the solve stopped regularly
    /// ([`SolveStatus::is_regular_stop`]: converged, stalled, or at its iteration or time
    /// budget), its cost is finite, and its largest constraint violation (bounds, linear and
    /// nonlinear rows) is within `constraint_tolerance`. An iterate cut short by a budget far from
    /// feasibility is not usable, whatever its status.
    pub fn is_usable(&self) -> bool {
        self.status.is_regular_stop()
            && self.cost.is_finite()
            && self.max_violation <= self.constraint_tolerance
    }
}
