//! SQP on the nonlinear gradient projection method (Nocedal & Wright, 2nd ed., §18.6 / §16.7)
//! with a dense dual active-set QP: the projected-gradient SQP of the paper.

use std::time::Instant;

use mpc_core::{
    check_solve_arguments, Constraints, CoreError, Problem, SolveReport, SolveStatus, Solver,
    SolverSettings,
};

use crate::curvature_model::CurvatureModel;
use crate::dual_active_set_qp::{DualActiveSetQp, QpHessian};
use crate::line_search::{backtrack, noise_allowance, LineSearchOutcome};
use crate::linearized_constraints::worst_row;
use crate::merit_sqp::{MeritRules, MeritSqp};
use crate::multiplier_estimate::{MultiplierEstimate, Multipliers, DEFAULT_ACTIVITY_TOLERANCE};
use crate::stage_step::{step_is_feasible, StageStep};
use crate::subproblem::DualSubproblem;
use crate::vectors::{all_finite, dot, norm_inf};
use crate::{CurvatureChoice, CurvatureSource, PgSqpSettings};

/// Feasible-iterate SQP with a dense dual active-set (Goldfarb–Idnani) QP subproblem.
///
/// # Algorithm
/// 1. The warm start is moved to its Euclidean projection onto the constraint set (bounds are
///    clamped; with linear constraints the projection QP `min ½‖x − µ₀‖²` is solved by the
///    in-crate dual active-set method). If that QP fails the status is
///    [`SolveStatus::InfeasibleStart`] and `µ` is left unchanged.
/// 2. Each iteration builds the curvature `B` ([`CurvatureSource`]: the problem's curvature,
///    then Gauss-Newton `JᵀJ`, then damped BFGS; made positive definite by a shift `δI`) and
///    solves `min ½dᵀBd + gᵀd` s.t. `lo − µ ≤ d ≤ hi − µ`, `l − (Aµ + c) ≤ A d ≤ u − (Aµ + c)`
///    exactly. If the factorisation or the QP fails, the step is the projected-gradient step
///    `d = P(µ − g) − µ`.
///
///    When the problem offers a [`mpc_core::StageStructure`] as well as a dense curvature
///    (`Curvature` or `GaussNewton`; [`PgSqpSettings::stage_structure`] on,
///    [`crate::CurvatureChoice::Automatic`]), `B` is its stage model, never formed: the Riccati
///    recursion ([`crate::Riccati`], O(N) stages) gives the QP's unconstrained minimiser
///    `d = −(B + δI)⁻¹g` (δ relative to the largest diagonal entry of the stage blocks, not of
///    the condensed `B`), which is the QP's solution when `µ + d` satisfies every constraint (to
///    `qp_feasibility_tolerance · (1 + ‖µ + d‖∞)`). Otherwise that iteration evaluates the dense
///    curvature at µ (counted in [`SolveReport::gradient_evaluations`]) and solves the QP as
///    above.
///
///    After an iteration whose step was the Riccati step, `f` and `∇f` are evaluated first at
///    the new iterate `µ₊`; if `‖∇f(µ₊)‖∞ ≤ max(factor_reuse · ‖∇f(µ)‖∞, tolerance)`
///    ([`PgSqpSettings::factor_reuse`]) the next step is `d = −(B_prev + δI)⁻¹∇f(µ₊)` with the
///    Riccati factors already computed (a simplified-Newton step: no stage model is evaluated
///    and nothing is factored; [`PgSqp::reused_factorisations`] counts them); otherwise the
///    stage model is evaluated at `µ₊` (a second evaluation) and factored. A reused step that is
///    not finite or not feasible is replaced by the fresh Riccati step at that iterate (one more
///    evaluation), and that by the dense QP as above.
/// 3. An Armijo backtracking line search on `f` along `d` (first trial `α = 1`) gives
///    `µ ← µ + αd`. The constraint set is convex and `µ + d` feasible, so every iterate is
///    feasible (to the QP's rounding tolerance) and `f` decreases monotonically (up to the
///    rounding allowance of the line search).
///
/// # Termination
/// - [`SolveStatus::Converged`] when the first-order residual at `µ` is at most
///   `settings.tolerance · max(1, ‖∇f(µ₀)‖∞)` (µ₀ the projected start) and the violation is at
///   most `settings.constraint_tolerance`. The residual is the KKT residual with the QP
///   multipliers `λ`: `max(‖∇f − Σλᵢnᵢ‖∞, maxᵢ min(λᵢ, sᵢ))` over the active inequalities with
///   slack `sᵢ` at `µ` (`‖∇f − Σλᵢnᵢ‖∞ = ‖Bd‖∞`); after a failed QP it is the projected-gradient
///   norm `‖P(µ − g) − µ‖∞`. [`SolveReport::optimality`] holds this value. Before each QP the
///   residual with `λ = 0`, `‖∇f‖∞`, is tested, so a point that meets it needs no QP.
/// - [`SolveStatus::Stalled`] when the line search finds no decrease (beyond the rounding
///   allowance of [`crate::LineSearchSettings::noise_level`]), `gᵀd` is positive beyond that
///   allowance (rounding at the solution can make it slightly positive), or the accepted step
///   `‖αd‖∞` is below `settings.step_tolerance · max(1, ‖µ‖∞)`.
/// - [`SolveStatus::IterationLimit`], [`SolveStatus::TimeLimit`] (checked once per iteration):
///   the current iterate, which is the best one, is returned.
/// - [`SolveStatus::NumericalFailure`] on a non-finite cost or gradient at an accepted point (the
///   previous iterate is returned), every line-search trial non-finite, or a failed fallback QP.
///
/// # Allocation
/// The first solve of a given `(m, rows)` size allocates the buffers; later solves of that size
/// do not allocate (see `solvers/tests/no_allocation.rs`).
///
/// # Example
/// ```
/// use mpc_core::{Constraints, Problem, Solver, SolverSettings, SolveStatus};
/// use mpc_solvers::PgSqp;
///
/// /// f(µ) = Σ (µᵢ − 1)² with µ ≤ 0.5.
/// struct Shifted(Constraints);
/// impl Problem for Shifted {
///     type Workspace = ();
///     fn dimension(&self) -> usize { 2 }
///     fn workspace(&self) {}
///     fn constraints(&self) -> &Constraints { &self.0 }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 { mu.iter().map(|m| (m - 1.0).powi(2)).sum() }
///     fn cost_gradient(&self, w: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
///         for (g, m) in g.iter_mut().zip(mu) { *g = 2.0 * (m - 1.0); }
///         self.cost(w, mu)
///     }
/// }
///
/// let problem = Shifted(Constraints::with_bounds(vec![f64::NEG_INFINITY; 2], vec![0.5; 2])?);
/// let mut mu = [3.0, -2.0];
/// let report = PgSqp::new().solve(&problem, &mut (), &mut mu, &SolverSettings::default())?;
/// assert_eq!(report.status, SolveStatus::Converged);
/// assert!((mu[0] - 0.5).abs() < 1e-9 && (mu[1] - 0.5).abs() < 1e-9);
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub struct PgSqp {
    settings: PgSqpSettings,
    qp: DualActiveSetQp,
    curvature: CurvatureModel,
    gradient: Vec<f64>,
    previous_gradient: Vec<f64>,
    step: Vec<f64>,
    trial: Vec<f64>,
    work: Vec<f64>,
    source: Option<CurvatureSource>,
    stages: StageStep,
    dense_qps: usize,
    /// Evaluations made inside `direction` (dense curvature for a fallback QP, stage model
    /// after a reused step failed), added to the report's gradient evaluations.
    direction_evaluations: usize,
    /// Whether the last direction was the Riccati step (no dense QP).
    riccati_direction: bool,
    /// Whether the next direction reuses the Riccati factors.
    reuse_factors: bool,
    reused_factorisations: usize,
    /// The SQP for problems with nonlinear constraints.
    nonlinear: Box<MeritSqp<DualSubproblem>>,
    /// The multiplier estimate of [`Self::multipliers`] (boxed: it is rarely used).
    multiplier_estimate: Box<MultiplierEstimate>,
}

