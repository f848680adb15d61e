//! Real-time iterations: one SQP iteration per control cycle, split into a preparation phase
//! (before the measurement arrives) and a feedback phase (after it), as acados's SQP-RTI.

use std::time::{Duration, Instant};

use mpc_core::{
    check_solve_arguments, CoreError, Problem, SolveReport, SolveStatus, Solver, SolverSettings,
};

use crate::stage_step::{step_is_feasible, StageStep};
use crate::vectors::{all_finite, norm_inf};
use crate::violation_cache::ViolationCache;
use crate::CurvatureSettings;

/// How the last feedback phase computed its step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FeedbackPath {
    /// The Gauss-Newton step with the factors of the preparation phase: one gradient evaluation
    /// at the measured data and a Riccati back-substitution. Taken when the step stays within
    /// the bounds and linear rows.
    Prepared,
    /// One iteration of the wrapped solver at the measured data (its QP with every constraint):
    /// there was no preparation, the problem has no stage structure or has nonlinear rows, or
    /// the prepared step left the feasible set.
    SolverIteration,
}

/// Real-time iterations (Diehl's RTI) around a [`Solver`] `S`: each control cycle takes one
/// Gauss-Newton SQP iteration from the shifted previous solution instead of solving to
/// convergence, so the time per cycle is deterministic and does not grow with the iterations a
/// horizon needs.
///
/// - [`RealTimeIteration::prepare`] runs after the command of a cycle is sent, with the
///   problem's data set to the *predicted* next state: it evaluates the stage model (the
///   Gauss-Newton curvature in stage form, [`mpc_core::StageStructure`]) at µ and factors it by
///   the Riccati recursion — everything that does not need the new measurement.
/// - [`RealTimeIteration::feedback`] runs when the measurement is in, with the problem's data
///   set to it: one gradient evaluation at µ and a back-substitution through the prepared
///   factors give the step; µ + d is taken in full when it meets the bounds and linear rows.
///   Otherwise (or with nonlinear rows, or without a preparation) the feedback is one
///   iteration of `S` at the measured data, whose QP has every constraint.
///
/// What it gives up against a converged solve: the solution is one step from the last one, so
/// after a change of data the iterate needs several cycles to reach the optimum; at a converged
/// point it stays there (the gradient vanishes). No line search: the full Gauss-Newton step.
///
/// As a [`Solver`], [`Solver::solve`] is a preparation and a feedback on the same data.
///
/// # Allocation
/// Buffers of the problem's size on the first use of a size; neither phase allocates after.
pub struct RealTimeIteration<S> {
    solver: S,
    stages: StageStep,
    curvature: CurvatureSettings,
    gradient: Vec<f64>,
    step: Vec<f64>,
    trial: Vec<f64>,
    /// The constraint violation at the last point checked.
    violations: ViolationCache,
    /// The µ the factors were prepared at: a feedback from another µ prepares again.
    prepared_at: Vec<f64>,
    prepared: bool,
    last_path: Option<FeedbackPath>,
}

impl<S: Solver> RealTimeIteration<S> {
    /// Real-time iterations whose fallback iteration is one of `solver`'s, with the default
    /// [`CurvatureSettings`] for the prepared factorisation.
    pub fn new(solver: S) -> Self {
        Self {
            solver,
            stages: StageStep::new(),
            curvature: CurvatureSettings::default(),
            gradient: Vec::new(),
            step: Vec::new(),
            trial: Vec::new(),
            violations: ViolationCache::new(),
            prepared_at: Vec::new(),
            prepared: false,
            last_path: None,
        }
    }

    /// The wrapped solver.
    pub fn solver(&self) -> &S {
        &self.solver
    }

    /// The wrapped solver, e.g. to change its settings.
    pub fn solver_mut(&mut self) -> &mut S {
        &mut self.solver
    }

    /// How the last feedback computed its step (`None` before the first).
    pub fn last_path(&self) -> Option<FeedbackPath> {
        self.last_path
    }

    /// Whether a preparation is waiting for its feedback.
    pub fn is_prepared(&self) -> bool {
        self.prepared
    }

    /// Whether the waiting preparation was made at `mu` (its factors serve a feedback from it).
    fn prepared_for(&self, mu: &[f64]) -> bool {
        self.prepared && self.prepared_at.as_slice() == mu
    }

