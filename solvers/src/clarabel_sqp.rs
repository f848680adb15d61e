//! SQP with QP subproblems solved by Clarabel's interior-point method and an ℓ1 merit function.
//! The driver ([`crate::sqp_driver`]) runs the iterations; this file holds the QP step
//! (unconstrained minimisers, Clarabel's QP in condensed or multiple-shooting form, the polish
//! onto the feasible set) and the ℓ1 merit.

use clarabel::solver::DefaultSettings;
use mpc_core::{
    interval_violation, Constraints, CoreError, Problem, SolveReport, SolveStatus, Solver,
    SolverSettings, StateEntry,
};

use crate::clarabel_qp::{subproblem_settings, ClarabelOutcome, ClarabelQp, QpCurvature};
use crate::dual_active_set_qp::{DualActiveSetQp, QpHessian};
use crate::linearized_constraints::worst_row;
use crate::multiple_shooting::{StageCurvature, StageDynamics};
use crate::multiplier_estimate::Multipliers;
use crate::sqp_driver::{evaluate, Iterate, Run, SqpDriver, SqpRules, SqpStep};
use crate::stage_step::step_is_feasible;
use crate::subproblem::ClarabelSubproblem;
use crate::vectors::{all_finite, norm_inf};
use crate::{ClarabelSqpSettings, CurvatureSource};

