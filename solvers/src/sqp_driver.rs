//! The SQP driver both SQP solvers run: the argument checks, the path of problems with nonlinear
//! rows ([`MeritSqp`]), the preparation of the curvature and the stage structure, the loop with
//! its termination tests, line search and curvature update, and the report. What differs between
//! the solvers — the QP subproblem that gives the step and the merit function of the line search
//! — is an [`SqpStep`].

use std::time::Instant;

use mpc_core::{
    check_solve_arguments, Constraints, CoreError, Problem, SolveReport, SolveStatus,
    SolverSettings,
};

use crate::curvature_model::CurvatureModel;
use crate::dual_active_set_qp::DualActiveSetQp;
use crate::line_search::{backtrack, noise_allowance, LineSearchOutcome};
use crate::linearized_constraints::worst_row;
use crate::merit_sqp::MeritSqp;
use crate::multiplier_estimate::{MultiplierEstimate, Multipliers, DEFAULT_ACTIVITY_TOLERANCE};
use crate::stage_step::StageStep;
use crate::subproblem::SubproblemQp;
use crate::vectors::{all_finite, dot, norm_inf};
use crate::violation_cache::ViolationCache;
use crate::{CurvatureSettings, CurvatureSource, LineSearchSettings};

/// The settings every path of both SQP solvers applies.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SqpRules {
    /// Line search on the merit function.
    pub(crate) line_search: LineSearchSettings,
    /// Curvature source and regularisation.
    pub(crate) curvature: CurvatureSettings,
    /// `ρ`: the penalty of an ℓ1 merit is kept at least `ρ · ‖y‖∞` of the QP multipliers.
    pub(crate) penalty_factor: f64,
}

/// The solve in progress, as the driver shows it to its [`SqpStep`].
pub(crate) struct Run<'a, P: Problem> {
    /// The problem.
    pub(crate) problem: &'a P,
    /// The problem's workspace.
    pub(crate) workspace: &'a mut P::Workspace,
    /// The iterate `µ` (the caller's warm start, then the result).
    pub(crate) mu: &'a mut [f64],
    /// The common settings of the solve.
    pub(crate) settings: &'a SolverSettings,
    /// When the solve started.
    pub(crate) start: Instant,
    /// The first-order tolerance: `settings.tolerance`, scaled by `max(1, ‖∇f(µ₀)‖∞)` once the
    /// start is evaluated.
    pub(crate) tolerance: f64,
    /// The report so far; `report.cost` is the cost at `µ`.
    pub(crate) report: SolveReport,
}

impl<P: Problem> Run<'_, P> {
    /// The wall-clock deadline of [`SolverSettings::time_limit`] (`None`: none).
    pub(crate) fn deadline(&self) -> Option<Instant> {
        deadline(self.start, self.settings)
    }
}

/// The iterate's gradient, curvature and step, which the driver and its [`SqpStep`] share.
pub(crate) struct Iterate {
    /// The curvature matrix `B` at the iterate.
    pub(crate) curvature: CurvatureModel,
    /// The stage model at the iterate and its Riccati factors, when the step uses them.
    pub(crate) stages: StageStep,
    /// `∇f(µ)`.
    pub(crate) gradient: Vec<f64>,
    /// `∇f` at the previous iterate, then the gradient change `y` of the curvature update.
    pub(crate) previous_gradient: Vec<f64>,
    /// The step `d` of the QP, then the accepted step `s`.
    pub(crate) step: Vec<f64>,
    /// The trial point of the line search, then the accepted iterate.
    pub(crate) trial: Vec<f64>,
    /// `∇f` at the line search's first trial point, when the step asked for it
    /// ([`SqpStep::wants_trial_gradient`]).
    pub(crate) trial_gradient: Vec<f64>,
    /// `f` at the accepted trial point, and whether `trial_gradient` is `∇f` there (the first
    /// trial was accepted and its gradient evaluated).
    pub(crate) trial_cost: f64,
    pub(crate) trial_gradient_is_current: bool,
    /// Scratch of the problem's dimension.
    pub(crate) work: Vec<f64>,
    /// The constraint violation at the last point checked.
    pub(crate) violations: ViolationCache,
}

impl Iterate {
    fn new() -> Self {
        Self {
            curvature: CurvatureModel::new(),
            stages: StageStep::new(),
            gradient: Vec::new(),
            previous_gradient: Vec::new(),
            step: Vec::new(),
            trial: Vec::new(),
            trial_gradient: Vec::new(),
            trial_cost: f64::NAN,
            trial_gradient_is_current: false,
            work: Vec::new(),
            violations: ViolationCache::new(),
        }
    }

