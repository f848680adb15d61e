//! SQP for problems with nonlinear constraints `l ≤ g(µ) ≤ u`, shared by both SQP solvers: the
//! linearised constraints in each QP, an ℓ1 merit line search that accepts infeasible iterates,
//! a second-order correction, and an elastic QP (Sℓ1QP) when the linearisation is inconsistent.

use std::time::Instant;

use mpc_core::{
    Constraints, CoreError, CurvatureKind, DenseMatrix, NonlinearConstraints, Problem, SolveReport,
    SolveStatus, SolverSettings,
};

use crate::curvature_model::{relative_scale, CurvatureModel};
use crate::dual_active_set_qp::DualActiveSetQp;
use crate::line_search::{backtrack_within, noise_allowance, LineSearchOutcome};
use crate::linearized_constraints::{l1_violation, worst_row, LinearizedConstraints};
use crate::sqp_driver::{project_start, secant_pair, stop_before_step, SqpRules};
use crate::subproblem::{SubproblemHessian, SubproblemOutcome, SubproblemQp};
use crate::vectors::{all_finite, dot, norm_inf};
use crate::{CurvatureChoice, CurvatureSource};

/// Largest factor by which the elastic subproblem raises the penalty in one iteration, and the
/// penalty beyond which it is not raised further.
const MAX_ELASTIC_RAISES: usize = 4;
const MAX_PENALTY: f64 = 1e12;

/// Multipliers beyond this multiple of `max(1, ‖∇f‖∞)` mean the linearised constraints are
/// nearly inconsistent (their gradients nearly vanish or nearly oppose one another): the step
/// is then taken from the elastic QP, whose multipliers the penalty bounds.
const LARGE_MULTIPLIERS: f64 = 1e8;

/// Feasible iterations without a 10 % fall of the KKT residual after which an inexact QP is
/// solved more accurately ([`SubproblemQp::tighten`]).
const STAGNANT_ITERATIONS: usize = 10;

/// Consecutive infeasible iterations at which the violation is stationary and does not fall
/// before the solve reports [`SolveStatus::LocallyInfeasible`].
const STUCK_ITERATIONS: usize = 3;

/// The state of the nonlinear-constraint SQP, owned by a solver and reused across solves.
pub(crate) struct MeritSqp<Q: SubproblemQp> {
    linearized: LinearizedConstraints,
    qp: Q,
    elastic_qp: Q,
    projection: DualActiveSetQp,
    curvature: CurvatureModel,
    gradient: Vec<f64>,
    previous_gradient: Vec<f64>,
    step: Vec<f64>,
    trial: Vec<f64>,
    work: Vec<f64>,
    elastic_gradient: Vec<f64>,
    elastic_work: Vec<f64>,
    multipliers: Vec<f64>,
    weights: Vec<f64>,
    correction: Vec<f64>,
    previous_jacobian: DenseMatrix,
    probe: DenseMatrix,
    source: Option<CurvatureSource>,
    constraint_curvature: bool,
    elastic_steps: usize,
    corrections: usize,
}

impl<Q: SubproblemQp> MeritSqp<Q> {
    /// A state whose subproblems are solved by `qp` and, for the elastic subproblem, `elastic_qp`
    /// (two instances, so that neither changes size between iterations).
    pub(crate) fn new(qp: Q, elastic_qp: Q) -> Self {
        Self {
            linearized: LinearizedConstraints::new(),
            qp,
            elastic_qp,
            projection: DualActiveSetQp::new(),
            curvature: CurvatureModel::new(),
            gradient: Vec::new(),
            previous_gradient: Vec::new(),
            step: Vec::new(),
            trial: Vec::new(),
            work: Vec::new(),
            elastic_gradient: Vec::new(),
            elastic_work: Vec::new(),
            multipliers: Vec::new(),
            weights: Vec::new(),
            correction: Vec::new(),
            previous_jacobian: DenseMatrix::zeros(0, 0),
            probe: DenseMatrix::zeros(0, 0),
            source: None,
            constraint_curvature: false,
            elastic_steps: 0,
            corrections: 0,
        }
    }