/// SQP whose QP subproblems are solved by Clarabel, globalised by the ℓ1 merit function.
///
/// # Algorithm
/// Each iteration builds the curvature `B` exactly as [`crate::PgSqp`] does
/// ([`CurvatureSource`], shifted to be positive definite), passes
/// `min ½dᵀ(B + δI)d + gᵀd` with the bounds and linear constraints shifted to the current `µ`
/// to Clarabel (upper-triangular `P` in CSC form, `NonnegativeConeT` rows for finite sides,
/// `ZeroConeT` rows for `l = u`), and backtracks (Armijo, first trial `α = 1`) on the merit
/// `φ(µ) = f(µ) + ν · ‖violation(µ)‖₁` along the step, with `ν ← max(ν, ρ‖z‖∞)` from the QP
/// multipliers `z` and directional derivative `gᵀd − ν‖violation(µ)‖₁`. From an iterate within
/// the bounds, trial points are clamped into them (Clarabel's interior-point steps may overshoot
/// them by its tolerance, and a bound violation never lowers the merit). The warm start is used as given; iterates may
/// violate the linear constraints (and, from an infeasible warm start, the bounds) until a full
/// step is taken.
///
/// A QP whose unconstrained minimiser `−(B + δI)⁻¹g` satisfies every constraint is not passed to
/// Clarabel: that minimiser is its solution, with zero multipliers
/// ([`ClarabelSqpSettings::unconstrained_steps`]; a Riccati solve of the stage model, or the
/// Cholesky factors of the condensed `B`); after the first minimiser that violates a constraint
/// (or cannot be computed: a failed factorisation, a reduced Hessian), Clarabel solves every
/// remaining QP of the solve ([`ClarabelSqp::interior_point_solves`]
/// counts them). For a problem with a [`mpc_core::StageStructure`] the QPs are written in
/// multiple-shooting form from [`crate::QpForm::MULTIPLE_SHOOTING_MIN_STAGES`] stages
/// ([`ClarabelSqpSettings::qp_form`]): the states as variables, the dynamics as equality rows,
/// the stage model as the curvature, each linear row that bounds one state entry
/// ([`mpc_core::StageStructure::state_row`]) on that variable, so that Clarabel's KKT matrix is
/// banded instead of holding the dense condensed `B`.
///
/// Sides of linear rows that no step within the bounds can reach are left out of the QP (they are
/// redundant). The Clarabel solver and its CSC sparsity pattern are built once per row layout
/// (problem size and set of finite, reachable constraint sides) and updated in place with
/// `update_P`/`update_q`/`update_A`/`update_b` afterwards, across iterations and across solves
/// (presolve and chordal decomposition are off and structural zeros are kept, as Clarabel 0.11
/// requires for updates). Clarabel's equilibration is off (it makes the ∆t²-scaled state-limit
/// rows of MPC problems fail with `InsufficientProgress`). Each QP gets what is left of
/// `time_limit`, counted from the start of that QP solve (Clarabel 0.11 would also count the setup
/// and the post-processing of every earlier solve of a reused solver).
///
/// # Termination
/// As [`crate::PgSqp`], with the KKT residual
/// `max(‖∇f + Aᵀz‖∞, max_r min(z_r, s_r))` from Clarabel's multipliers (`s_r` the slack of row
/// `r` at `µ`), scaled by `max(1, ‖∇f(µ₀)‖∞)`. Before each QP, an iterate within
/// `constraint_tolerance` is also tested with the projected-gradient residual
/// `‖P(µ − ∇f) − µ‖∞` of [`crate::PgSqp`] (the in-crate dual active-set projection, microseconds
/// instead of an interior-point solve); when it meets the tolerance the solve converges without a
/// QP and [`SolveReport::optimality`] holds it. When the KKT residual is small but the violation
/// exceeds `constraint_tolerance`, the iterate is polished by its Euclidean projection onto the
/// feasible set (the dual active-set projection of [`crate::PgSqp`]) and the test repeated. The
/// usable non-converged statuses (`Stalled`, `IterationLimit`, `TimeLimit`) also return a
/// projected, feasible iterate; its [`SolveReport::optimality`] is the one measured before that
/// projection. A QP reported primal infeasible on the first iteration gives
/// [`SolveStatus::InfeasibleStart`] with `µ` unchanged; other QP failures give
/// [`SolveStatus::NumericalFailure`] with the current iterate.
///
/// # Allocation
/// Clarabel allocates inside every solve; this solver's own buffers are sized on the first solve
/// of a given size and reused.
///
/// # Example
/// ```
/// use mpc_core::{Constraints, DenseMatrix, LinearConstraints, Problem, Solver, SolverSettings};
/// use mpc_solvers::ClarabelSqp;
///
/// /// f(µ) = ½‖µ − (2, 2)‖² with µ₀ + µ₁ ≤ 1.
/// struct Corner(Constraints);
/// impl Problem for Corner {
///     type Workspace = ();
///     fn dimension(&self) -> usize { 2 }
///     fn workspace(&self) {}
///     fn constraints(&self) -> &Constraints { &self.0 }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
///         mu.iter().map(|m| 0.5 * (m - 2.0).powi(2)).sum()
///     }
///     fn cost_gradient(&self, w: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
///         for (g, m) in g.iter_mut().zip(mu) { *g = m - 2.0; }
///         self.cost(w, mu)
///     }
/// }
///
/// let a = DenseMatrix::from_rows(&[&[1.0, 1.0]], 2)?;
/// let row = LinearConstraints::new(a, vec![0.0], vec![f64::NEG_INFINITY], vec![1.0])?;
/// let problem = Corner(Constraints::unconstrained(2).with_linear(row)?);
/// let mut mu = [0.0, 0.0];
/// let report = ClarabelSqp::new().solve(&problem, &mut (), &mut mu, &SolverSettings::default())?;
/// assert!(report.status.is_converged() && report.max_violation <= 1e-9);
/// assert!((mu[0] - 0.5).abs() < 1e-7 && (mu[1] - 0.5).abs() < 1e-7);
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub struct ClarabelSqp {
    step: InteriorPointStep,
    driver: SqpDriver<ClarabelSubproblem>,
}

