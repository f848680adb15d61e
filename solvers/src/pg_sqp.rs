//! SQP on the nonlinear gradient projection method (Nocedal & Wright, 2nd ed., §18.6 / §16.7)
//! with a dense dual active-set QP: the projected-gradient SQP of the paper. The driver
//! ([`crate::sqp_driver`]) runs the iterations; this file holds the QP step (Riccati steps on a
//! stage structure, the dense QP, factor reuse) and the merit, the cost itself.

use std::time::Instant;

use mpc_core::{Constraints, CoreError, Problem, SolveReport, SolveStatus, Solver, SolverSettings};

use crate::dual_active_set_qp::{DualActiveSetQp, QpHessian};
use crate::multiplier_estimate::Multipliers;
use crate::sqp_driver::{project_start, Iterate, Run, SqpDriver, SqpRules, SqpStep};
use crate::stage_step::step_is_feasible;
use crate::subproblem::DualSubproblem;
use crate::vectors::{all_finite, norm_inf};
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
    step: ActiveSetStep,
    driver: SqpDriver<DualSubproblem>,
}

/// The QP step of [`PgSqp`]: the Riccati step of the stage model when it is feasible, else the
/// dense dual active-set QP (a projected-gradient step when that fails), on feasible iterates
/// with the cost as the merit.
struct ActiveSetStep {
    settings: PgSqpSettings,
    qp: DualActiveSetQp,
    dense_qps: usize,
    /// Whether the last direction was the Riccati step (no dense QP).
    riccati_direction: bool,
    /// Whether the next direction reuses the Riccati factors.
    reuse_factors: bool,
    reused_factorisations: usize,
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
            step: ActiveSetStep {
                settings: PgSqpSettings::default(),
                qp: DualActiveSetQp::new(),
                dense_qps: 0,
                riccati_direction: false,
                reuse_factors: false,
                reused_factorisations: 0,
            },
            driver: SqpDriver::new(
                DualSubproblem::new(1e-12, 1000),
                DualSubproblem::new(1e-12, 1000),
            ),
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
        &self.step.settings
    }

    /// Replaces the solver-specific settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] when `settings` do not validate (the old ones are kept).
    pub fn set_settings(&mut self, settings: PgSqpSettings) -> Result<(), CoreError> {
        settings.validate()?;
        self.step.settings = settings;
        Ok(())
    }

    /// The curvature source of the last solve (`None` before the first solve or when it stopped
    /// before evaluating the problem).
    pub fn curvature_source(&self) -> Option<CurvatureSource> {
        self.driver.curvature_source()
    }

    /// The multipliers of the nonlinear constraints at the iterate the last solve returned (from
    /// its last QP; empty when the problem has none), in the convention `∇f = Σ yᵢ∇gᵢ + …` of
    /// the Lagrangian `f − yᵀg`: `yᵢ > 0` where the lower side `lᵢ` holds, `yᵢ < 0` where the
    /// upper side does, `0` for an inactive row.
    pub fn nonlinear_multipliers(&self) -> &[f64] {
        self.driver.nonlinear().nonlinear_multipliers()
    }

    /// The multipliers of the linear rows at the iterate the last solve of a problem with
    /// nonlinear constraints returned, in the same convention as the nonlinear ones.
    pub fn linear_multipliers(&self) -> &[f64] {
        self.driver.nonlinear().linear_multipliers()
    }

    /// The Lagrange multipliers of every bound, linear row and nonlinear row at `mu` (the point
    /// the last solve returned), estimated on the constraints active there, with the KKT
    /// residual computed from them ([`crate::MultiplierEstimate`], activity tolerance
    /// [`crate::DEFAULT_ACTIVITY_TOLERANCE`]); in the convention `∇f = Σ yᵢ∇cᵢ` (`yᵢ > 0` at a
    /// lower side, `< 0` at an upper side). Allocates on first use; not for a hot path.
    ///
    /// # Errors
    /// As [`crate::MultiplierEstimate::at`].
    pub fn multipliers<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
    ) -> Result<&Multipliers, CoreError> {
        self.driver.multipliers(problem, workspace, mu)
    }

    /// Iterations of the last solve (of a problem with nonlinear constraints) whose linearised
    /// constraints were inconsistent, so that the step came from the elastic QP (feasibility
    /// restoration).
    pub fn elastic_steps(&self) -> usize {
        self.driver.nonlinear().elastic_steps()
    }

    /// Second-order corrections taken in the last solve (of a problem with nonlinear
    /// constraints).
    pub fn second_order_corrections(&self) -> usize {
        self.driver.nonlinear().corrections()
    }

    /// Whether the last solve had its Riccati steps on (the problem's stage structure); the
    /// iterations that fell back to a dense QP are counted by [`PgSqp::dense_qps`].
    pub fn used_stage_structure(&self) -> bool {
        self.driver.used_stage_structure()
    }

    /// Dense QP subproblems of the last solve (every one with no stage structure; with it, the
    /// iterations whose unconstrained step was infeasible).
    pub fn dense_qps(&self) -> usize {
        self.step.dense_qps
    }

    /// Steps of the last solve computed with the Riccati factors of an earlier iterate
    /// ([`PgSqpSettings::factor_reuse`]; a step computed just before the solve stopped — at its
    /// iteration or time limit, or stalled — counts too, as in [`PgSqp::dense_qps`]).
    pub fn reused_factorisations(&self) -> usize {
        self.step.reused_factorisations
    }
}