    /// Both subproblem solvers, to configure them.
    pub(crate) fn subproblems_mut(&mut self) -> (&mut Q, &mut Q) {
        (&mut self.qp, &mut self.elastic_qp)
    }

    /// The curvature source of the last solve.
    pub(crate) fn curvature_source(&self) -> Option<CurvatureSource> {
        self.source
    }

    /// The multipliers `y` of the nonlinear rows at the returned iterate (from its last QP, in
    /// the convention `∇f = Σ yᵢ ∇gᵢ + …`: `yᵢ > 0` when the lower side holds, `< 0` the upper).
    pub(crate) fn nonlinear_multipliers(&self) -> &[f64] {
        &self.multipliers[self.multipliers.len() - self.linearized.count()..]
    }

    /// The multipliers of the problem's linear rows at the returned iterate (same convention).
    pub(crate) fn linear_multipliers(&self) -> &[f64] {
        &self.multipliers[..self.multipliers.len() - self.linearized.count()]
    }

    /// Iterations of the last solve that took an elastic (feasibility-restoring) step.
    pub(crate) fn elastic_steps(&self) -> usize {
        self.elastic_steps
    }

    /// Second-order corrections accepted in the last solve.
    pub(crate) fn corrections(&self) -> usize {
        self.corrections
    }

    fn resize(&mut self, n: usize, r: usize, p: usize, qp_tolerance: f64, qp_iterations: usize) {
        for (buffer, len) in [
            (&mut self.gradient, n),
            (&mut self.previous_gradient, n),
            (&mut self.step, n),
            (&mut self.trial, n),
            (&mut self.work, n),
            (&mut self.elastic_gradient, n + 2 * p),
            (&mut self.elastic_work, n + 2 * p),
            (&mut self.multipliers, r + p),
            (&mut self.weights, p),
            (&mut self.correction, p),
        ] {
            if buffer.len() != len {
                buffer.clear();
                buffer.resize(len, 0.0);
            }
        }
        if self.previous_jacobian.rows() != p || self.previous_jacobian.cols() != n {
            self.previous_jacobian.resize_zeroed(p, n);
        }
        if self.probe.rows() != n {
            self.probe.resize_zeroed(n, n);
        }
        self.projection.resize(n, r);
        self.projection.configure(qp_tolerance, qp_iterations);
    }

    /// `f`, `∇f`, the curvature (with the constraints' curvature weighted by `−y` when offered),
    /// `g` and `∂g/∂µ` at `point`, linearised. Returns the cost, or `None` when something is not
    /// finite.
    fn evaluate<P: Problem>(
        &mut self,
        problem: &P,
        nonlinear: &dyn NonlinearConstraints<Workspace = P::Workspace>,
        workspace: &mut P::Workspace,
        point: &[f64],
    ) -> Option<f64> {
        let (values, jacobian) = self.linearized.buffers();
        let one_pass = if self.curvature.source() == CurvatureSource::Bfgs {
            nonlinear.cost_gradient_values_jacobian(
                workspace,
                point,
                &mut self.gradient,
                values,
                jacobian,
            )
        } else {
            None
        };
        let cost = match one_pass {
            Some(cost) => cost,
            None => {
                let cost = self
                    .curvature
                    .evaluate(problem, workspace, point, &mut self.gradient);
                let (values, jacobian) = self.linearized.buffers();
                nonlinear.values_jacobian(workspace, point, values, jacobian);
                cost
            }
        };
        if self.constraint_curvature {
            let offset = self.multipliers.len() - self.weights.len();
            for (w, y) in self.weights.iter_mut().zip(&self.multipliers[offset..]) {
                *w = -y;
            }
            nonlinear.add_weighted_hessian(
                workspace,
                point,
                &self.weights,
                self.curvature.matrix_mut(),
            );
        }
        let finite = cost.is_finite() && all_finite(&self.gradient);
        (self.linearized.linearize(point) && finite).then_some(cost)
    }