/// The QP step of [`ClarabelSqp`]: the unconstrained minimiser while it is feasible, else
/// Clarabel's QP, with the ℓ1 merit and the polish onto the feasible set.
struct InteriorPointStep {
    settings: ClarabelSqpSettings,
    qp: ClarabelQp,
    /// Clarabel's settings of this solve's QPs (boxed so that the variants of `AnySolver` have
    /// similar sizes).
    qp_settings: Box<DefaultSettings<f64>>,
    /// Boxed so that the variants of `AnySolver` have similar sizes.
    projection: Box<DualActiveSetQp>,
    /// Whether this solve still tries the unconstrained minimiser before Clarabel.
    unconstrained_active: bool,
    /// Clarabel solves of the last solve.
    interior_point_solves: usize,
    /// The state entry each linear row claims to bound ([`mpc_core::StageStructure::state_row`]).
    state_rows: Vec<Option<StateEntry>>,
    /// The ℓ1 merit's penalty `ν`.
    penalty: f64,
    /// The iteration whose iterate was last polished onto the feasible set (`None`: none yet).
    polished_at: Option<usize>,
    warm_start: Vec<f64>,
    row_values: Vec<f64>,
}

impl Default for ClarabelSqp {
    fn default() -> Self {
        Self::new()
    }
}

impl ClarabelSqp {
    /// The solver's stable name, `"clarabel-sqp"`.
    pub const NAME: &'static str = "clarabel-sqp";

    /// A solver with [`ClarabelSqpSettings::default`].
    ///
    /// # Allocation
    /// None; buffers are sized by the first solve.
    pub fn new() -> Self {
        Self {
            step: InteriorPointStep {
                settings: ClarabelSqpSettings::default(),
                qp: ClarabelQp::new(),
                qp_settings: Box::new(subproblem_settings(1e-10, 100)),
                projection: Box::new(DualActiveSetQp::new()),
                unconstrained_active: false,
                interior_point_solves: 0,
                state_rows: Vec::new(),
                penalty: 0.0,
                polished_at: None,
                warm_start: Vec::new(),
                row_values: Vec::new(),
            },
            driver: SqpDriver::new(
                ClarabelSubproblem::new(subproblem_settings(1e-10, 100)),
                ClarabelSubproblem::new(subproblem_settings(1e-10, 100)),
            ),
        }
    }

    /// A solver with the given settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] when `settings` do not validate.
    pub fn with_settings(settings: ClarabelSqpSettings) -> Result<Self, CoreError> {
        let mut solver = Self::new();
        solver.set_settings(settings)?;
        Ok(solver)
    }

    /// The solver-specific settings.
    pub fn settings(&self) -> &ClarabelSqpSettings {
        &self.step.settings
    }

    /// Replaces the solver-specific settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] when `settings` do not validate (the old ones are kept).
    pub fn set_settings(&mut self, settings: ClarabelSqpSettings) -> Result<(), CoreError> {
        settings.validate()?;
        self.step.settings = settings;
        Ok(())
    }

    /// The curvature source of the last solve (`None` before the first solve).
    pub fn curvature_source(&self) -> Option<CurvatureSource> {
        self.driver.curvature_source()
    }

    /// The Lagrange multipliers of every bound, linear row and nonlinear row at `mu` (the point
    /// the last solve returned), as [`crate::PgSqp::multipliers`]. Allocates on first use; not
    /// for a hot path.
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

    /// The multipliers of the nonlinear constraints at the iterate the last solve returned, as
    /// [`crate::PgSqp::nonlinear_multipliers`] (empty when the problem has none).
    pub fn nonlinear_multipliers(&self) -> &[f64] {
        self.driver.nonlinear().nonlinear_multipliers()
    }

    /// The multipliers of the linear rows at the iterate the last solve of a problem with
    /// nonlinear constraints returned, as [`crate::PgSqp::linear_multipliers`].
    pub fn linear_multipliers(&self) -> &[f64] {
        self.driver.nonlinear().linear_multipliers()
    }

    /// Iterations of the last solve whose step came from the elastic QP, as
    /// [`crate::PgSqp::elastic_steps`].
    pub fn elastic_steps(&self) -> usize {
        self.driver.nonlinear().elastic_steps()
    }