impl Default for PgSqp {
    fn default() -> Self {
        Self::new()
    }
}

impl PgSqp {
    /// The solver's stable name, `"pg-sqp"`.
    pub const NAME: &'static str = "pg-sqp";

    /// A solver with [`PgSqpSettings::default`].
    ///
    /// # Allocation
    /// None; buffers are sized by the first solve.
    pub fn new() -> Self {
        Self {
            settings: PgSqpSettings::default(),
            qp: DualActiveSetQp::new(),
            curvature: CurvatureModel::new(),
            gradient: Vec::new(),
            previous_gradient: Vec::new(),
            step: Vec::new(),
            trial: Vec::new(),
            work: Vec::new(),
            source: None,
            stages: StageStep::new(),
            dense_qps: 0,
            direction_evaluations: 0,
            riccati_direction: false,
            reuse_factors: false,
            reused_factorisations: 0,
            nonlinear: Box::new(MeritSqp::new(
                DualSubproblem::new(1e-12, 1000),
                DualSubproblem::new(1e-12, 1000),
            )),
            multiplier_estimate: Box::new(MultiplierEstimate::new()),
        }
    }

    /// A solver with the given settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] when `settings` do not validate.
    pub fn with_settings(settings: PgSqpSettings) -> Result<Self, CoreError> {
        let mut solver = Self::new();
        solver.set_settings(settings)?;
        Ok(solver)
    }

