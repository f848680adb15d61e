//! The QP subproblem of an SQP iteration behind one interface, so that the nonlinear-constraint
//! SQP ([`crate::merit_sqp`]) runs on the in-crate dual active-set QP (PG-SQP) and on Clarabel
//! (Clarabel-SQP) with the same rules.

use std::time::Instant;

use clarabel::solver::DefaultSettings;
use mpc_core::Constraints;

use crate::cholesky::DenseCholesky;
use crate::clarabel_qp::{ClarabelOutcome, ClarabelQp, QpCurvature};
use crate::curvature_model::CurvatureModel;
use crate::dual_active_set_qp::{DualActiveSetQp, QpError, QpHessian};

/// The QP's Hessian.
#[derive(Clone, Copy)]
pub(crate) enum SubproblemHessian<'a> {
    /// The curvature model's factored matrix plus its shift (`n × n`).
    Model(&'a CurvatureModel),
    /// The elastic subproblem's `diag(B + δI, σI)` over `(d, s⁺, s⁻)`: the model's factored
    /// matrix and shift, then `slack_curvature` on the `2p` slack variables.
    Elastic {
        /// The curvature model of the `n` step variables.
        model: &'a CurvatureModel,
        /// `σ > 0`, the curvature given to each slack.
        slack_curvature: f64,
    },
}

/// How a QP solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SubproblemOutcome {
    /// Solved; the solution and multipliers are available.
    Solved,
    /// The constraints are inconsistent.
    Infeasible,
    /// The deadline passed.
    TimeLimit,
    /// Any other failure (iteration cap, non-finite data, a failed factorisation).
    Failed,
}

/// A QP solver for `min ½xᵀHx + gᵀx` over a [`Constraints`] set shifted to a point.
pub(crate) trait SubproblemQp {
    /// Solves the QP of `hessian`, `gradient`, and `set` shifted to `point` (steps `x = µ − point`).
    fn solve(
        &mut self,
        hessian: SubproblemHessian<'_>,
        set: &Constraints,
        point: &[f64],
        gradient: &[f64],
    ) -> SubproblemOutcome;

    /// The last solution.
    fn solution(&self) -> &[f64];

    /// Moves the last solution's entries onto bounds the QP holds active, where its method stops
    /// short of them (an interior point); a no-op for active-set methods.
    fn polish(&self, step: &mut [f64]);

    /// The first-order residual at `x = 0` with the last solve's multipliers (`work`: one entry
    /// per variable).
    fn kkt_residual_at_origin(&mut self, gradient: &[f64], work: &mut [f64]) -> f64;

    /// The largest multiplier magnitude of the last solve.
    fn multiplier_norm(&self) -> f64;

    /// The last solve's linear-row multipliers `y` (`g + Hx = Σ y_r a_r + …`).
    fn row_multipliers(&self, out: &mut [f64]);

    /// A wall-clock deadline for the following solves (`None`: none).
    fn set_deadline(&mut self, deadline: Option<Instant>);

    /// Solves the following QPs more accurately, if the method is inexact and can: returns
    /// whether it tightened (an exact method never does).
    fn tighten(&mut self) -> bool {
        false
    }

    /// How far the solution's constraint values may be from exact, per row (0 for an exact
    /// method; an interior-point method's feasibility tolerance).
    fn row_accuracy(&self) -> f64;
}

/// `diag(B + δI, σI)` (column-major, `(n + 2p)²`) of an elastic subproblem into `out`.
fn assemble_elastic(model: &CurvatureModel, dimension: usize, slack: f64, out: &mut Vec<f64>) {
    let n = (model.factored_matrix().len() as f64).sqrt().round() as usize;
    out.clear();
    out.resize(dimension * dimension, 0.0);
    for col in 0..n {
        out[col * dimension..col * dimension + n]
            .copy_from_slice(&model.factored_matrix()[col * n..(col + 1) * n]);
        out[col * dimension + col] += model.shift();
    }
    for i in n..dimension {
        out[i * dimension + i] = slack;
    }
}

/// The in-crate dense dual active-set QP as a subproblem solver.
pub(crate) struct DualSubproblem {
    qp: DualActiveSetQp,
    cholesky: DenseCholesky,
    matrix: Vec<f64>,
    feasibility_tolerance: f64,
    max_iterations: usize,
}

impl DualSubproblem {
    /// A solver with the QP's feasibility tolerance and iteration cap.
    pub(crate) fn new(feasibility_tolerance: f64, max_iterations: usize) -> Self {
        Self {
            qp: DualActiveSetQp::new(),
            cholesky: DenseCholesky::new(),
            matrix: Vec::new(),
            feasibility_tolerance,
            max_iterations,
        }
    }

    /// Sets the feasibility tolerance and the iteration cap of the following solves.
    pub(crate) fn configure(&mut self, feasibility_tolerance: f64, max_iterations: usize) {
        self.feasibility_tolerance = feasibility_tolerance;
        self.max_iterations = max_iterations;
    }
}