    /// How many times a Clarabel solver has been constructed (data updates reuse it while the
    /// problem size and the set of finite, reachable constraint sides stay the same).
    pub fn qp_setups(&self) -> usize {
        self.step.qp.setups()
    }

    /// How many QP subproblems of the last solve Clarabel solved (the others were unconstrained
    /// steps, [`ClarabelSqpSettings::unconstrained_steps`]). Problems with nonlinear
    /// constraints: 0 (their subproblems are counted by the merit SQP).
    pub fn interior_point_solves(&self) -> usize {
        self.step.interior_point_solves
    }
}

impl InteriorPointStep {
    /// Writes the subproblem's unconstrained minimiser `d = −(B + δI)⁻¹ g` into `iterate.step`
    /// and returns `true` when it satisfies every constraint to
    /// `projection_feasibility_tolerance` (relative): it is then the QP's solution, with zero
    /// multipliers. The minimiser is a Riccati solve of the stage model in multiple-shooting
    /// form, else a solve with the condensed `B`'s Cholesky factors (not when they are of the
    /// reduced Hessian). After the first minimiser that violates a constraint (or cannot be
    /// computed) the constraints are active and Clarabel takes every remaining QP of the solve.
    fn unconstrained_step<P: Problem>(
        &mut self,
        iterate: &mut Iterate,
        problem: &P,
        mu: &[f64],
    ) -> bool {
        if !self.unconstrained_active {
            return false;
        }
        let found = if iterate.stages.was_prepared() {
            iterate.stages.unconstrained_step(
                problem,
                &self.settings.curvature,
                &iterate.gradient,
                &mut iterate.step,
            )
        } else if !iterate.curvature.is_reduced() {
            iterate.step.copy_from_slice(&iterate.gradient);
            iterate
                .curvature
                .cholesky()
                .solve_in_place(&mut iterate.step);
            iterate.step.iter_mut().for_each(|d| *d = -*d);
            all_finite(&iterate.step)
        } else {
            false
        };
        let feasible = found
            && step_is_feasible(
                problem.constraints(),
                mu,
                &iterate.step,
                &mut iterate.trial,
                self.settings.projection_feasibility_tolerance,
                &mut iterate.violations,
            );
        self.unconstrained_active = feasible;
        feasible
    }

    /// Clarabel's QP at `mu`: the step into `iterate.step`, its KKT residual, and the penalty
    /// raised to `ρ` times its largest multiplier.
    fn interior_point_step<P: Problem>(
        &mut self,
        iterate: &mut Iterate,
        problem: &P,
        mu: &[f64],
        iteration: usize,
    ) -> Result<f64, SolveStatus> {
        let set = problem.constraints();
        let curvature = match (iterate.stages.model(), problem.stage_structure()) {
            (Some(model), Some(stages)) if iterate.stages.was_prepared() => {
                QpCurvature::Stages(StageCurvature {
                    model,
                    dynamics: if stages.time_varying() {
                        StageDynamics::FromModel
                    } else {
                        StageDynamics::Constant(stages.state_transition(), stages.input_matrix())
                    },
                    state_rows: &self.state_rows,
                    shift: iterate.stages.shift(&self.settings.curvature),
                })
            }
            _ => QpCurvature::Condensed {
                matrix: iterate.curvature.factored_matrix(),
                shift: iterate.curvature.shift(),
            },
        };
        self.interior_point_solves += 1;
        match self
            .qp
            .solve(set, mu, curvature, &iterate.gradient, &self.qp_settings)
        {
            ClarabelOutcome::Solved => {}
            ClarabelOutcome::Infeasible if iteration == 0 && self.polished_at != Some(0) => {
                return Err(SolveStatus::InfeasibleStart);
            }
            ClarabelOutcome::TimeLimit => return Err(SolveStatus::TimeLimit),
            ClarabelOutcome::Infeasible | ClarabelOutcome::Failed => {
                return Err(SolveStatus::NumericalFailure);
            }
        }
        iterate.step.copy_from_slice(self.qp.solution());
        self.qp.snap_to_active_bounds(&mut iterate.step);
        let optimality = self
            .qp
            .kkt_residual_at_origin(&iterate.gradient, &mut iterate.work);
        self.penalty = self
            .penalty
            .max(self.settings.penalty_factor * self.qp.multiplier_norm());
        Ok(optimality)
    }

