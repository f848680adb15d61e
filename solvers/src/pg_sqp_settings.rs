//! Settings specific to the projected-gradient SQP solver.

use mpc_core::{positive, CoreError};
use serde::{Deserialize, Serialize};

use crate::{CurvatureSettings, LineSearchSettings};

/// Settings of [`crate::PgSqp`] beyond the common [`mpc_core::SolverSettings`].
///
/// # Example
/// ```
/// use mpc_solvers::{CurvatureChoice, CurvatureSettings, PgSqpSettings};
/// let settings = PgSqpSettings::default()
///     .with_max_qp_iterations(200)
///     .with_curvature(CurvatureSettings::default().with_choice(CurvatureChoice::Bfgs));
/// assert!(settings.validate().is_ok());
/// assert!(settings.with_qp_feasibility_tolerance(0.0).validate().is_err());
/// assert!(settings.with_factor_reuse(1.0).validate().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PgSqpSettings {
    /// Armijo line search on the cost. Default [`LineSearchSettings::default`].
    pub line_search: LineSearchSettings,
    /// Curvature source and regularisation. Default [`CurvatureSettings::default`].
    pub curvature: CurvatureSettings,
    /// Cap on the active-set changes of one QP subproblem; a QP that hits it is replaced by a
    /// projected-gradient step. Default `1000`.
    pub max_qp_iterations: usize,
    /// Relative feasibility tolerance of the QP: a constraint `nᵀx ≥ b` counts as violated when
    /// `b − nᵀx > tol · (1 + |b| + Σᵢ|nᵢxᵢ|)` (unitless, a multiple of the rounding error).
    /// Default `1e-12`.
    pub qp_feasibility_tolerance: f64,
    /// Whether a problem's [`mpc_core::StageStructure`] is used (Riccati steps, see
    /// [`crate::PgSqp`]) under [`crate::CurvatureChoice::Automatic`]. Default `true`.
    #[serde(default = "stage_structure_default")]
    pub stage_structure: bool,
    /// Contraction that lets the next iteration reuse the Riccati factors (a simplified-Newton
    /// step, see [`crate::PgSqp`]). An iteration whose step was the Riccati step ends by
    /// evaluating only `f` and `∇f` at the new iterate `µ₊`; when `‖∇f(µ₊)‖∞ ≤ factor_reuse ·
    /// ‖∇f(µ)‖∞` (or `∇f(µ₊)` already meets the tolerance) the next iteration solves with the
    /// factors it has, otherwise the stage model at `µ₊` is evaluated and factored. `0` turns
    /// reuse off. Unitless, in `[0, 1)`. Default `0.1`.
    #[serde(default = "factor_reuse_default")]
    pub factor_reuse: f64,
    /// `ρ > 0` in the penalty update `ν ← max(ν, ρ · ‖y‖∞)` of the ℓ1 merit `f + ν · ‖violation‖₁`
    /// used for problems with nonlinear constraints (`y` the QP multipliers; `ρ > 1` makes the
    /// merit exact). Unitless. Default `2`.
    #[serde(default = "penalty_factor_default")]
    pub penalty_factor: f64,
}

fn penalty_factor_default() -> f64 {
    2.0
}

fn stage_structure_default() -> bool {
    true
}

fn factor_reuse_default() -> f64 {
    0.1
}

impl Default for PgSqpSettings {
    fn default() -> Self {
        Self {
            line_search: LineSearchSettings::default(),
            curvature: CurvatureSettings::default(),
            max_qp_iterations: 1000,
            qp_feasibility_tolerance: 1e-12,
            stage_structure: true,
            factor_reuse: factor_reuse_default(),
            penalty_factor: penalty_factor_default(),
        }
    }
}

impl PgSqpSettings {
    /// Sets [`PgSqpSettings::line_search`].
    pub fn with_line_search(mut self, line_search: LineSearchSettings) -> Self {
        self.line_search = line_search;
        self
    }

    /// Sets [`PgSqpSettings::curvature`].
    pub fn with_curvature(mut self, curvature: CurvatureSettings) -> Self {
        self.curvature = curvature;
        self
    }

    /// Sets [`PgSqpSettings::max_qp_iterations`].
    pub fn with_max_qp_iterations(mut self, max_qp_iterations: usize) -> Self {
        self.max_qp_iterations = max_qp_iterations;
        self
    }

    /// Sets [`PgSqpSettings::qp_feasibility_tolerance`].
    pub fn with_qp_feasibility_tolerance(mut self, qp_feasibility_tolerance: f64) -> Self {
        self.qp_feasibility_tolerance = qp_feasibility_tolerance;
        self
    }

    /// Sets [`PgSqpSettings::stage_structure`].
    pub fn with_stage_structure(mut self, stage_structure: bool) -> Self {
        self.stage_structure = stage_structure;
        self
    }

    /// Sets [`PgSqpSettings::factor_reuse`].
    pub fn with_factor_reuse(mut self, factor_reuse: f64) -> Self {
        self.factor_reuse = factor_reuse;
        self
    }

    /// Sets [`PgSqpSettings::penalty_factor`].
    pub fn with_penalty_factor(mut self, penalty_factor: f64) -> Self {
        self.penalty_factor = penalty_factor;
        self
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] naming the first bad field.
    pub fn validate(&self) -> Result<(), CoreError> {
        self.line_search.validate()?;
        self.curvature.validate()?;
        if self.max_qp_iterations == 0 {
            return Err(CoreError::InvalidSetting {
                field: "max_qp_iterations",
                reason: "must be at least 1".into(),
            });
        }
        if !(0.0..1.0).contains(&self.factor_reuse) {
            return Err(CoreError::InvalidSetting {
                field: "factor_reuse",
                reason: format!("must be in [0, 1), got {}", self.factor_reuse),
            });
        }
        positive("penalty_factor", self.penalty_factor)?;
        positive("qp_feasibility_tolerance", self.qp_feasibility_tolerance)
    }
}
