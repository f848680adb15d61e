//! Settings specific to the Clarabel-backed QP-SQP solver.

use mpc_core::{positive, CoreError};
use serde::{Deserialize, Serialize};

use crate::{CurvatureSettings, LineSearchSettings, QpForm};

/// Settings of [`crate::ClarabelSqp`] beyond the common [`mpc_core::SolverSettings`].
///
/// # Example
/// ```
/// use mpc_solvers::ClarabelSqpSettings;
/// let settings = ClarabelSqpSettings::default().with_qp_tolerance(1e-9).with_penalty_factor(3.0);
/// assert!(settings.validate().is_ok());
/// assert!(settings.with_penalty_factor(0.5).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ClarabelSqpSettings {
    /// Armijo line search on the ℓ1 merit function. Default [`LineSearchSettings::default`].
    pub line_search: LineSearchSettings,
    /// Curvature source and regularisation. Default [`CurvatureSettings::default`].
    pub curvature: CurvatureSettings,
    /// `ρ ≥ 1` in the penalty update `ν ← max(ν, ρ · ‖z‖∞)` of the merit `f + ν · ‖violation‖₁`,
    /// with `z` the QP multipliers. Default `2`.
    pub penalty_factor: f64,
    /// Clarabel's absolute and relative gap and feasibility tolerances for each QP subproblem
    /// (`tol_gap_abs`, `tol_gap_rel`, `tol_feas`, `tol_ktratio`); a solve uses the smaller of this
    /// and a tenth of its scaled optimality tolerance, so that the multipliers are accurate enough
    /// to certify it. Default `1e-10`.
    pub qp_tolerance: f64,
    /// Clarabel's interior-point iteration cap per QP subproblem. Default `100`.
    pub max_qp_iterations: u32,
    /// Active-set iteration cap of the final projection onto the feasible set (the polish that
    /// makes a converged iterate satisfy `constraint_tolerance`). Default `1000`.
    pub max_projection_iterations: usize,
    /// Relative feasibility tolerance of that projection (see
    /// [`crate::PgSqpSettings::qp_feasibility_tolerance`]). Default `1e-12`.
    pub projection_feasibility_tolerance: f64,
    /// The form of the QP subproblems. Default [`QpForm::Automatic`].
    #[serde(default)]
    pub qp_form: QpForm,
    /// Whether a QP subproblem whose unconstrained minimiser satisfies every constraint takes
    /// that minimiser without calling Clarabel (it is the QP's solution, with zero multipliers;
    /// a Riccati solve of the stage model or a solve with the condensed curvature's Cholesky
    /// factors), until the first one that does not (or cannot be computed) in a solve. Off:
    /// Clarabel solves every QP.
    /// Default `true`.
    #[serde(default = "enabled")]
    pub unconstrained_steps: bool,
}

/// The serde default of [`ClarabelSqpSettings::unconstrained_steps`].
fn enabled() -> bool {
    true
}

impl Default for ClarabelSqpSettings {
    fn default() -> Self {
        Self {
            line_search: LineSearchSettings::default(),
            curvature: CurvatureSettings::default(),
            penalty_factor: 2.0,
            qp_tolerance: 1e-10,
            max_qp_iterations: 100,
            max_projection_iterations: 1000,
            projection_feasibility_tolerance: 1e-12,
            qp_form: QpForm::Automatic,
            unconstrained_steps: true,
        }
    }
}

impl ClarabelSqpSettings {
    /// Sets [`ClarabelSqpSettings::line_search`].
    pub fn with_line_search(mut self, line_search: LineSearchSettings) -> Self {
        self.line_search = line_search;
        self
    }

    /// Sets [`ClarabelSqpSettings::curvature`].
    pub fn with_curvature(mut self, curvature: CurvatureSettings) -> Self {
        self.curvature = curvature;
        self
    }

    /// Sets [`ClarabelSqpSettings::penalty_factor`].
    pub fn with_penalty_factor(mut self, penalty_factor: f64) -> Self {
        self.penalty_factor = penalty_factor;
        self
    }

    /// Sets [`ClarabelSqpSettings::qp_tolerance`].
    pub fn with_qp_tolerance(mut self, qp_tolerance: f64) -> Self {
        self.qp_tolerance = qp_tolerance;
        self
    }

    /// Sets [`ClarabelSqpSettings::max_qp_iterations`].
    pub fn with_max_qp_iterations(mut self, max_qp_iterations: u32) -> Self {
        self.max_qp_iterations = max_qp_iterations;
        self
    }

    /// Sets [`ClarabelSqpSettings::max_projection_iterations`].
    pub fn with_max_projection_iterations(mut self, max_projection_iterations: usize) -> Self {
        self.max_projection_iterations = max_projection_iterations;
        self
    }

    /// Sets [`ClarabelSqpSettings::projection_feasibility_tolerance`].
    pub fn with_projection_feasibility_tolerance(mut self, tolerance: f64) -> Self {
        self.projection_feasibility_tolerance = tolerance;
        self
    }

    /// Sets [`ClarabelSqpSettings::qp_form`].
    pub fn with_qp_form(mut self, qp_form: QpForm) -> Self {
        self.qp_form = qp_form;
        self
    }

    /// Sets [`ClarabelSqpSettings::unconstrained_steps`].
    pub fn with_unconstrained_steps(mut self, unconstrained_steps: bool) -> Self {
        self.unconstrained_steps = unconstrained_steps;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] naming the first bad field.
    pub fn validate(&self) -> Result<(), CoreError> {
        self.line_search.validate()?;
        self.curvature.validate()?;
        positive("penalty_factor", self.penalty_factor)?;
        if self.penalty_factor < 1.0 {
            return Err(CoreError::InvalidSetting {
                field: "penalty_factor",
                reason: format!("must be ≥ 1, got {}", self.penalty_factor),
            });
        }
        positive("qp_tolerance", self.qp_tolerance)?;
        if self.max_qp_iterations == 0 {
            return Err(CoreError::InvalidSetting {
                field: "max_qp_iterations",
                reason: "must be at least 1".into(),
            });
        }
        if self.max_projection_iterations == 0 {
            return Err(CoreError::InvalidSetting {
                field: "max_projection_iterations",
                reason: "must be at least 1".into(),
            });
        }
        positive(
            "projection_feasibility_tolerance",
            self.projection_feasibility_tolerance,
        )
    }
}