    /// The projected-gradient residual `‖P(µ − ∇f) − µ‖∞` (the first-order measure of
    /// [`crate::PgSqp`] without a QP), computed by the dual active-set projection; `None` when `µ`
    /// violates the constraints by more than `constraint_tolerance` or the projection fails.
    fn projected_gradient_residual(
        &mut self,
        gradient: &[f64],
        set: &Constraints,
        mu: &[f64],
        settings: &SolverSettings,
    ) -> Option<f64> {
        if set.max_violation(mu) > settings.constraint_tolerance {
            return None;
        }
        self.projection.load_shifted(set, mu);
        self.projection.solve(QpHessian::Identity, gradient).ok()?;
        Some(norm_inf(self.projection.solution()))
    }
}

/// `‖violation(µ)‖₁` over bounds and linear rows; `rows` holds `A µ + c` afterwards.
fn l1_violation(set: &Constraints, mu: &[f64], rows: &mut [f64]) -> f64 {
    let bounds: f64 = mu
        .iter()
        .zip(set.lower().iter().zip(set.upper()))
        .map(|(m, (l, u))| interval_violation(*m, *l, *u))
        .sum();
    let linear = set.linear().map_or(0.0, |linear| {
        linear.apply(mu, rows);
        rows.iter()
            .zip(linear.lower().iter().zip(linear.upper()))
            .map(|(v, (l, u))| interval_violation(*v, *l, *u))
            .sum()
    });
    bounds + linear
}

impl SqpStep for InteriorPointStep {
    type Subproblem = ClarabelSubproblem;

    const STAGE_MODEL_IS_CURVATURE: bool = true;

    fn rules(&self) -> SqpRules {
        SqpRules {
            line_search: self.settings.line_search,
            curvature: self.settings.curvature,
            penalty_factor: self.settings.penalty_factor,
        }
    }

    fn reset(&mut self) {
        self.interior_point_solves = 0;
    }

    fn configure_nonlinear(
        &self,
        (qp, elastic): (&mut ClarabelSubproblem, &mut ClarabelSubproblem),
        settings: &SolverSettings,
    ) -> (f64, usize) {
        let qp_settings = subproblem_settings(
            self.settings.qp_tolerance.min(0.1 * settings.tolerance),
            self.settings.max_qp_iterations,
        );
        qp.set_settings(qp_settings.clone());
        elastic.set_settings(qp_settings);
        (1e-12, self.settings.max_projection_iterations)
    }

    /// Keeps the warm start as it is (to return it after an infeasible first QP).
    fn begin<P: Problem>(&mut self, _iterate: &mut Iterate, run: &mut Run<'_, P>) -> bool {
        let set = run.problem.constraints();
        let (n, rows) = (run.mu.len(), set.linear_rows());
        if self.warm_start.len() != n {
            self.warm_start.clear();
            self.warm_start.resize(n, 0.0);
        }
        if self.row_values.len() != rows {
            self.row_values.clear();
            self.row_values.resize(rows, 0.0);
        }
        self.projection.resize(n, rows);
        self.projection.configure(
            self.settings.projection_feasibility_tolerance,
            self.settings.max_projection_iterations,
        );
        self.projection.load_matrix(set.linear());
        self.warm_start.copy_from_slice(run.mu);
        true
    }

    fn uses_stages<P: Problem>(&self, problem: &P, _source: CurvatureSource) -> bool {
        self.settings
            .qp_form
            .uses_multiple_shooting(problem, self.settings.curvature.choice)
    }