impl SubproblemQp for DualSubproblem {
    fn solve(
        &mut self,
        hessian: SubproblemHessian<'_>,
        set: &Constraints,
        point: &[f64],
        gradient: &[f64],
    ) -> SubproblemOutcome {
        let dimension = point.len();
        self.qp.resize(dimension, set.linear_rows());
        self.qp
            .configure(self.feasibility_tolerance, self.max_iterations);
        self.qp.load_matrix(set.linear());
        self.qp.load_shifted(set, point);
        let factor = match hessian {
            SubproblemHessian::Model(model) => model.cholesky(),
            SubproblemHessian::Elastic {
                model,
                slack_curvature,
            } => {
                assemble_elastic(model, dimension, slack_curvature, &mut self.matrix);
                self.cholesky.resize(dimension);
                if !self.cholesky.factor(&self.matrix, 0.0, 0.0) {
                    return SubproblemOutcome::Failed;
                }
                &self.cholesky
            }
        };
        match self.qp.solve(QpHessian::Factored(factor), gradient) {
            Ok(()) => SubproblemOutcome::Solved,
            Err(QpError::Infeasible) => SubproblemOutcome::Infeasible,
            Err(QpError::TimeLimit) => SubproblemOutcome::TimeLimit,
            Err(QpError::IterationLimit | QpError::NonFinite) => SubproblemOutcome::Failed,
        }
    }

    fn solution(&self) -> &[f64] {
        self.qp.solution()
    }

    fn polish(&self, _step: &mut [f64]) {}

    fn kkt_residual_at_origin(&mut self, gradient: &[f64], work: &mut [f64]) -> f64 {
        self.qp.kkt_residual_at_origin(gradient, work)
    }

    fn multiplier_norm(&self) -> f64 {
        self.qp.multiplier_norm()
    }

    fn row_multipliers(&self, out: &mut [f64]) {
        self.qp.row_multipliers(out);
    }

    fn set_deadline(&mut self, deadline: Option<Instant>) {
        self.qp.set_deadline(deadline);
    }

    fn row_accuracy(&self) -> f64 {
        0.0
    }
}

/// Clarabel's interior-point method as a subproblem solver.
pub(crate) struct ClarabelSubproblem {
    qp: ClarabelQp,
    settings: DefaultSettings<f64>,
    matrix: Vec<f64>,
    deadline: Option<Instant>,
}

impl ClarabelSubproblem {
    /// A solver with the given Clarabel settings.
    pub(crate) fn new(settings: DefaultSettings<f64>) -> Self {
        Self {
            qp: ClarabelQp::new(),
            settings,
            matrix: Vec::new(),
            deadline: None,
        }
    }

    /// Replaces the Clarabel settings of the following solves.
    pub(crate) fn set_settings(&mut self, settings: DefaultSettings<f64>) {
        self.settings = settings;
    }
}

impl SubproblemQp for ClarabelSubproblem {
    fn solve(
        &mut self,
        hessian: SubproblemHessian<'_>,
        set: &Constraints,
        point: &[f64],
        gradient: &[f64],
    ) -> SubproblemOutcome {
        if let Some(deadline) = self.deadline {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return SubproblemOutcome::TimeLimit;
            }
            self.settings.time_limit = left.as_secs_f64();
        }
        let (matrix, shift) = match hessian {
            SubproblemHessian::Model(model) => (model.factored_matrix(), model.shift()),
            SubproblemHessian::Elastic {
                model,
                slack_curvature,
            } => {
                assemble_elastic(model, point.len(), slack_curvature, &mut self.matrix);
                (self.matrix.as_slice(), 0.0)
            }
        };
        match self.qp.solve(
            set,
            point,
            QpCurvature::Condensed { matrix, shift },
            gradient,
            &self.settings,
        ) {
            ClarabelOutcome::Solved => SubproblemOutcome::Solved,
            ClarabelOutcome::Infeasible => SubproblemOutcome::Infeasible,
            ClarabelOutcome::TimeLimit => SubproblemOutcome::TimeLimit,
            ClarabelOutcome::Failed => SubproblemOutcome::Failed,
        }
    }

    fn solution(&self) -> &[f64] {
        self.qp.solution()
    }

    fn polish(&self, step: &mut [f64]) {
        self.qp.snap_to_active_bounds(step);
    }

    fn kkt_residual_at_origin(&mut self, gradient: &[f64], work: &mut [f64]) -> f64 {
        self.qp.kkt_residual_at_origin(gradient, work)
    }

    fn multiplier_norm(&self) -> f64 {
        self.qp.multiplier_norm()
    }

    fn row_multipliers(&self, out: &mut [f64]) {
        self.qp.row_multipliers(out);
    }

    fn set_deadline(&mut self, deadline: Option<Instant>) {
        self.deadline = deadline;
    }

    fn row_accuracy(&self) -> f64 {
        self.settings.tol_feas
    }

    /// Divides the gap and feasibility tolerances by 100, down to [`TIGHTEST_TOLERANCE`].
    fn tighten(&mut self) -> bool {
        if self.settings.tol_feas <= TIGHTEST_TOLERANCE {
            return false;
        }
        let tolerance = (0.01 * self.settings.tol_feas).max(TIGHTEST_TOLERANCE);
        self.settings.tol_gap_abs = tolerance;
        self.settings.tol_gap_rel = tolerance;
        self.settings.tol_feas = tolerance;
        self.settings.tol_ktratio = tolerance.max(1e-12);
        true
    }
}

/// The tightest tolerance [`SubproblemQp::tighten`] takes Clarabel's subproblems to, a few
/// hundred ulps above round-off.
const TIGHTEST_TOLERANCE: f64 = 1e-14;