impl ActiveSetStep {
    /// Whether `mu + iterate.step` (written into `iterate.trial`) satisfies every constraint to
    /// the QP's feasibility tolerance.
    fn step_is_feasible(&self, iterate: &mut Iterate, set: &Constraints, mu: &[f64]) -> bool {
        step_is_feasible(
            set,
            mu,
            &iterate.step,
            &mut iterate.trial,
            self.settings.qp_feasibility_tolerance,
            &mut iterate.violations,
        )
    }

    /// Computes the step `d` into `iterate.step` at `mu`; returns the first-order residual, or
    /// `None` when even the projected-gradient QP failed. Counts its evaluations (dense
    /// curvature for a fallback QP, stage model after a reused step failed) in `run.report`.
    fn qp_step<P: Problem>(&mut self, iterate: &mut Iterate, run: &mut Run<'_, P>) -> Option<f64> {
        let (problem, mu) = (run.problem, &*run.mu);
        let set = problem.constraints();
        self.riccati_direction = false;
        if iterate.stages.is_active() {
            if self.reuse_factors {
                if iterate
                    .stages
                    .reused_step(&iterate.gradient, &mut iterate.step)
                    && self.step_is_feasible(iterate, set, mu)
                {
                    self.riccati_direction = true;
                    self.reused_factorisations += 1;
                    return Some(norm_inf(&iterate.gradient));
                }
                // The stale step failed: the stage model at µ for a fresh Riccati step.
                iterate
                    .stages
                    .evaluate(problem, run.workspace, mu, &mut iterate.work);
                run.report.gradient_evaluations += 1;
            }
            if iterate.stages.unconstrained_step(
                problem,
                &self.settings.curvature,
                &iterate.gradient,
                &mut iterate.step,
            ) && self.step_is_feasible(iterate, set, mu)
            {
                self.riccati_direction = true;
                return Some(norm_inf(&iterate.gradient));
            }
            iterate.stages.suspend();
            iterate
                .curvature
                .evaluate(problem, run.workspace, mu, &mut iterate.work);
            run.report.gradient_evaluations += 1;
        }
        self.dense_qps += 1;
        self.qp.load_shifted(set, mu);
        if iterate
            .curvature
            .factor(&self.settings.curvature, set, mu, &iterate.gradient)
            && self
                .qp
                .solve(
                    QpHessian::Factored(iterate.curvature.cholesky()),
                    &iterate.gradient,
                )
                .is_ok()
        {
            iterate.step.copy_from_slice(self.qp.solution());
            return Some(
                self.qp
                    .kkt_residual_at_origin(&iterate.gradient, &mut iterate.work),
            );
        }
        self.qp.solve(QpHessian::Identity, &iterate.gradient).ok()?;
        iterate.step.copy_from_slice(self.qp.solution());
        Some(norm_inf(&iterate.step))
    }
}

impl SqpStep for ActiveSetStep {
    type Subproblem = DualSubproblem;

    const STAGE_MODEL_IS_CURVATURE: bool = false;

    fn rules(&self) -> SqpRules {
        SqpRules {
            line_search: self.settings.line_search,
            curvature: self.settings.curvature,
            penalty_factor: self.settings.penalty_factor,
        }
    }

    fn reset(&mut self) {
        self.dense_qps = 0;
        self.reused_factorisations = 0;
    }