    /// Solves `problem` (which has nonlinear constraints) from `mu`.
    ///
    /// # Errors
    /// [`CoreError`] when the problem's constraint data do not fit together.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn solve<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
        rules: &SqpRules,
        qp_tolerance: f64,
        qp_iterations: usize,
    ) -> Result<SolveReport, CoreError> {
        let start = Instant::now();
        let nonlinear = problem
            .nonlinear_constraints()
            .expect("MeritSqp::solve is only called for problems with nonlinear constraints");
        let set = problem.constraints();
        let (n, r, p) = (
            problem.dimension(),
            set.linear_rows(),
            nonlinear.constraint_count(),
        );
        self.linearized.prepare(set, nonlinear)?;
        self.resize(n, r, p, qp_tolerance, qp_iterations);
        self.multipliers.fill(0.0);
        self.elastic_steps = 0;
        self.corrections = 0;
        self.source = None;
        let mut report = SolveReport::new(SolveStatus::Converged);
        report.constraint_tolerance = settings.constraint_tolerance;

        // Bounds and linear rows hold at every iterate: the start is projected onto them.
        let deadline = match project_start(
            &mut self.projection,
            set,
            mu,
            &mut self.trial,
            start,
            settings,
        ) {
            Ok(deadline) => deadline,
            Err(report) => return Ok(report),
        };
        self.qp.set_deadline(deadline);
        self.elastic_qp.set_deadline(deadline);

        // Constraint curvature: exact Hessians of the Lagrangian when the problem offers both
        // (`add_weighted_hessian` answers whether it does); damped BFGS on the Lagrangian when
        // the exact cost Hessian would miss the constraints' curvature; semidefinite and
        // Gauss-Newton curvature are used as they are.
        let exact = problem
            .curvature()
            .is_some_and(|c| c.curvature_kind() == CurvatureKind::Exact);
        self.probe.fill_zero();
        self.constraint_curvature = rules.curvature.choice == CurvatureChoice::Automatic
            && exact
            && nonlinear.add_weighted_hessian(workspace, mu, &self.weights, &mut self.probe);
        let choice = if exact && !self.constraint_curvature {
            CurvatureChoice::Bfgs
        } else {
            rules.curvature.choice
        };
        self.curvature.prepare(problem, choice);
        self.curvature.set_linear_rows(r + p);
        self.source = Some(self.curvature.source());

        let Some(mut cost) = self.evaluate(problem, nonlinear, workspace, mu) else {
            report.status = SolveStatus::NumericalFailure;
            return Ok(self.finish(report, set, nonlinear, mu, f64::NAN, settings, start));
        };
        report.gradient_evaluations += 1;
        self.curvature.start(&self.gradient);
        let tolerance = settings.tolerance * norm_inf(&self.gradient).max(1.0);
        let mut penalty: f64 = 0.0;
        let mut stalled = false;
        let mut last_violation = f64::INFINITY;
        let mut stuck_iterations = 0;
        let mut best_optimality = f64::INFINITY;
        let mut stagnant_iterations = 0;

        let status = loop {
            let violation = set
                .max_violation(mu)
                .max(nonlinear.max_violation(self.linearized.values()));
            let feasible = violation <= settings.constraint_tolerance;
            if feasible && norm_inf(&self.gradient) <= tolerance {
                report.optimality = norm_inf(&self.gradient);
                break SolveStatus::Converged;
            }
            // Infeasible, with no first-order way to lower the violation, and the violation not
            // falling over the last iterations: a local minimiser of the violation (the first
            // such point may be a maximum or saddle of it, which a step along the cost leaves).
            let stuck = !feasible
                && self.violation_stationarity(nonlinear) <= settings.tolerance
                && violation >= (1.0 - 1e-8) * last_violation;
            stuck_iterations = if stuck { stuck_iterations + 1 } else { 0 };
            if stuck_iterations >= STUCK_ITERATIONS {
                break SolveStatus::LocallyInfeasible;
            }
            last_violation = last_violation.min(violation);
            if !self.curvature.factor(
                &rules.curvature,
                self.linearized.combined(),
                mu,
                &self.gradient,
            ) {
                break SolveStatus::NumericalFailure;
            }
            let model = SubproblemHessian::Model(&self.curvature);
            let outcome = match self
                .qp
                .solve(model, self.linearized.combined(), mu, &self.gradient)
            {
                SubproblemOutcome::Solved
                    if self.qp.multiplier_norm()
                        > LARGE_MULTIPLIERS * norm_inf(&self.gradient).max(1.0) =>
                {
                    SubproblemOutcome::Infeasible
                }
                outcome => outcome,
            };
            let linearized_violation = match outcome {
                SubproblemOutcome::Solved => {
                    self.step.copy_from_slice(self.qp.solution());
                    self.qp.polish(&mut self.step);
                    self.qp.row_multipliers(&mut self.multipliers);
                    report.optimality = self
                        .qp
                        .kkt_residual_at_origin(&self.gradient, &mut self.work);
                    // Powell's update: at least ρ‖y‖∞, and halfway back down from a large
                    // earlier value (a penalty fixed at an early, large multiplier makes
                    // every later step trade cost for feasibility at that rate).
                    let needed = rules.penalty_factor * self.qp.multiplier_norm();
                    penalty = needed.max(0.5 * (penalty + needed));
                    self.linearized.linearized_violation(
                        nonlinear.lower(),
                        nonlinear.upper(),
                        &self.step,
                    )
                }
                // A QP that failed otherwise (an interior-point method's lack of progress on
                // nearly inconsistent rows) gets the elastic QP too, which is always feasible.
                SubproblemOutcome::Infeasible | SubproblemOutcome::Failed => {
                    match self.elastic_step(nonlinear, mu, &mut penalty, rules) {
                        Ok(predicted) => {
                            report.optimality = f64::INFINITY;
                            predicted
                        }
                        Err(status) => break status,
                    }
                }
                SubproblemOutcome::TimeLimit => break SolveStatus::TimeLimit,
            };
            if feasible && report.optimality <= tolerance {
                break SolveStatus::Converged;
            }
            // An inexact (interior-point) QP leaves an error in the step of about its tolerance:
            // near a solution whose curvature is orders of magnitude above the remaining
            // gradient, the step it should take is smaller than that, and the KKT residual stops
            // falling. Then solve this iteration's QP again, more accurately, before stepping.
            if feasible && matches!(outcome, SubproblemOutcome::Solved) {
                if report.optimality < 0.9 * best_optimality {
                    best_optimality = report.optimality;
                    stagnant_iterations = 0;
                } else {
                    stagnant_iterations += 1;
                }
                if stagnant_iterations >= STAGNANT_ITERATIONS && self.qp.tighten() {
                    stagnant_iterations = 0;
                    continue;
                }
            }
            if let Some(status) = stop_before_step(stalled, report.iterations, settings, start) {
                break status;
            }

            let current = l1_violation(set, nonlinear, mu, self.linearized.values());
            if linearized_violation >= current * (1.0 - 1e-8) && current > 0.0 {
                // Not even the linearisation can lower the violation: a stationary point of it.
                let short = norm_inf(&self.step) <= settings.step_tolerance * norm_inf(mu).max(1.0);
                if short && !feasible {
                    break SolveStatus::LocallyInfeasible;
                }
            }
            // The penalty must also make the step a descent direction of the merit when it
            // predicts less violation (Nocedal & Wright (18.36)):
            // ν ≥ (∇fᵀd + ½dᵀBd) / ((1 − ρ)(V − V_lin)) with ρ = 0.1.
            // (The elastic QP minimises the merit's model at its own penalty already.)
            let predicted_reduction = current - linearized_violation;
            if predicted_reduction > 0.0 && report.optimality.is_finite() {
                let model = dot(&self.gradient, &self.step) + 0.5 * self.curvature_along_step();
                penalty = penalty
                    .max(model / (0.9 * predicted_reduction))
                    .min(MAX_PENALTY.max(penalty));
            }
            let merit = cost + penalty * current;
            let slope = dot(&self.gradient, &self.step) - penalty * predicted_reduction;
            // The merit's noise from an inexact QP: each row's value may be off by its accuracy.
            let qp_noise = penalty * p as f64 * self.qp.row_accuracy();
            if slope.is_nan() || slope > noise_allowance(&rules.line_search, merit) + qp_noise {
                break SolveStatus::Stalled;
            }
            let full = self.merit_at(problem, nonlinear, workspace, mu, 1.0, penalty);
            report.cost_evaluations += 1;
            let threshold = merit + rules.line_search.armijo * slope;
            let accepted = full <= threshold || {
                report.cost_evaluations += 1;
                self.second_order_correction(problem, nonlinear, workspace, mu, penalty, threshold)
            };
            if !accepted {
                let (trial, step, linearized) = (&mut self.trial, &self.step, &mut self.linearized);
                let mut evaluations = 0;
                let outcome =
                    backtrack_within(&rules.line_search, merit, slope, qp_noise, |alpha| {
                        for ((t, m), d) in trial.iter_mut().zip(mu.iter()).zip(step) {
                            *t = m + alpha * d;
                        }
                        set.project_onto_bounds(trial);
                        if alpha == 1.0 {
                            return full;
                        }
                        evaluations += 1;
                        problem.cost(workspace, trial)
                            + penalty * linearized.trial_violation(set, nonlinear, workspace, trial)
                    });
                report.cost_evaluations += evaluations;
                match outcome {
                    LineSearchOutcome::Accepted { .. } => {}
                    LineSearchOutcome::NoDecrease => {
                        break if feasible {
                            SolveStatus::Stalled
                        } else {
                            SolveStatus::LocallyInfeasible
                        };
                    }
                    LineSearchOutcome::NonFinite => break SolveStatus::NumericalFailure,
                }
            }

            self.previous_gradient.copy_from_slice(&self.gradient);
            self.previous_jacobian
                .as_mut_slice()
                .copy_from_slice(self.linearized.jacobian().as_slice());
            let trial = std::mem::take(&mut self.trial);
            let evaluated = self.evaluate(problem, nonlinear, workspace, &trial);
            self.trial = trial;
            report.gradient_evaluations += 1;
            let Some(new_cost) = evaluated else {
                self.gradient.copy_from_slice(&self.previous_gradient);
                let (values, jacobian) = self.linearized.buffers();
                nonlinear.values_jacobian(workspace, mu, values, jacobian);
                self.linearized.linearize(mu);
                break SolveStatus::NumericalFailure;
            };
            self.update_curvature(mu, rules);
            stalled = norm_inf(&self.step) <= settings.step_tolerance * norm_inf(mu).max(1.0);
            mu.copy_from_slice(&self.trial);
            cost = new_cost;
            report.iterations += 1;
        };
        // A stall on an elastic step away from feasibility is a stationary point of the
        // violation's model, not of the problem.
        let violated = report.iterations > 0
            && set
                .max_violation(mu)
                .max(nonlinear.max_violation(self.linearized.values()))
                > settings.constraint_tolerance;
        report.status = match status {
            SolveStatus::Stalled if violated && self.elastic_steps > 0 => {
                SolveStatus::LocallyInfeasible
            }
            status => status,
        };
        Ok(self.finish(report, set, nonlinear, mu, cost, settings, start))
    }

    /// `dᵀ(B + δI)d` of the current step with the factored curvature model.
    fn curvature_along_step(&self) -> f64 {
        let n = self.step.len();
        let matrix = self.curvature.factored_matrix();
        let quadratic: f64 = (0..n)
            .map(|col| {
                let column = &matrix[col * n..(col + 1) * n];
                self.step[col] * dot(column, &self.step)
            })
            .sum();
        quadratic + self.curvature.shift() * dot(&self.step, &self.step)
    }

    /// `‖Σᵢ sᵢ ∇gᵢ‖∞` over the violated nonlinear rows (`sᵢ = −1` below `lᵢ`, `+1` above `uᵢ`):
    /// the gradient of their ℓ1 violation at the current iterate. Zero at an infeasible point
    /// means no first-order move of µ lowers the violation: a local minimiser of the violation.
    fn violation_stationarity<W>(
        &mut self,
        nonlinear: &dyn NonlinearConstraints<Workspace = W>,
    ) -> f64 {
        self.work.fill(0.0);
        let jacobian = self.linearized.jacobian();
        for (row, &g) in self.linearized.values().iter().enumerate() {
            let sign = if g < nonlinear.lower()[row] {
                -1.0
            } else if g > nonlinear.upper()[row] {
                1.0
            } else {
                continue;
            };
            for (col, w) in self.work.iter_mut().enumerate() {
                *w += sign * jacobian.get(row, col);
            }
        }
        norm_inf(&self.work)
    }

    /// The merit `f + ν · Σ violations` at `µ + α d` (written into `self.trial`, clamped into the
    /// bounds).
    fn merit_at<P: Problem>(
        &mut self,
        problem: &P,
        nonlinear: &dyn NonlinearConstraints<Workspace = P::Workspace>,
        workspace: &mut P::Workspace,
        mu: &[f64],
        alpha: f64,
        penalty: f64,
    ) -> f64 {
        let set = problem.constraints();
        for ((t, m), d) in self.trial.iter_mut().zip(mu).zip(&self.step) {
            *t = m + alpha * d;
        }
        set.project_onto_bounds(&mut self.trial);
        problem.cost(workspace, &self.trial)
            + penalty
                * self
                    .linearized
                    .trial_violation(set, nonlinear, workspace, &self.trial)
    }

    /// The second-order correction against the Maratos effect (Nocedal & Wright §18.3): with
    /// `g` evaluated at `µ + d` (by the rejected full step), the QP is solved again with the
    /// nonlinear rows shifted by `g(µ + d) − g(µ) − J d`, and its step `d̂` is taken when the merit
    /// at `µ + d̂` is at most `threshold`. Returns whether it was; if not, `self.step` is `d`
    /// again.
    fn second_order_correction<P: Problem>(
        &mut self,
        problem: &P,
        nonlinear: &dyn NonlinearConstraints<Workspace = P::Workspace>,
        workspace: &mut P::Workspace,
        mu: &[f64],
        penalty: f64,
        threshold: f64,
    ) -> bool {
        let jacobian = self.linearized.jacobian();
        for (row, c) in self.correction.iter_mut().enumerate() {
            *c = self.linearized.trial_values()[row]
                - self.linearized.values()[row]
                - jacobian.row_dot(row, &self.step);
        }
        if self.correction.is_empty()
            || !all_finite(&self.correction)
            || !self.linearized.shift_offsets(&self.correction)
        {
            return false;
        }
        let outcome = self.qp.solve(
            SubproblemHessian::Model(&self.curvature),
            self.linearized.combined(),
            mu,
            &self.gradient,
        );
        for c in &mut self.correction {
            *c = -*c;
        }
        self.linearized.shift_offsets(&self.correction);
        if outcome != SubproblemOutcome::Solved {
            return false;
        }
        self.work.copy_from_slice(&self.step);
        self.step.copy_from_slice(self.qp.solution());
        self.qp.polish(&mut self.step);
        let merit = self.merit_at(problem, nonlinear, workspace, mu, 1.0, penalty);
        if merit <= threshold {
            self.corrections += 1;
            true
        } else {
            self.step.copy_from_slice(&self.work);
            false
        }
    }

    /// The elastic subproblem `min ½dᵀBd + ∇fᵀd + ν Σ(s⁺ + s⁻) + ½σ‖s‖²` over the elastic set,
    /// raising `ν` (×10, at most [`MAX_ELASTIC_RAISES`] times) while the step does not lower the
    /// linearised violation by a tenth. Writes `d` into `self.step` and returns the linearised
    /// violation at it.
    fn elastic_step<W>(
        &mut self,
        nonlinear: &dyn NonlinearConstraints<Workspace = W>,
        mu: &[f64],
        penalty: &mut f64,
        rules: &SqpRules,
    ) -> Result<f64, SolveStatus> {
        let n = mu.len();
        let current: f64 = self
            .linearized
            .values()
            .iter()
            .zip(nonlinear.lower().iter().zip(nonlinear.upper()))
            .map(|(v, (l, u))| mpc_core::interval_violation(*v, *l, *u))
            .sum();
        let scale = relative_scale(
            self.curvature
                .factored_matrix()
                .iter()
                .step_by(n + 1)
                .fold(0.0_f64, |m, v| m.max(v.abs())),
        );
        let slack_curvature = rules.curvature.initial_shift * scale;
        let mut weight = penalty
            .max(rules.penalty_factor * norm_inf(&self.gradient))
            .max(1.0);
        self.elastic_steps += 1;
        // The last raise whose QP solved: its linearised violation (its step and multipliers
        // are in `self.step` and `self.multipliers`).
        let mut solved: Option<f64> = None;
        for _ in 0..=MAX_ELASTIC_RAISES {
            self.elastic_gradient[..n].copy_from_slice(&self.gradient);
            self.elastic_gradient[n..].fill(weight);
            let (set, point) = self.linearized.elastic(mu);
            let hessian = SubproblemHessian::Elastic {
                model: &self.curvature,
                slack_curvature,
            };
            match self
                .elastic_qp
                .solve(hessian, set, point, &self.elastic_gradient)
            {
                SubproblemOutcome::Solved => {}
                SubproblemOutcome::TimeLimit => return Err(SolveStatus::TimeLimit),
                // A larger weight made the QP too ill-conditioned: keep the last one that solved.
                SubproblemOutcome::Infeasible | SubproblemOutcome::Failed => break,
            }
            self.elastic_work
                .copy_from_slice(self.elastic_qp.solution());
            self.elastic_qp.polish(&mut self.elastic_work);
            self.step.copy_from_slice(&self.elastic_work[..n]);
            self.elastic_qp.row_multipliers(&mut self.multipliers);
            *penalty = penalty.max(weight);
            let predicted = self.linearized.linearized_violation(
                nonlinear.lower(),
                nonlinear.upper(),
                &self.step,
            );
            solved = Some(predicted);
            if predicted <= 0.9 * current || weight >= MAX_PENALTY {
                break;
            }
            weight = (weight * 10.0).min(MAX_PENALTY);
        }
        solved.ok_or(SolveStatus::NumericalFailure)
    }

    /// Damped BFGS on the gradient of the Lagrangian `f − yᵀg` (no-op for other sources), with
    /// the step `self.trial − mu` and the multipliers of the last QP.
    fn update_curvature(&mut self, mu: &[f64], rules: &SqpRules) {
        secant_pair(
            &mut self.step,
            &self.trial,
            mu,
            &mut self.previous_gradient,
            &self.gradient,
        );
        let p = self.linearized.count();
        let offset = self.multipliers.len() - p;
        let jacobian = self.linearized.jacobian();
        for row in 0..p {
            let weight = self.multipliers[offset + row];
            if weight == 0.0 {
                continue;
            }
            for (col, y) in self.previous_gradient.iter_mut().enumerate() {
                *y -= weight * (jacobian.get(row, col) - self.previous_jacobian.get(row, col));
            }
        }
        self.curvature
            .update(&self.step, &self.previous_gradient, &rules.curvature);
    }

    /// Fills the report's cost, violation, worst row and time.
    #[allow(clippy::too_many_arguments)]
    fn finish<W>(
        &self,
        mut report: SolveReport,
        set: &Constraints,
        nonlinear: &dyn NonlinearConstraints<Workspace = W>,
        mu: &[f64],
        cost: f64,
        settings: &SolverSettings,
        start: Instant,
    ) -> SolveReport {
        let values = self.linearized.values();
        report.cost = cost;
        report.max_violation = set.max_violation(mu).max(nonlinear.max_violation(values));
        report.worst_constraint = if report.max_violation > settings.constraint_tolerance {
            worst_row(set, Some(nonlinear), mu, values)
        } else {
            None
        };
        report.elapsed = start.elapsed();
        report
    }
}