    /// The solver-specific settings.
    pub fn settings(&self) -> &PgSqpSettings {
        &self.settings
    }

    /// Replaces the solver-specific settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] when `settings` do not validate (the old ones are kept).
    pub fn set_settings(&mut self, settings: PgSqpSettings) -> Result<(), CoreError> {
        settings.validate()?;
        self.settings = settings;
        Ok(())
    }

    /// The curvature source of the last solve (`None` before the first solve or when it stopped
    /// before evaluating the problem).
    pub fn curvature_source(&self) -> Option<CurvatureSource> {
        self.source
    }

    /// The multipliers of the nonlinear constraints at the iterate the last solve returned (from
    /// its last QP; empty when the problem has none), in the convention `∇f = Σ yᵢ∇gᵢ + …` of
    /// the Lagrangian `f − yᵀg`: `yᵢ > 0` where the lower side `lᵢ` holds, `yᵢ < 0` where the
    /// upper side does, `0` for an inactive row.
    pub fn nonlinear_multipliers(&self) -> &[f64] {
        self.nonlinear.nonlinear_multipliers()
    }

    /// The multipliers of the linear rows at the iterate the last solve of a problem with
    /// nonlinear constraints returned, in the same convention as the nonlinear ones.
    pub fn linear_multipliers(&self) -> &[f64] {
        self.nonlinear.linear_multipliers()
    }