    fn configure_nonlinear(
        &self,
        (qp, elastic): (&mut DualSubproblem, &mut DualSubproblem),
        _settings: &SolverSettings,
    ) -> (f64, usize) {
        let (tolerance, iterations) = (
            self.settings.qp_feasibility_tolerance,
            self.settings.max_qp_iterations,
        );
        qp.configure(tolerance, iterations);
        elastic.configure(tolerance, iterations);
        (tolerance, iterations)
    }

    /// Projects the warm start onto the constraint set (the QP's deadline is the solve's from
    /// then on).
    fn begin<P: Problem>(&mut self, iterate: &mut Iterate, run: &mut Run<'_, P>) -> bool {
        let set = run.problem.constraints();
        self.qp.resize(run.mu.len(), set.linear_rows());
        self.qp.configure(
            self.settings.qp_feasibility_tolerance,
            self.settings.max_qp_iterations,
        );
        self.reuse_factors = false;
        self.riccati_direction = false;
        match project_start(
            &mut self.qp,
            set,
            run.mu,
            &mut iterate.trial,
            run.start,
            run.settings,
        ) {
            Ok(deadline) => {
                self.qp.set_deadline(deadline);
                true
            }
            Err(report) => {
                run.report = report;
                false
            }
        }
    }

    fn uses_stages<P: Problem>(&self, _problem: &P, source: CurvatureSource) -> bool {
        self.settings.stage_structure
            && self.settings.curvature.choice == CurvatureChoice::Automatic
            && source != CurvatureSource::Bfgs
    }

    /// The residual with `λ = 0`, `‖∇f‖∞`.
    fn converged_without_qp<P: Problem>(
        &mut self,
        iterate: &Iterate,
        run: &Run<'_, P>,
    ) -> Option<f64> {
        let stationarity = norm_inf(&iterate.gradient);
        (stationarity <= run.tolerance
            && iterate.violations.at(run.problem.constraints(), run.mu)
                <= run.settings.constraint_tolerance)
            .then_some(stationarity)
    }

    fn direction<P: Problem>(
        &mut self,
        iterate: &mut Iterate,
        run: &mut Run<'_, P>,
    ) -> Result<f64, SolveStatus> {
        self.qp_step(iterate, run).ok_or_else(|| {
            if run.deadline().is_some_and(|d| Instant::now() >= d) {
                SolveStatus::TimeLimit
            } else {
                SolveStatus::NumericalFailure
            }
        })
    }

    /// The cost: the iterates are feasible.
    fn merit(&mut self, _set: &Constraints, _mu: &[f64], cost: f64, slope: f64) -> (f64, f64) {
        (cost, slope)
    }

    fn clamps(&self, _set: &Constraints, _mu: &[f64]) -> bool {
        true
    }

    /// After a Riccati step: [`SqpStep::evaluate_after_step`] then starts from `∇f(µ₊)`.
    fn wants_trial_gradient(&self) -> bool {
        self.riccati_direction && self.settings.factor_reuse > 0.0
    }

    fn trial_merit(&mut self, _set: &Constraints, _trial: &[f64], cost: f64) -> f64 {
        cost
    }

    /// After an iteration whose step was the Riccati step, first `f` and `∇f` alone (those of
    /// the line search's first trial when it was accepted, [`SqpStep::wants_trial_gradient`]): the next
    /// iteration reuses the Riccati factors when `‖∇f(µ₊)‖∞ ≤ max(factor_reuse · ‖∇f(µ)‖∞,
    /// tolerance)`; otherwise the curvature at `µ₊` too.
    fn evaluate_after_step<P: Problem>(
        &mut self,
        iterate: &mut Iterate,
        run: &mut Run<'_, P>,
    ) -> (f64, usize) {
        self.reuse_factors = false;
        let mut evaluations = 0;
        if self.wants_trial_gradient() {
            let cost = if iterate.trial_gradient_is_current {
                iterate.gradient.copy_from_slice(&iterate.trial_gradient);
                iterate.trial_cost
            } else {
                evaluations = 1;
                run.problem
                    .cost_gradient(run.workspace, &iterate.trial, &mut iterate.gradient)
            };
            if !(cost.is_finite() && all_finite(&iterate.gradient)) {
                return (cost, evaluations);
            }
            let limit = (self.settings.factor_reuse * norm_inf(&iterate.previous_gradient))
                .max(run.tolerance);
            if norm_inf(&iterate.gradient) <= limit {
                self.reuse_factors = true;
                return (cost, evaluations);
            }
        }
        (
            iterate.evaluate_trial(run.problem, run.workspace),
            evaluations + 1,
        )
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
        self.driver
            .solve(&mut self.step, problem, workspace, mu, settings)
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