    /// The preparation phase at µ, with the problem's data set to the predicted next state (and
    /// its modes to those of the prediction): the stage model and its Riccati factors. Returns
    /// the phase's wall time. A problem without a usable stage structure, with nonlinear rows,
    /// or whose stage model cannot be factored prepares nothing: its feedback is then one
    /// iteration of the wrapped solver.
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] when µ does not have the problem's dimension,
    /// [`CoreError::NonFinite`] for a non-finite µ.
    pub fn prepare<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
    ) -> Result<Duration, CoreError> {
        let start = Instant::now();
        self.prepared = false;
        check_solve_arguments(problem, mu, &SolverSettings::default())?;
        self.resize(mu.len());
        self.prepared_at.copy_from_slice(mu);
        self.stages.prepare(problem, true);
        if self.stages.is_active() && problem.nonlinear_constraints().is_none() {
            let cost = self
                .stages
                .evaluate(problem, workspace, mu, &mut self.gradient);
            self.prepared = cost.is_finite()
                && all_finite(&self.gradient)
                && self.stages.unconstrained_step(
                    problem,
                    &self.curvature,
                    &self.gradient,
                    &mut self.step,
                );
        }
        Ok(start.elapsed())
    }

    /// The feedback phase: one iteration from µ (in place) with the problem's data set to the
    /// measurement, through the prepared factors when it can (see the type's docs) — when the
    /// preparation was made at this µ (bit for bit: e.g. the runner's shifted solution; after a
    /// restart it is not, and the feedback is the wrapped solver's iteration). The report's
    /// cost is that at the linearisation point µ (evaluated with the gradient); `iterations` is
    /// 1; the status is `Converged` when the step is within the settings' tolerance, else
    /// `IterationLimit` (one iteration is the budget), or the wrapped solver's.
    ///
    /// # Errors
    /// The wrapped solver's set-up errors, and those of [`RealTimeIteration::prepare`].
    pub fn feedback<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> Result<SolveReport, CoreError> {
        let start = Instant::now();
        check_solve_arguments(problem, mu, settings)?;
        let prepared = self.prepared_for(mu);
        self.prepared = false;
        self.violations.clear();
        if prepared {
            let constraints = problem.constraints();
            let cost = problem.cost_gradient(workspace, mu, &mut self.gradient);
            if cost.is_finite()
                && all_finite(&self.gradient)
                && self.stages.reused_step(&self.gradient, &mut self.step)
                && step_is_feasible(
                    constraints,
                    mu,
                    &self.step,
                    &mut self.trial,
                    settings.constraint_tolerance,
                    &mut self.violations,
                )
            {
                // Feasible to the relative tolerance; the bounds are met exactly, as a runner
                // that treats them as hard expects.
                mu.copy_from_slice(&self.trial);
                constraints.project_onto_bounds(mu);
                let step = norm_inf(&self.step);
                let status = if step <= settings.tolerance {
                    SolveStatus::Converged
                } else {
                    SolveStatus::IterationLimit
                };
                let mut report = SolveReport::new(status);
                report.constraint_tolerance = settings.constraint_tolerance;
                report.cost = cost;
                report.optimality = norm_inf(&self.gradient);
                report.max_violation = self.violations.at(constraints, mu);
                report.iterations = 1;
                report.gradient_evaluations = 1;
                report.elapsed = start.elapsed();
                self.last_path = Some(FeedbackPath::Prepared);
                return Ok(report);
            }
        }
        self.last_path = Some(FeedbackPath::SolverIteration);
        let one = settings.with_max_iterations(1);
        let mut report = self.solver.solve(problem, workspace, mu, &one)?;
        report.elapsed = start.elapsed();
        Ok(report)
    }

    fn resize(&mut self, n: usize) {
        for buffer in [
            &mut self.gradient,
            &mut self.step,
            &mut self.trial,
            &mut self.prepared_at,
        ] {
            if buffer.len() != n {
                buffer.clear();
                buffer.resize(n, 0.0);
            }
        }
    }
}

impl<S: Solver> Solver for RealTimeIteration<S> {
    fn name(&self) -> &'static str {
        "rti"
    }

    /// One real-time iteration on the problem's current data: the feedback phase when a
    /// preparation at this µ is waiting ([`Solver::prepare`], e.g. by
    /// [`mpc_core::RecedingHorizon::prepare_next`] after the last command was sent), else the
    /// preparation and the feedback back to back.
    fn solve<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &mut [f64],
        settings: &SolverSettings,
    ) -> Result<SolveReport, CoreError> {
        let start = Instant::now();
        if !self.prepared_for(mu) {
            RealTimeIteration::prepare(self, problem, workspace, mu)?;
        }
        let mut report = self.feedback(problem, workspace, mu, settings)?;
        report.elapsed = start.elapsed();
        Ok(report)
    }

    fn prepare<P: Problem>(
        &mut self,
        problem: &P,
        workspace: &mut P::Workspace,
        mu: &[f64],
    ) -> Result<Option<Duration>, CoreError> {
        RealTimeIteration::prepare(self, problem, workspace, mu).map(Some)
    }
}