    /// The Lagrange multipliers of every bound, linear row and nonlinear row at `mu` (the point
    /// the last solve returned), estimated on the constraints active there, with the KKT
    /// residual computed from them ([`MultiplierEstimate`], activity tolerance
    /// [`crate::DEFAULT_ACTIVITY_TOLERANCE`]); in the convention `∇f = Σ yᵢ∇cᵢ` (`yᵢ > 0` at a
    /// lower side, `< 0` at an upper side). Allocates on first use; not for a hot path.
    ///
    /// # Errors
    /// As [`MultiplierEstimate::at`].
    pub fn multipliers<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
    ) -> Result<&Multipliers, CoreError> {
        self.multiplier_estimate
            .at(problem, workspace, mu, DEFAULT_ACTIVITY_TOLERANCE)
    }

    /// Iterations of the last solve (of a problem with nonlinear constraints) whose linearised
    /// constraints were inconsistent, so that the step came from the elastic QP (feasibility
    /// restoration).
    pub fn elastic_steps(&self) -> usize {
        self.nonlinear.elastic_steps()
    }

    /// Second-order corrections taken in the last solve (of a problem with nonlinear
    /// constraints).
    pub fn second_order_corrections(&self) -> usize {
        self.nonlinear.corrections()
    }

    /// Whether the last solve had its Riccati steps on (the problem's stage structure); the
    /// iterations that fell back to a dense QP are counted by [`PgSqp::dense_qps`].
    pub fn used_stage_structure(&self) -> bool {
        self.stages.was_prepared()
    }

    /// Dense QP subproblems of the last solve (every one with no stage structure; with it, the
    /// iterations whose unconstrained step was infeasible).
    pub fn dense_qps(&self) -> usize {
        self.dense_qps
    }

    /// Steps of the last solve computed with the Riccati factors of an earlier iterate
    /// ([`PgSqpSettings::factor_reuse`]; a step computed just before the solve stopped — at its
    /// iteration or time limit, or stalled — counts too, as in [`PgSqp::dense_qps`]).
    pub fn reused_factorisations(&self) -> usize {
        self.reused_factorisations
    }

    /// `f(µ)` and `∇f(µ)` into `self.gradient`, with the stage model or the dense curvature.
    fn evaluate<P: Problem>(
        stages: &mut StageStep,
        curvature: &mut CurvatureModel,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        if stages.is_active() {
            stages.evaluate(problem, workspace, mu, gradient)
        } else {
            curvature.evaluate(problem, workspace, mu, gradient)
        }
    }

    /// `f` and `∇f` at the accepted point `self.trial`, and the curvature there unless the next
    /// iteration reuses the Riccati factors: it does when this iteration's step was the Riccati
    /// step and `‖∇f(µ₊)‖∞ ≤ max(factor_reuse · ‖∇f(µ)‖∞, tolerance)` (`∇f(µ)` is in
    /// `self.previous_gradient`). Returns the cost and the number of evaluations.
    fn evaluate_after_step<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        tolerance: f64,
    ) -> (f64, usize) {
        self.reuse_factors = false;
        let mut evaluations = 0;
        if self.riccati_direction && self.settings.factor_reuse > 0.0 {
            let cost = problem.cost_gradient(workspace, &self.trial, &mut self.gradient);
            evaluations = 1;
            if !(cost.is_finite() && all_finite(&self.gradient)) {
                return (cost, evaluations);
            }
            let limit =
                (self.settings.factor_reuse * norm_inf(&self.previous_gradient)).max(tolerance);
            if norm_inf(&self.gradient) <= limit {
                self.reuse_factors = true;
                return (cost, evaluations);
            }
        }
        let cost = Self::evaluate(
            &mut self.stages,
            &mut self.curvature,
            problem,
            workspace,
            &self.trial,
            &mut self.gradient,
        );
        (cost, evaluations + 1)
    }

    fn resize(&mut self, n: usize, rows: usize) {
        for buffer in [
            &mut self.gradient,
            &mut self.previous_gradient,
            &mut self.step,
            &mut self.trial,
            &mut self.work,
        ] {
            if buffer.len() != n {
                buffer.clear();
                buffer.resize(n, 0.0);
            }
        }
        self.qp.resize(n, rows);
    }

    /// Whether `mu + self.step` (written into `self.trial`) satisfies every constraint to the
    /// QP's feasibility tolerance.
    fn step_is_feasible(&mut self, set: &Constraints, mu: &[f64]) -> bool {
        step_is_feasible(
            set,
            mu,
            &self.step,
            &mut self.trial,
            self.settings.qp_feasibility_tolerance,
        )
    }

    /// Computes the step `d` into `self.step` at `mu`; returns the first-order residual, or
    /// `None` when even the projected-gradient QP failed.
    fn direction<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
    ) -> Option<f64> {
        let set = problem.constraints();
        self.riccati_direction = false;
        if self.stages.is_active() {
            if self.reuse_factors {
                if self.stages.reused_step(&self.gradient, &mut self.step)
                    && self.step_is_feasible(set, mu)
                {
                    self.riccati_direction = true;
                    self.reused_factorisations += 1;
                    return Some(norm_inf(&self.gradient));
                }
                // The stale step failed: the stage model at µ for a fresh Riccati step.
                self.stages.evaluate(problem, workspace, mu, &mut self.work);
                self.direction_evaluations += 1;
            }
            if self.stages.unconstrained_step(
                problem,
                &self.settings.curvature,
                &self.gradient,
                &mut self.step,
            ) && self.step_is_feasible(set, mu)
            {
                self.riccati_direction = true;
                return Some(norm_inf(&self.gradient));
            }
            self.stages.suspend();
            self.curvature
                .evaluate(problem, workspace, mu, &mut self.work);
            self.direction_evaluations += 1;
        }
        self.dense_qps += 1;
        self.qp.load_shifted(set, mu);
        if self
            .curvature
            .factor(&self.settings.curvature, set, mu, &self.gradient)
            && self
                .qp
                .solve(
                    QpHessian::Factored(self.curvature.cholesky()),
                    &self.gradient,
                )
                .is_ok()
        {
            self.step.copy_from_slice(self.qp.solution());
            return Some(
                self.qp
                    .kkt_residual_at_origin(&self.gradient, &mut self.work),
            );
        }
        self.qp.solve(QpHessian::Identity, &self.gradient).ok()?;
        self.step.copy_from_slice(self.qp.solution());
        Some(norm_inf(&self.step))
    }
}