    fn resize(&mut self, n: usize) {
        for buffer in [
            &mut self.gradient,
            &mut self.previous_gradient,
            &mut self.step,
            &mut self.trial,
            &mut self.trial_gradient,
            &mut self.work,
        ] {
            if buffer.len() != n {
                buffer.clear();
                buffer.resize(n, 0.0);
            }
        }
    }

    /// `f` (returned) and `∇f` into `self.gradient` at the accepted point `self.trial`, with
    /// the curvature there ([`evaluate`]).
    pub(crate) fn evaluate_trial<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
    ) -> f64 {
        evaluate(
            &mut self.stages,
            &mut self.curvature,
            problem,
            workspace,
            &self.trial,
            &mut self.gradient,
        )
    }
}

/// `f(point)` (returned) and `∇f(point)` into `gradient`, with the stage model while the stage
/// step is active, else with the curvature model's `B`.
pub(crate) fn evaluate<P: Problem>(
    stages: &mut StageStep,
    curvature: &mut CurvatureModel,
    problem: &P,
    workspace: &mut P::Workspace,
    point: &[f64],
    gradient: &mut [f64],
) -> f64 {
    if stages.is_active() {
        stages.evaluate(problem, workspace, point, gradient)
    } else {
        curvature.evaluate(problem, workspace, point, gradient)
    }
}

/// The wall-clock deadline of `settings.time_limit` for a solve that started at `start`.
pub(crate) fn deadline(start: Instant, settings: &SolverSettings) -> Option<Instant> {
    settings
        .time_limit
        .and_then(|limit| start.checked_add(limit))
}

/// The status that ends a solve before its next step: the last step was too short
/// (`stalled`), the iteration limit is reached or the time limit has passed.
pub(crate) fn stop_before_step(
    stalled: bool,
    iterations: usize,
    settings: &SolverSettings,
    start: Instant,
) -> Option<SolveStatus> {
    if stalled {
        Some(SolveStatus::Stalled)
    } else if iterations >= settings.max_iterations {
        Some(SolveStatus::IterationLimit)
    } else if settings
        .time_limit
        .is_some_and(|limit| start.elapsed() >= limit)
    {
        Some(SolveStatus::TimeLimit)
    } else {
        None
    }
}

/// Moves the warm start `mu` to its Euclidean projection onto the bounds and linear rows of
/// `set` (the dual active-set QP `min ½‖x − µ₀‖²` of `projection`, `trial` its scratch), so that
/// the iterates of a feasible-iterate SQP start feasible. Returns the solve's deadline (from here
/// on a long QP stops at the time budget too), or the report of
/// [`SolveStatus::InfeasibleStart`] with `mu` unchanged when the projection fails.
pub(crate) fn project_start(
    projection: &mut DualActiveSetQp,
    set: &Constraints,
    mu: &mut [f64],
    trial: &mut [f64],
    start: Instant,
    settings: &SolverSettings,
) -> Result<Option<Instant>, SolveReport> {
    projection.load_matrix(set.linear());
    projection.set_deadline(None);
    trial.copy_from_slice(mu);
    if projection.project(set, trial).is_err() {
        let mut report = SolveReport::new(SolveStatus::InfeasibleStart);
        report.constraint_tolerance = settings.constraint_tolerance;
        report.max_violation = set.max_violation(mu);
        report.worst_constraint = worst_row::<()>(set, None, mu, &[]);
        report.elapsed = start.elapsed();
        return Err(report);
    }
    mu.copy_from_slice(trial);
    Ok(deadline(start, settings))
}

/// The secant pair of a curvature update: the accepted step `s = trial − mu` into `step` and
/// the gradient change `y = gradient − previous_gradient` into `previous_gradient`.
pub(crate) fn secant_pair(
    step: &mut [f64],
    trial: &[f64],
    mu: &[f64],
    previous_gradient: &mut [f64],
    gradient: &[f64],
) {
    for (((s, t), m), y) in step
        .iter_mut()
        .zip(trial)
        .zip(mu)
        .zip(previous_gradient.iter_mut())
    {
        *s = t - m;
        *y = -*y;
    }
    for (y, g) in previous_gradient.iter_mut().zip(gradient) {
        *y += g;
    }
}

