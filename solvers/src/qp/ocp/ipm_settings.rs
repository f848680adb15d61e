//! The settings and the report of [`OcpQpIpm`](super::OcpQpIpm).

use mpc_core::CoreError;

/// Settings of the Riccati interior point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OcpQpIpmSettings {
    /// Iteration limit.
    pub max_iterations: usize,
    /// Stop when the stationarity, dynamics and inequality residuals, each divided by
    /// `max(1, largest entry of the data it is measured against)` (the cost's linear terms, the
    /// gaps, the finite sides), are below it, and the complementarity is below
    /// `complementarity_tolerance`.
    pub tolerance: f64,
    /// Stop only when every side's complementarity `t_i λ_i` is below it. An active side is
    /// then within `complementarity_tolerance / λ_i` of its bound; a weakly active one (λ = 0)
    /// within about its square root.
    pub complementarity_tolerance: f64,
    /// The fraction of the distance to the boundary a step may take (τ in (0, 1)).
    pub fraction_to_boundary: f64,
    /// A multiplier above this bound, with the inequality residual still above the tolerance,
    /// ends the solve as [`OcpQpStatus::Infeasible`]: the multipliers of an interior point
    /// grow without bound on a QP with no feasible point.
    pub divergence_limit: f64,
    /// Added to every `R̄_k` of the Newton system (0 by default: the QP must be strictly convex in
    /// the inputs once the states are eliminated, as every Gauss-Newton OCP with input weights is).
    pub regularisation: f64,
    /// Start from the last solve's multipliers (and slacks at the new QP's distances to its
    /// sides), each at least 0.1, when the QP has the same sides as the last one; else from
    /// `t = max(distance, 1)`, `λ = 1`. The primal start is zero either way: in an SQP the step
    /// of the next subproblem is small when the last one was taken. A warm start that does not
    /// solve (or whose complementarity collapses first) is followed by a cold one. In
    /// [`crate::MultipleShootingSqp`] on the book's `ToGoal` it takes a third fewer interior-point
    /// iterations; on unrelated QPs it saves nothing.
    pub warm_start: bool,
}

impl Default for OcpQpIpmSettings {
    fn default() -> Self {
        Self {
            max_iterations: 50,
            tolerance: 1e-9,
            complementarity_tolerance: 1e-9,
            fraction_to_boundary: 0.995,
            divergence_limit: 1e12,
            regularisation: 0.0,
            warm_start: false,
        }
    }
}

impl OcpQpIpmSettings {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), CoreError> {
        let invalid = |field: &'static str, reason: &str| {
            Err(CoreError::InvalidSetting {
                field,
                reason: reason.into(),
            })
        };
        if self.max_iterations == 0 {
            return invalid("max_iterations", "must be at least 1");
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return invalid("tolerance", "must be finite and positive");
        }
        if !(self.complementarity_tolerance.is_finite() && self.complementarity_tolerance > 0.0) {
            return invalid("complementarity_tolerance", "must be finite and positive");
        }
        if !(self.fraction_to_boundary > 0.0 && self.fraction_to_boundary < 1.0) {
            return invalid("fraction_to_boundary", "must lie in (0, 1)");
        }
        if !(self.divergence_limit.is_finite() && self.divergence_limit > 1.0) {
            return invalid("divergence_limit", "must be finite and above 1");
        }
        if !(self.regularisation.is_finite() && self.regularisation >= 0.0) {
            return invalid("regularisation", "must be finite and non-negative");
        }
        Ok(())
    }
}

/// How a solve of [`OcpQpIpm`](super::OcpQpIpm) ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OcpQpStatus {
    /// Every residual below the tolerance.
    Solved,
    /// The residuals met the tolerance, but before the complementarity did, rounding in the
    /// barrier terms began to undo them: the point returned is the last one before that, as
    /// accurate as this QP allows in double precision (a tighter `complementarity_tolerance`
    /// than the data's conditioning supports).
    AccuracyLimit,
    /// The iteration limit was reached first.
    IterationLimit,
    /// The multipliers diverged while the inequalities stayed violated: no feasible point.
    Infeasible,
    /// `R̄_k` of the given stage was not positive definite: the QP is not strictly convex in the
    /// inputs (or the regularisation is too small).
    NotConvex {
        /// The stage whose factorisation failed.
        stage: usize,
    },
    /// A residual became NaN or infinite.
    NumericalFailure,
}

/// The residuals at the returned point (see [`OcpQpIpmSettings::tolerance`] for the scaling).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OcpQpResiduals {
    /// Stationarity of the Lagrangian, scaled.
    pub stationarity: f64,
    /// Dynamics `A x + B u + b − x_{k+1}`, scaled.
    pub dynamics: f64,
    /// The sides' residual `s(z) − t` (side value minus slack), scaled.
    pub inequality: f64,
    /// Mean complementarity `tᵀλ / m` (the barrier parameter µ).
    pub complementarity: f64,
    /// The largest `t_i λ_i` (what [`OcpQpIpmSettings::complementarity_tolerance`] bounds).
    pub largest_complementarity: f64,
}

/// What a solve of [`OcpQpIpm`](super::OcpQpIpm) did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OcpQpReport {
    /// How it ended.
    pub status: OcpQpStatus,
    /// Interior-point iterations (each one factorisation and two solves).
    pub iterations: usize,
    /// The residuals at the returned point.
    pub residuals: OcpQpResiduals,
}
