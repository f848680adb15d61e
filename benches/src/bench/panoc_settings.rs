//! Settings of the PANOC peer solver.

use mpc_core::{positive, CoreError};

/// Settings of [`crate::bench::PanocSolver`].
///
/// PANOC's termination test is its own (the fixed-point residual ‖µ − T_γ(µ)‖/γ of the
/// forward-backward envelope, absolute) and not comparable to the SQP solvers' scaled first-order
/// residual, so it has its own tolerance: the default is tight enough that PANOC reaches the cost
/// the SQP solvers reach on the PPFC states at h_p = 8 (relative cost gap ≤ 1e-6); see
/// [`PanocSettings::for_horizon`] for other horizons.
///
/// The wall-time budget and the iteration caps of [`mpc_core::SolverSettings`] still apply:
/// `time_limit` bounds the augmented Lagrangian loop, `max_iterations` is not used (PANOC counts
/// inner iterations in the thousands; see [`PanocSettings::max_inner_iterations`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanocSettings {
    /// Target ε of the inner PANOC solves (absolute fixed-point residual). Default `1e-5`.
    pub tolerance: f64,
    /// δ of the augmented Lagrangian loop: the accepted infeasibility of `l ≤ Aµ + c ≤ u`
    /// (rad, rad/s). Default `1e-6`.
    pub constraint_tolerance: f64,
    /// L-BFGS memory of PANOC. Default `10`.
    pub lbfgs_memory: usize,
    /// Iteration cap of each inner PANOC solve. Default `5000`.
    pub max_inner_iterations: usize,
    /// Iteration cap of the augmented Lagrangian loop. Default `20`.
    pub max_outer_iterations: usize,
    /// Initial penalty c₀ of the augmented Lagrangian. Default `1e3`.
    pub initial_penalty: f64,
    /// Factor by which the penalty grows when the infeasibility does not drop enough. Default `5`.
    pub penalty_update_factor: f64,
}

impl Default for PanocSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-5,
            constraint_tolerance: 1e-6,
            lbfgs_memory: 10,
            max_inner_iterations: 5000,
            max_outer_iterations: 20,
            initial_penalty: 1e3,
            penalty_update_factor: 5.0,
        }
    }
}

impl PanocSettings {
    /// The settings the benchmark uses at horizon `horizon`: the defaults with the tolerance
    /// `1e-5 · (8 / h_p)²`, the loosest of that form that reaches the SQP solvers' cost on the
    /// default scenario's states (mean relative cost gap ≤ 1e-6) at h_p = 4 … 32: PANOC's
    /// absolute fixed-point residual must shrink as the horizon (and the conditioning of the
    /// OCP) grows.
    pub fn for_horizon(horizon: usize) -> Self {
        let ratio = 8.0 / horizon.max(1) as f64;
        Self::default().with_tolerance(1e-5 * ratio * ratio)
    }

    /// Sets [`PanocSettings::tolerance`].
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] naming the first bad field.
    pub fn validate(&self) -> Result<(), CoreError> {
        positive("tolerance", self.tolerance)?;
        positive("constraint_tolerance", self.constraint_tolerance)?;
        positive("initial_penalty", self.initial_penalty)?;
        for (field, value) in [
            ("lbfgs_memory", self.lbfgs_memory),
            ("max_inner_iterations", self.max_inner_iterations),
            ("max_outer_iterations", self.max_outer_iterations),
        ] {
            if value == 0 {
                return Err(CoreError::InvalidSetting {
                    field,
                    reason: "must be at least 1".into(),
                });
            }
        }
        if !(self.penalty_update_factor.is_finite() && self.penalty_update_factor > 1.0 + 1e-12) {
            return Err(CoreError::InvalidSetting {
                field: "penalty_update_factor",
                reason: format!("must be finite and > 1, got {}", self.penalty_update_factor),
            });
        }
        Ok(())
    }
}