/// What an SQP solver plugs into the driver: the QP subproblem that gives the step and the merit
/// function of the line search. [`SqpDriver::solve`] calls, for a problem without nonlinear
/// rows: [`SqpStep::begin`], [`SqpStep::uses_stages`], [`SqpStep::start`], then per iteration
/// [`SqpStep::converged_without_qp`], [`SqpStep::direction`], [`SqpStep::polish`] when the
/// residual meets the tolerance at an infeasible iterate, [`SqpStep::merit`],
/// [`SqpStep::clamps`], [`SqpStep::trial_merit`] in the line search and
/// [`SqpStep::evaluate_after_step`], and last [`SqpStep::finish`].
pub(crate) trait SqpStep {
    /// The QP solver of the subproblems of the nonlinear-row SQP ([`MeritSqp`]).
    type Subproblem: SubproblemQp;

    /// Whether a prepared stage model is the curvature the step uses (then the reported
    /// [`CurvatureSource::StageModel`]) rather than a shortcut beside the dense curvature.
    const STAGE_MODEL_IS_CURVATURE: bool;

    /// The line search, curvature and penalty settings.
    fn rules(&self) -> SqpRules;

    /// Forgets the counts of the last solve (before the path is chosen).
    fn reset(&mut self);

    /// Configures both subproblem solvers of the nonlinear-row SQP for a solve with `settings`;
    /// returns the feasibility tolerance and the iteration cap of its start projection.
    fn configure_nonlinear(
        &self,
        subproblems: (&mut Self::Subproblem, &mut Self::Subproblem),
        settings: &SolverSettings,
    ) -> (f64, usize);