impl Solver for PgSqp {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn solve<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> Result<SolveReport, CoreError> {
        check_solve_arguments(problem, mu, settings)?;
        self.dense_qps = 0;
        self.reused_factorisations = 0;
        self.stages.reset();
        if problem.nonlinear_constraints().is_some() {
            let (qp, elastic) = self.nonlinear.subproblems_mut();
            for subproblem in [qp, elastic] {
                subproblem.configure(
                    self.settings.qp_feasibility_tolerance,
                    self.settings.max_qp_iterations,
                );
            }
            let rules = MeritRules {
                line_search: self.settings.line_search,
                curvature: self.settings.curvature,
                penalty_factor: self.settings.penalty_factor,
            };
            let report = self.nonlinear.solve(
                problem,
                workspace,
                mu,
                settings,
                &rules,
                self.settings.qp_feasibility_tolerance,
                self.settings.max_qp_iterations,
            );
            self.source = self.nonlinear.curvature_source();
            return report;
        }
        let start = Instant::now();
        let set = problem.constraints();
        let n = problem.dimension();
        self.resize(n, set.linear_rows());
        self.qp.configure(
            self.settings.qp_feasibility_tolerance,
            self.settings.max_qp_iterations,
        );
        self.qp.load_matrix(set.linear());
        self.source = None;
        self.direction_evaluations = 0;
        self.reuse_factors = false;
        self.riccati_direction = false;
        let mut report = SolveReport::new(SolveStatus::Converged);

        self.trial.copy_from_slice(mu);
        self.qp.set_deadline(None);
        if self.qp.project(set, &mut self.trial).is_err() {
            report.status = SolveStatus::InfeasibleStart;
            report.max_violation = set.max_violation(mu);
            report.worst_constraint = worst_row::<P::Workspace>(set, None, mu, &[]);
            report.elapsed = start.elapsed();
            return Ok(report);
        }
        mu.copy_from_slice(&self.trial);
        // From here on, a long QP stops at the time budget too (not only between iterations).
        let deadline = settings
            .time_limit
            .and_then(|limit| start.checked_add(limit));
        self.qp.set_deadline(deadline);

        self.curvature
            .prepare(problem, self.settings.curvature.choice);
        self.source = Some(self.curvature.source());
        self.stages.prepare(
            problem,
            self.settings.stage_structure
                && self.settings.curvature.choice == CurvatureChoice::Automatic
                && self.curvature.source() != CurvatureSource::Bfgs,
        );
        let mut cost = Self::evaluate(
            &mut self.stages,
            &mut self.curvature,
            problem,
            workspace,
            mu,
            &mut self.gradient,
        );
        report.gradient_evaluations += 1;
        report.cost = cost;
        if !(cost.is_finite() && all_finite(&self.gradient)) {
            report.status = SolveStatus::NumericalFailure;
            report.max_violation = set.max_violation(mu);
            report.elapsed = start.elapsed();
            return Ok(report);
        }
        self.curvature.start(&self.gradient);
        let tolerance = settings.tolerance * norm_inf(&self.gradient).max(1.0);
        let mut stalled = false;