    fn start<P: Problem>(&mut self, iterate: &Iterate, run: &Run<'_, P>) {
        self.unconstrained_active = self.settings.unconstrained_steps;
        self.state_rows.clear();
        if let Some(stages) = run
            .problem
            .stage_structure()
            .filter(|_| iterate.stages.was_prepared())
        {
            self.state_rows.extend(
                (0..run.problem.constraints().linear_rows()).map(|row| stages.state_row(row)),
            );
        }
        *self.qp_settings = subproblem_settings(
            self.settings.qp_tolerance.min(0.1 * run.tolerance),
            self.settings.max_qp_iterations,
        );
        self.penalty = 0.0;
        self.polished_at = None;
    }

    /// A feasible iterate whose projected gradient already meets the tolerance needs no
    /// interior-point solve to certify it (the final check costs one QP per solve otherwise,
    /// often a third of the solve time).
    fn converged_without_qp<P: Problem>(
        &mut self,
        iterate: &Iterate,
        run: &Run<'_, P>,
    ) -> Option<f64> {
        let set = run.problem.constraints();
        self.projected_gradient_residual(&iterate.gradient, set, run.mu, run.settings)
            .filter(|residual| *residual <= run.tolerance)
    }

    /// The unconstrained minimiser while it is feasible (the QP's solution, with zero
    /// multipliers: the penalty stays), else Clarabel's QP.
    fn direction<P: Problem>(
        &mut self,
        iterate: &mut Iterate,
        run: &mut Run<'_, P>,
    ) -> Result<f64, SolveStatus> {
        let (problem, mu) = (run.problem, &*run.mu);
        if !iterate.stages.was_prepared()
            && !iterate.curvature.factor(
                &self.settings.curvature,
                problem.constraints(),
                mu,
                &iterate.gradient,
            )
        {
            return Err(SolveStatus::NumericalFailure);
        }
        if let Some(limit) = run.settings.time_limit {
            self.qp_settings.time_limit = limit.saturating_sub(run.start.elapsed()).as_secs_f64();
        }
        if self.unconstrained_step(iterate, problem, mu) {
            return Ok(norm_inf(&iterate.gradient));
        }
        self.interior_point_step(iterate, problem, mu, run.report.iterations)
    }

    /// The Euclidean projection of `µ` onto the feasible set, once per iteration.
    fn polish<P: Problem>(&mut self, iterate: &mut Iterate, run: &mut Run<'_, P>) -> bool {
        if self.polished_at == Some(run.report.iterations) {
            return false;
        }
        self.polished_at = Some(run.report.iterations);
        iterate.trial.copy_from_slice(run.mu);
        if self
            .projection
            .project(run.problem.constraints(), &mut iterate.trial)
            .is_err()
        {
            return false;
        }
        let cost = evaluate(
            &mut iterate.stages,
            &mut iterate.curvature,
            run.problem,
            run.workspace,
            &iterate.trial,
            &mut iterate.work,
        );
        run.report.gradient_evaluations += 1;
        if !(cost.is_finite() && all_finite(&iterate.work)) {
            return false;
        }
        run.mu.copy_from_slice(&iterate.trial);
        iterate.gradient.copy_from_slice(&iterate.work);
        run.report.cost = cost;
        true
    }

    /// `φ(µ) = f(µ) + ν · ‖violation(µ)‖₁`, with the directional derivative
    /// `∇fᵀd − ν‖violation(µ)‖₁`.
    fn merit(&mut self, set: &Constraints, mu: &[f64], cost: f64, slope: f64) -> (f64, f64) {
        let violation = l1_violation(set, mu, &mut self.row_values);
        (
            cost + self.penalty * violation,
            slope - self.penalty * violation,
        )
    }

    /// From an iterate within the bounds (a bound violation never lowers the merit).
    fn clamps(&self, set: &Constraints, mu: &[f64]) -> bool {
        set.bound_violation(mu) == 0.0
    }

    fn trial_merit(&mut self, set: &Constraints, trial: &[f64], cost: f64) -> f64 {
        cost + self.penalty * l1_violation(set, trial, &mut self.row_values)
    }