    /// Sizes the step's buffers and prepares the warm start before the problem is evaluated
    /// (`iterate`'s buffers are sized). Returns whether the solve goes on; if not, it ends with
    /// `run.report`.
    fn begin<P: Problem>(&mut self, iterate: &mut Iterate, run: &mut Run<'_, P>) -> bool;

    /// Whether the step uses `problem`'s stage structure, with the curvature from `source`.
    fn uses_stages<P: Problem>(&self, problem: &P, source: CurvatureSource) -> bool;

    /// Called once the start is evaluated (`run.tolerance` is scaled).
    fn start<P: Problem>(&mut self, _iterate: &Iterate, _run: &Run<'_, P>) {}

    /// A first-order residual at `µ` that needs no QP, when it meets the tolerance at a feasible
    /// `µ` (the solve has then converged).
    fn converged_without_qp<P: Problem>(
        &mut self,
        iterate: &Iterate,
        run: &Run<'_, P>,
    ) -> Option<f64>;

    /// Solves the QP subproblem at `µ`: the step into `iterate.step`, and returns the
    /// first-order residual at `µ` ([`SolveReport::optimality`]), or the status that ends the
    /// solve. Evaluations of the problem it makes are counted in `run.report`.
    fn direction<P: Problem>(
        &mut self,
        iterate: &mut Iterate,
        run: &mut Run<'_, P>,
    ) -> Result<f64, SolveStatus>;

    /// Moves an iterate whose residual meets the tolerance but which violates the constraints
    /// onto the feasible set, with its cost (`run.report.cost`) and gradient; returns whether it
    /// did (the iteration then starts again from there).
    fn polish<P: Problem>(&mut self, _iterate: &mut Iterate, _run: &mut Run<'_, P>) -> bool {
        false
    }

    /// The merit at `mu` and its directional derivative along the step, from the cost `cost`
    /// and the cost's directional derivative `slope` there.
    fn merit(&mut self, set: &Constraints, mu: &[f64], cost: f64, slope: f64) -> (f64, f64);

    /// Whether the trial points of the line search from `mu` are clamped into the bounds.
    fn clamps(&self, set: &Constraints, mu: &[f64]) -> bool;

    /// Whether the line search evaluates `f` and `∇f` together at its first trial point (into
    /// [`Iterate::trial_gradient`]): worth it when [`SqpStep::evaluate_after_step`] needs `∇f`
    /// at the accepted point and the full step is usually accepted.
    fn wants_trial_gradient(&self) -> bool {
        false
    }

    /// The merit at the trial point `trial`, whose cost is `cost`.
    fn trial_merit(&mut self, set: &Constraints, trial: &[f64], cost: f64) -> f64;

    /// `f` (returned) and `∇f` into `iterate.gradient` at the accepted point `iterate.trial`,
    /// and what the next direction needs there (`∇f(µ)` is in `iterate.previous_gradient`);
    /// also returns the number of evaluations.
    fn evaluate_after_step<P: Problem>(
        &mut self,
        iterate: &mut Iterate,
        run: &mut Run<'_, P>,
    ) -> (f64, usize) {
        (iterate.evaluate_trial(run.problem, run.workspace), 1)
    }

    /// Turns the status the loop stopped with (`run.report.status`) into the solve's, with the
    /// `µ` and cost to return.
    fn finish<P: Problem>(&mut self, _iterate: &mut Iterate, _run: &mut Run<'_, P>) {}
}

/// The state of the SQP driver, owned by a solver and reused across solves.
pub(crate) struct SqpDriver<Q: SubproblemQp> {
    iterate: Iterate,
    source: Option<CurvatureSource>,
    /// The SQP for problems with nonlinear constraints.
    nonlinear: Box<MeritSqp<Q>>,
    /// The multiplier estimate of [`SqpDriver::multipliers`] (boxed: it is rarely used).
    multiplier_estimate: Box<MultiplierEstimate>,
}

impl<Q: SubproblemQp> SqpDriver<Q> {
    /// A driver whose nonlinear-row SQP solves its subproblems with `qp` and its elastic
    /// subproblems with `elastic_qp`.
    pub(crate) fn new(qp: Q, elastic_qp: Q) -> Self {
        Self {
            iterate: Iterate::new(),
            source: None,
            nonlinear: Box::new(MeritSqp::new(qp, elastic_qp)),
            multiplier_estimate: Box::new(MultiplierEstimate::new()),
        }
    }

    /// The curvature source of the last solve (`None` before the first solve or when it stopped
    /// before evaluating the problem).
    pub(crate) fn curvature_source(&self) -> Option<CurvatureSource> {
        self.source
    }

    /// The nonlinear-row SQP, with what its last solve found.
    pub(crate) fn nonlinear(&self) -> &MeritSqp<Q> {
        &self.nonlinear
    }

    /// Whether the last solve prepared the problem's stage structure.
    pub(crate) fn used_stage_structure(&self) -> bool {
        self.iterate.stages.was_prepared()
    }

    /// The multiplier estimate at `mu` ([`MultiplierEstimate::at`], activity tolerance
    /// [`DEFAULT_ACTIVITY_TOLERANCE`]).
    ///
    /// # Errors
    /// As [`MultiplierEstimate::at`].
    pub(crate) fn multipliers<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
    ) -> Result<&Multipliers, CoreError> {
        self.multiplier_estimate
            .at(problem, workspace, mu, DEFAULT_ACTIVITY_TOLERANCE)
    }

    /// Solves `problem` from `mu` with the QP step and merit of `step`.
    ///
    /// # Errors
    /// The set-up errors of [`check_solve_arguments`] and of [`MeritSqp::solve`].
    pub(crate) fn solve<S: SqpStep<Subproblem = Q>, P: Problem>(
        &mut self,
        step: &mut S,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> Result<SolveReport, CoreError> {
        check_solve_arguments(problem, mu, settings)?;
        step.reset();
        self.iterate.stages.reset();
        let rules = step.rules();
        if problem.nonlinear_constraints().is_some() {
            let (tolerance, iterations) =
                step.configure_nonlinear(self.nonlinear.subproblems_mut(), settings);
            let report = self.nonlinear.solve(
                problem, workspace, mu, settings, &rules, tolerance, iterations,
            );
            self.source = self.nonlinear.curvature_source();
            return report;
        }
        let set = problem.constraints();
        let iterate = &mut self.iterate;
        iterate.resize(problem.dimension());
        iterate.violations.clear();
        self.source = None;
        let mut run = Run {
            problem,
            workspace,
            mu,
            settings,
            start: Instant::now(),
            tolerance: settings.tolerance,
            report: SolveReport {
                constraint_tolerance: settings.constraint_tolerance,
                ..SolveReport::new(SolveStatus::Converged)
            },
        };
        if !step.begin(iterate, &mut run) {
            return Ok(run.report);
        }

        iterate.curvature.prepare(problem, rules.curvature.choice);
        let uses_stages = step.uses_stages(problem, iterate.curvature.source());
        iterate.stages.prepare(problem, uses_stages);
        self.source = Some(
            if S::STAGE_MODEL_IS_CURVATURE && iterate.stages.was_prepared() {
                CurvatureSource::StageModel
            } else {
                iterate.curvature.source()
            },
        );
        run.report.cost = evaluate(
            &mut iterate.stages,
            &mut iterate.curvature,
            problem,
            run.workspace,
            run.mu,
            &mut iterate.gradient,
        );
        run.report.gradient_evaluations += 1;
        if !(run.report.cost.is_finite() && all_finite(&iterate.gradient)) {
            run.report.status = SolveStatus::NumericalFailure;
            run.report.max_violation = iterate.violations.at(set, run.mu);
            run.report.elapsed = run.start.elapsed();
            return Ok(run.report);
        }
        iterate.curvature.start(&iterate.gradient);
        run.tolerance = settings.tolerance * norm_inf(&iterate.gradient).max(1.0);
        step.start(iterate, &run);
        let mut stalled = false;

        run.report.status = loop {
            if let Some(residual) = step.converged_without_qp(iterate, &run) {
                run.report.optimality = residual;
                break SolveStatus::Converged;
            }
            run.report.optimality = match step.direction(iterate, &mut run) {
                Ok(optimality) => optimality,
                Err(status) => break status,
            };
            if run.report.optimality <= run.tolerance {
                if iterate.violations.at(set, run.mu) <= settings.constraint_tolerance {
                    break SolveStatus::Converged;
                }
                if step.polish(iterate, &mut run) {
                    continue;
                }
            }
            if let Some(status) =
                stop_before_step(stalled, run.report.iterations, settings, run.start)
            {
                break status;
            }

            let (merit, slope) = step.merit(
                set,
                run.mu,
                run.report.cost,
                dot(&iterate.gradient, &iterate.step),
            );
            if slope.is_nan() || slope > noise_allowance(&rules.line_search, merit) {
                break SolveStatus::Stalled;
            }
            let clamp = step.clamps(set, run.mu);
            let with_gradient = step.wants_trial_gradient();
            let (trial, direction) = (&mut iterate.trial, &iterate.step);
            let trial_gradient = &mut iterate.trial_gradient;
            let (mu, workspace) = (&*run.mu, &mut *run.workspace);
            let mut cost_evaluations = 0;
            let mut trial_cost = f64::NAN;
            let outcome = backtrack(&rules.line_search, merit, slope, |alpha| {
                for ((t, m), d) in trial.iter_mut().zip(mu).zip(direction) {
                    *t = m + alpha * d;
                }
                if clamp {
                    set.project_onto_bounds(trial);
                }
                cost_evaluations += 1;
                trial_cost = if with_gradient && cost_evaluations == 1 {
                    problem.cost_gradient(workspace, trial, trial_gradient)
                } else {
                    problem.cost(workspace, trial)
                };
                step.trial_merit(set, trial, trial_cost)
            });
            let first_with_gradient = usize::from(with_gradient && cost_evaluations > 0);
            run.report.gradient_evaluations += first_with_gradient;
            run.report.cost_evaluations += cost_evaluations - first_with_gradient;
            iterate.trial_cost = trial_cost;
            iterate.trial_gradient_is_current = with_gradient && cost_evaluations == 1;
            match outcome {
                LineSearchOutcome::Accepted { .. } => {}
                LineSearchOutcome::NoDecrease => break SolveStatus::Stalled,
                LineSearchOutcome::NonFinite => break SolveStatus::NumericalFailure,
            }

            iterate.previous_gradient.copy_from_slice(&iterate.gradient);
            let (new_cost, evaluations) = step.evaluate_after_step(iterate, &mut run);
            run.report.gradient_evaluations += evaluations;
            if !(new_cost.is_finite() && all_finite(&iterate.gradient)) {
                iterate.gradient.copy_from_slice(&iterate.previous_gradient);
                break SolveStatus::NumericalFailure;
            }
            secant_pair(
                &mut iterate.step,
                &iterate.trial,
                run.mu,
                &mut iterate.previous_gradient,
                &iterate.gradient,
            );
            iterate
                .curvature
                .update(&iterate.step, &iterate.previous_gradient, &rules.curvature);
            stalled =
                norm_inf(&iterate.step) <= settings.step_tolerance * norm_inf(run.mu).max(1.0);
            run.mu.copy_from_slice(&iterate.trial);
            run.report.cost = new_cost;
            run.report.iterations += 1;
        };
        step.finish(iterate, &mut run);
        run.report.max_violation = iterate.violations.at(set, run.mu);
        run.report.elapsed = run.start.elapsed();
        Ok(run.report)
    }
}