        report.status = loop {
            let stationarity = norm_inf(&self.gradient);
            if stationarity <= tolerance && set.max_violation(mu) <= settings.constraint_tolerance {
                report.optimality = stationarity;
                break SolveStatus::Converged;
            }
            let Some(optimality) = self.direction(problem, workspace, mu) else {
                break if deadline.is_some_and(|d| Instant::now() >= d) {
                    SolveStatus::TimeLimit
                } else {
                    SolveStatus::NumericalFailure
                };
            };
            report.optimality = optimality;
            if optimality <= tolerance && set.max_violation(mu) <= settings.constraint_tolerance {
                break SolveStatus::Converged;
            }
            if stalled {
                break SolveStatus::Stalled;
            }
            if report.iterations >= settings.max_iterations {
                break SolveStatus::IterationLimit;
            }
            if settings
                .time_limit
                .is_some_and(|limit| start.elapsed() >= limit)
            {
                break SolveStatus::TimeLimit;
            }
            let slope = dot(&self.gradient, &self.step);
            if slope.is_nan() || slope > noise_allowance(&self.settings.line_search, cost) {
                break SolveStatus::Stalled;
            }

            let (trial, step) = (&mut self.trial, &self.step);
            let mut cost_evaluations = 0;
            let outcome = backtrack(&self.settings.line_search, cost, slope, |alpha| {
                for ((t, m), d) in trial.iter_mut().zip(mu.iter()).zip(step) {
                    *t = m + alpha * d;
                }
                set.project_onto_bounds(trial);
                cost_evaluations += 1;
                problem.cost(workspace, trial)
            });
            report.cost_evaluations += cost_evaluations;
            match outcome {
                LineSearchOutcome::Accepted { .. } => {}
                LineSearchOutcome::NoDecrease => break SolveStatus::Stalled,
                LineSearchOutcome::NonFinite => break SolveStatus::NumericalFailure,
            }

            self.previous_gradient.copy_from_slice(&self.gradient);
            let (new_cost, evaluations) = self.evaluate_after_step(problem, workspace, tolerance);
            report.gradient_evaluations += evaluations;
            if !(new_cost.is_finite() && all_finite(&self.gradient)) {
                self.gradient.copy_from_slice(&self.previous_gradient);
                break SolveStatus::NumericalFailure;
            }
            for (((s, t), m), y) in self
                .step
                .iter_mut()
                .zip(&self.trial)
                .zip(mu.iter())
                .zip(self.previous_gradient.iter_mut())
            {
                *s = t - m;
                *y = -*y;
            }
            for (y, g) in self.previous_gradient.iter_mut().zip(&self.gradient) {
                *y += g;
            }
            self.curvature.update(
                &self.step,
                &self.previous_gradient,
                &self.settings.curvature,
            );
            stalled = norm_inf(&self.step) <= settings.step_tolerance * norm_inf(mu).max(1.0);
            mu.copy_from_slice(&self.trial);
            cost = new_cost;
            report.iterations += 1;
        };
        report.cost = cost;
        report.gradient_evaluations += self.direction_evaluations;
        report.max_violation = set.max_violation(mu);
        report.elapsed = start.elapsed();
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;
    use mpc_test_problems::constraint_sets::{
        cube, empty_set, redundant_rows, simplex_equality, INF,
    };
    use mpc_test_problems::{Offer, Poisoned, Quadratic, Rosenbrock};

