//! Settings shared by every solver.

use std::time::Duration;

use crate::CoreError;

/// Termination and globalisation settings common to every solver.
///
/// # Example
/// ```
/// use std::time::Duration;
/// use mpc_core::SolverSettings;
/// let settings = SolverSettings::default()
///     .with_tolerance(1e-10)
///     .with_max_iterations(50)
///     .with_time_limit(Some(Duration::from_micros(500)));
/// assert!(settings.validate().is_ok());
/// assert!(SolverSettings::default().with_tolerance(-1.0).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolverSettings {
    /// Optimality tolerance on the first-order residual (∞-norm). Default `1e-8`.
    pub tolerance: f64,
    /// Constraint violation accepted at a solution. Default `1e-9`.
    pub constraint_tolerance: f64,
    /// Maximum number of major iterations. Default `200`.
    pub max_iterations: usize,
    /// Relative step below which the solver stops as stalled. Default `1e-14`.
    pub step_tolerance: f64,
    /// Wall-time budget for one solve; `None` means no limit. Default `None`.
    pub time_limit: Option<Duration>,
}

impl Default for SolverSettings {
    fn default() -> Self {
        Self {
            tolerance: 1e-8,
            constraint_tolerance: 1e-9,
            max_iterations: 200,
            step_tolerance: 1e-14,
            time_limit: None,
        }
    }
}

impl SolverSettings {
    /// Sets [`SolverSettings::tolerance`].
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// Sets [`SolverSettings::constraint_tolerance`].
    pub fn with_constraint_tolerance(mut self, tolerance: f64) -> Self {
        self.constraint_tolerance = tolerance;
        self
    }

    /// Sets [`SolverSettings::max_iterations`].
    pub fn with_max_iterations(mut self, max_iterations: usize) -> Self {
        self.max_iterations = max_iterations;
        self
    }

    /// Sets [`SolverSettings::step_tolerance`].
    pub fn with_step_tolerance(mut self, step_tolerance: f64) -> Self {
        self.step_tolerance = step_tolerance;
        self
    }

    /// Sets [`SolverSettings::time_limit`].
    pub fn with_time_limit(mut self, time_limit: Option<Duration>) -> Self {
        self.time_limit = time_limit;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] naming the first bad field.
    pub fn validate(&self) -> Result<(), CoreError> {
        positive("tolerance", self.tolerance)?;
        positive("constraint_tolerance", self.constraint_tolerance)?;
        positive("step_tolerance", self.step_tolerance)?;
        if self.max_iterations == 0 {
            return Err(CoreError::InvalidSetting {
                field: "max_iterations",
                reason: "must be at least 1".into(),
            });
        }
        Ok(())
    }
}

/// Checks that a named setting is finite and strictly positive.
///
/// # Errors
/// [`CoreError::InvalidSetting`] naming `field`.
pub fn positive(field: &'static str, value: f64) -> Result<(), CoreError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(CoreError::InvalidSetting {
            field,
            reason: format!("must be finite and > 0, got {value}"),
        })
    }
}