    /// An infeasible first QP returns the warm start; a usable iterate that violates the
    /// constraints is projected onto them.
    fn finish<P: Problem>(&mut self, iterate: &mut Iterate, run: &mut Run<'_, P>) {
        let set = run.problem.constraints();
        let report = &mut run.report;
        report.status = match report.status {
            SolveStatus::InfeasibleStart => {
                run.mu.copy_from_slice(&self.warm_start);
                report.worst_constraint = worst_row::<P::Workspace>(set, None, run.mu, &[]);
                SolveStatus::InfeasibleStart
            }
            status
                if status.is_regular_stop()
                    && set.max_violation(run.mu) > run.settings.constraint_tolerance =>
            {
                iterate.trial.copy_from_slice(run.mu);
                let projected_cost = if self.projection.project(set, &mut iterate.trial).is_ok() {
                    report.cost_evaluations += 1;
                    run.problem.cost(run.workspace, &iterate.trial)
                } else {
                    f64::NAN
                };
                if projected_cost.is_finite() {
                    run.mu.copy_from_slice(&iterate.trial);
                    report.cost = projected_cost;
                    status
                } else {
                    SolveStatus::NumericalFailure
                }
            }
            status => status,
        };
    }
}

impl Solver for ClarabelSqp {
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
        ClarabelSqp::new()
            .solve(problem, &mut (), mu, settings)
            .unwrap()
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
            let mut solver = ClarabelSqp::new();
            let mut mu = [0.5, 0.5];
            let report = solver
                .solve(&problem, &mut (), &mut mu, &SolverSettings::default())
                .unwrap();
            assert_eq!(
                report.status,
                SolveStatus::Converged,
                "{offer:?}: {report:?}"
            );
            assert_close(&mu, &[1.0, 0.0], 1e-9);
            assert!(report.max_violation <= 1e-9);
            assert_eq!(solver.curvature_source(), Some(source));
        }
    }

    #[test]
    fn a_fixed_variable_beside_huge_finite_bounds_is_solved() {
        // Issue #30 item 6: x0 ∈ [1, 1] (or [1, 1 + 1e-12]) and x1 ∈ [−1e300, 1e300] gave a
        // numerical failure at (1, 1); bounds of 1e20 or ∞ worked.
        for (upper, huge) in [
            (1.0, 1e300),
            (1.0 + 1e-12, 1e300),
            (1.0, 1e200),
            (1.0, 1e25),
        ] {
            let set = Constraints::with_bounds(vec![1.0, -huge], vec![upper, huge]).unwrap();
            let problem = Quadratic::new(set, &[5.0, 0.0]);
            let mut mu = [1.0, 1.0];
            let report = solve(&problem, &mut mu, &SolverSettings::default());
            assert_eq!(
                report.status,
                SolveStatus::Converged,
                "[1, {upper}], ±{huge}: {report:?}"
            );
            assert_close(&mu, &[upper, 0.0], 1e-9);
        }
    }

    #[test]
    fn equality_constraint_from_an_infeasible_warm_start() {
        let problem = Quadratic::new(simplex_equality(), &[2.0, 2.0]);
        let mut mu = [5.0, -1.0];
        let report = solve(&problem, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::Converged, "{report:?}");
        assert_close(&mu, &[0.5, 0.5], 1e-8);
        assert!(report.max_violation <= 1e-9);
    }

    #[test]
    fn redundant_constraints() {
        let problem = Quadratic::new(redundant_rows(), &[0.0, 0.0]).offering(Offer::ExactHessian);
        let mut mu = [0.0, 0.0];
        let report = solve(&problem, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::Converged, "{report:?}");
        assert_close(&mu, &[1.5, 1.5], 1e-8);
        assert!(report.max_violation <= 1e-9);
    }

    #[test]
    fn empty_set_is_an_infeasible_start() {
        let problem = Quadratic::new(empty_set(), &[0.0, 0.0]);
        let mut mu = [0.25, 0.5];
        let report = solve(&problem, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::InfeasibleStart);
        assert_eq!(mu, [0.25, 0.5]);
    }

    #[test]
    fn non_finite_cost_or_gradient_is_a_numerical_failure_with_finite_mu() {
        let everywhere = Poisoned {
            constraints: cube(1, -10.0, 10.0),
            everywhere: true,
        };
        let mut mu = [3.0];
        let report = solve(&everywhere, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::NumericalFailure);
        assert_eq!(mu, [3.0]);

        let beyond_half = Poisoned {
            constraints: cube(1, -10.0, 10.0),
            everywhere: false,
        };
        let mut mu = [0.0];
        let report = solve(&beyond_half, &mut mu, &SolverSettings::default());
        assert_eq!(report.status, SolveStatus::NumericalFailure);
        assert!(mu[0].is_finite() && mu[0] <= 0.5, "{mu:?}");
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
        assert!(report.max_violation <= 1e-9);

        let mut mu = [-1.2, 1.0];
        let report = solve(
            &problem,
            &mut mu,
            &SolverSettings::default().with_max_iterations(2),
        );
        assert_eq!(report.status, SolveStatus::IterationLimit);
        assert_eq!(report.iterations, 2);
        assert!(report.max_violation <= 1e-9);
    }

    #[test]
    fn rosenbrock_with_each_curvature_source_reusing_the_qp() {
        for offer in [Offer::Gradient, Offer::ExactHessian, Offer::GaussNewton] {
            for (hi, expected) in [(INF, [1.0, 1.0]), (0.5, [0.5, 0.25])] {
                let problem = Rosenbrock::bounded(2, hi).unwrap().offering(offer);
                let every_qp = ClarabelSqpSettings::default().with_unconstrained_steps(false);
                let mut solver = ClarabelSqp::with_settings(every_qp).unwrap();
                let settings = SolverSettings::default().with_tolerance(1e-10);
                for _ in 0..2 {
                    let mut mu = [-1.2, 1.0];
                    let report = solver.solve(&problem, &mut (), &mut mu, &settings).unwrap();
                    assert_eq!(
                        report.status,
                        SolveStatus::Converged,
                        "{offer:?} {hi}: {report:?}"
                    );
                    assert_close(&mu, &expected, 1e-6);
                    assert!(solver.interior_point_solves() > 0);
                }
                assert_eq!(solver.qp_setups(), 1);
                // With unconstrained steps, Clarabel runs only once a minimiser leaves the set.
                let mut solver = ClarabelSqp::new();
                let mut mu = [-1.2, 1.0];
                let report = solver.solve(&problem, &mut (), &mut mu, &settings).unwrap();
                assert!(report.status.is_converged(), "{offer:?} {hi}: {report:?}");
                assert_close(&mu, &expected, 1e-6);
                assert_eq!(
                    solver.interior_point_solves() == 0,
                    hi == INF,
                    "{offer:?} {hi}"
                );
            }
        }
    }

    #[test]
    fn set_up_mistakes_are_errors() {
        let problem = Quadratic::new(cube(2, 0.0, 1.0), &[0.0, 0.0]);
        let mut solver = ClarabelSqp::new();
        assert!(matches!(
            solver.solve(&problem, &mut (), &mut [0.0], &SolverSettings::default()),
            Err(CoreError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            solver.solve(
                &problem,
                &mut (),
                &mut [f64::NAN, 0.0],
                &SolverSettings::default()
            ),
            Err(CoreError::NonFinite { .. })
        ));
        let bad = ClarabelSqpSettings::default().with_qp_tolerance(-1.0);
        assert!(ClarabelSqp::with_settings(bad).is_err());
        assert!(solver.set_settings(bad).is_err());
        assert_eq!(solver.settings(), &ClarabelSqpSettings::default());
        assert_eq!(solver.name(), "clarabel-sqp");
    }
}