    fn solve<P: Problem<Workspace = ()>>(
        problem: &P,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> SolveReport {
        PgSqp::new().solve(problem, &mut (), mu, settings).unwrap()
    }

    fn assert_close(actual: &[f64], expected: &[f64], tolerance: f64) {
        for (a, e) in actual.iter().zip(expected) {
            assert!((a - e).abs() <= tolerance, "{actual:?} != {expected:?}");
        }
    }

    #[test]
    fn active_bounds_with_every_curvature_source() {
        for (offer, source) in [
            (Offer::Gradient, CurvatureSource::Bfgs),
            (Offer::ExactHessian, CurvatureSource::ExactHessian),
            (Offer::GaussNewton, CurvatureSource::GaussNewton),
        ] {
            let problem = Quadratic::new(cube(2, 0.0, 1.0), &[2.0, -3.0]).offering(offer);
            let mut solver = PgSqp::new();
            let mut mu = [0.5, 0.5];
            let report = solver
                .solve(&problem, &mut (), &mut mu, &SolverSettings::default())
                .unwrap();
            assert_eq!(
                report.status,
                SolveStatus::Converged,
                "{offer:?}: {report:?}"
            );
            assert_eq!(mu, [1.0, 0.0]);
            assert_eq!(solver.curvature_source(), Some(source));
            assert_eq!(report.max_violation, 0.0);
            assert!(report.gradient_evaluations >= 1 && report.optimality <= 1e-8);
        }
    }

    #[test]
    fn equality_constraint_from_an_infeasible_warm_start() {
        let problem = Quadratic::new(simplex_equality(), &[2.0, 2.0]);
        let mut mu = [5.0, -1.0];
        let report = solve(&problem, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::Converged, "{report:?}");
        assert_close(&mu, &[0.5, 0.5], 1e-9);
        assert!(report.max_violation <= 1e-12);
    }

    #[test]
    fn redundant_constraints() {
        let problem = Quadratic::new(redundant_rows(), &[0.0, 0.0]).offering(Offer::ExactHessian);
        let mut mu = [0.0, 0.0];
        let report = solve(&problem, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::Converged, "{report:?}");
        assert_close(&mu, &[1.5, 1.5], 1e-9);
    }

    #[test]
    fn empty_set_is_an_infeasible_start() {
        let problem = Quadratic::new(empty_set(), &[0.0, 0.0]);
        let mut mu = [0.25, 0.5];
        let report = solve(&problem, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::InfeasibleStart);
        assert_eq!(mu, [0.25, 0.5]);
        assert_eq!(report.gradient_evaluations, 0);
    }

    #[test]
    fn non_finite_cost_or_gradient_is_a_numerical_failure_with_finite_mu() {
        let everywhere = Poisoned {
            constraints: cube(1, -10.0, 10.0),
            everywhere: true,
        };
        let mut mu = [20.0];
        let report = solve(&everywhere, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::NumericalFailure);
        assert_eq!(mu, [10.0]);

        let beyond_half = Poisoned {
            constraints: cube(1, -10.0, 10.0),
            everywhere: false,
        };
        let mut mu = [0.0];
        let report = solve(&beyond_half, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::NumericalFailure);
        assert!(mu[0].is_finite() && mu[0] <= 0.5, "{mu:?}");
        assert!(report.cost.is_finite());
    }

    #[test]
    fn time_and_iteration_limits_return_a_feasible_iterate() {
        let problem = Rosenbrock::new(2)
            .and_then(|r| r.with_bounds(vec![-2.0; 2], vec![0.5; 2]))
            .unwrap()
            .offering(Offer::Gradient);
        let mut mu = [-1.2, 1.0];
        let settings = SolverSettings::default().with_time_limit(Some(Duration::from_nanos(1)));
        let report = solve(&problem, &mut mu, &settings);
        assert_eq!(report.status, SolveStatus::TimeLimit);
        assert_eq!(report.max_violation, 0.0);
        assert_eq!(mu, [-1.2, 0.5]);

        let mut mu = [-1.2, 1.0];
        let report = solve(
            &problem,
            &mut mu,
            &SolverSettings::default().with_max_iterations(2),
        );
        assert_eq!(report.status, SolveStatus::IterationLimit);
        assert_eq!(report.iterations, 2);
        assert!(report.cost < 24.2 && report.max_violation == 0.0);
    }

    #[test]
    fn rosenbrock_with_each_curvature_source() {
        for offer in [Offer::Gradient, Offer::ExactHessian, Offer::GaussNewton] {
            for (hi, expected) in [(INF, [1.0, 1.0]), (0.5, [0.5, 0.25])] {
                let problem = Rosenbrock::bounded(2, hi).unwrap().offering(offer);
                let mut mu = [-1.2, 1.0];
                let settings = SolverSettings::default().with_tolerance(1e-10);
                let report = solve(&problem, &mut mu, &settings);
                assert_eq!(
                    report.status,
                    SolveStatus::Converged,
                    "{offer:?} {hi}: {report:?}"
                );
                assert_close(&mu, &expected, 1e-6);
            }
        }
    }

    #[test]
    fn set_up_mistakes_are_errors() {
        let problem = Quadratic::new(cube(2, 0.0, 1.0), &[0.0, 0.0]);
        let mut solver = PgSqp::new();
        assert!(matches!(
            solver.solve(&problem, &mut (), &mut [0.0], &SolverSettings::default()),
            Err(CoreError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            solver.solve(
                &problem,
                &mut (),
                &mut [0.0, 0.0],
                &SolverSettings::default().with_tolerance(0.0)
            ),
            Err(CoreError::InvalidSetting { .. })
        ));
        let bad = PgSqpSettings::default().with_max_qp_iterations(0);
        assert!(PgSqp::with_settings(bad).is_err());
        assert!(solver.set_settings(bad).is_err());
        assert_eq!(solver.settings(), &PgSqpSettings::default());
        assert_eq!(solver.name(), "pg-sqp");
    }
}
