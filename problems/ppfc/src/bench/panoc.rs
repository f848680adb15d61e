//! OpEn's PANOC as an [`mpc_core::Solver`]: the peer solver of the benchmark.

use std::cell::{Cell, RefCell};
use std::time::Instant;

use mpc_core::{
    check_solve_arguments, CoreError, LinearConstraints, Problem, SolveReport, SolveStatus, Solver,
    SolverSettings,
};
use optimization_engine::alm::{AlmCache, AlmOptimizer, AlmProblem, NO_MAPPING};
use optimization_engine::constraints::{BallInf, Rectangle};
use optimization_engine::core::ExitStatus;
use optimization_engine::panoc::PANOCCache;
use optimization_engine::{FunctionCallResult, SolverError};

use crate::bench::PanocSettings;

/// Radius of the compact set Y the augmented Lagrangian projects its multipliers onto.
const MULTIPLIER_BOUND: f64 = 1e12;

/// OpEn's PANOC (`optimization_engine`) inside OpEn's augmented Lagrangian method
/// ([`AlmOptimizer`] on an [`AlmProblem`]), for any [`Problem`]:
///
/// - the bounds `lo ≤ µ ≤ hi` are PANOC's box set U (a [`Rectangle`], projected exactly);
/// - the linear constraints `l ≤ Aµ + c ≤ u` are the ALM mapping F₁(µ) = Aµ + c into the box
///   C = [l, u], with multipliers y (reset to 0 at every solve, like the SQP solvers' duals);
/// - the inner cost is ψ(µ) = f(µ) + (c/2)·dist²(F₁(µ) + y/c, C), with gradient
///   ∇f(µ) + c Aᵀ(t − Π_C(t)), t = F₁(µ) + y/c, evaluated without allocation (Aµ + c is reused
///   between ψ and ∇ψ at the same µ, and Aᵀ is skipped when every row is inside its interval).
///
/// Run through [`mpc_core::ModeLoop`] it solves exactly the frozen-mode problems the SQP solvers
/// solve. The report's cost, violation and optimality are those of the returned µ
/// (`optimality` is PANOC's last fixed-point residual); `iterations` counts PANOC iterations
/// over every ALM step. A failed evaluation (non-finite cost) ends the solve with
/// [`SolveStatus::NumericalFailure`] and the warm start handed back.
///
/// # Allocation
/// OpEn's caches are sized on the first solve of a given size; OpEn itself allocates a little per
/// ALM step (its tolerance update), the evaluations of ψ and ∇ψ do not allocate.
#[derive(Debug, Default)]
pub struct PanocSolver {
    settings: PanocSettings,
    cache: Option<SizedCache>,
    start: Vec<f64>,
    zeros: Vec<f64>,
    scratch: RefCell<PenaltyScratch>,
}

#[derive(Debug)]
struct SizedCache {
    dimension: usize,
    rows: usize,
    tolerance: f64,
    lbfgs_memory: usize,
    alm: AlmCache,
}

/// Buffers of the penalty term: `Aµ + c` for the cached µ, the residual `t − Π(t)` and `Aᵀ`
/// of it.
#[derive(Debug, Default)]
struct PenaltyScratch {
    cached: bool,
    cached_mu: Vec<f64>,
    mapped: Vec<f64>,
    residual: Vec<f64>,
    pullback: Vec<f64>,
}

impl PanocSolver {
    /// The stable name, `"panoc"`.
    pub const NAME: &'static str = "panoc";

    /// A solver with the default [`PanocSettings`].
    pub fn new() -> Self {
        Self::default()
    }

    /// A solver with `settings`.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] for an invalid field.
    pub fn with_settings(settings: PanocSettings) -> Result<Self, CoreError> {
        settings.validate()?;
        Ok(Self {
            settings,
            ..Self::default()
        })
    }

    /// A solver with [`PanocSettings::for_horizon`] (valid by construction).
    pub fn for_horizon(horizon: usize) -> Self {
        Self {
            settings: PanocSettings::for_horizon(horizon),
            ..Self::default()
        }
    }

    /// The settings.
    pub fn settings(&self) -> &PanocSettings {
        &self.settings
    }
}

/// The ALM cache of `slot`, rebuilt when the size or the cache-level settings changed.
fn sized_cache<'c>(
    slot: &'c mut Option<SizedCache>,
    dimension: usize,
    rows: usize,
    settings: &PanocSettings,
) -> &'c mut AlmCache {
    let fits = slot.as_ref().is_some_and(|c| {
        (c.dimension, c.rows, c.tolerance, c.lbfgs_memory)
            == (dimension, rows, settings.tolerance, settings.lbfgs_memory)
    });
    if !fits {
        *slot = None;
    }
    let sized = slot.get_or_insert_with(|| SizedCache {
        dimension,
        rows,
        tolerance: settings.tolerance,
        lbfgs_memory: settings.lbfgs_memory,
        alm: AlmCache::new(
            PANOCCache::new(dimension, settings.tolerance, settings.lbfgs_memory),
            rows,
            0,
        ),
    });
    &mut sized.alm
}

/// `t − Π_[l,u](t)` with `t = Aµ + c + y/c_pen` into `scratch.residual`; returns ‖t − Π(t)‖².
///
/// `Aµ + c` is cached for the last µ: PANOC evaluates ψ and ∇ψ at the same point back to back.
fn penalty_residual(
    linear: &LinearConstraints,
    mu: &[f64],
    multipliers: &[f64],
    penalty: f64,
    scratch: &mut PenaltyScratch,
) -> f64 {
    if !(scratch.cached && scratch.cached_mu == mu) {
        linear.apply(mu, &mut scratch.mapped);
        scratch.cached_mu.copy_from_slice(mu);
        scratch.cached = true;
    }
    let mut squared = 0.0;
    for (row, (r, (m, y))) in scratch
        .residual
        .iter_mut()
        .zip(scratch.mapped.iter().zip(multipliers))
        .enumerate()
    {
        let t = m + y / penalty;
        *r = t - t.clamp(linear.lower()[row], linear.upper()[row]);
        squared += *r * *r;
    }
    squared
}

fn map_status(status: ExitStatus) -> SolveStatus {
    match status {
        ExitStatus::Converged => SolveStatus::Converged,
        ExitStatus::NotConvergedIterations => SolveStatus::IterationLimit,
        ExitStatus::NotConvergedOutOfTime => SolveStatus::TimeLimit,
    }
}

impl Solver for PanocSolver {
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
        let started = Instant::now();
        check_solve_arguments(problem, mu, settings)?;
        self.settings.validate()?;
        let constraints = problem.constraints();
        let linear = constraints.linear();
        let (dimension, rows) = (problem.dimension(), constraints.linear_rows());
        self.zeros.clear();
        self.zeros.resize(rows, 0.0);
        let buffers = self.scratch.get_mut();
        buffers.cached = false;
        buffers.cached_mu.resize(dimension, 0.0);
        buffers.mapped.resize(rows, 0.0);
        buffers.residual.resize(rows, 0.0);
        buffers.pullback.resize(dimension, 0.0);
        self.start.clear();
        self.start.extend_from_slice(mu);
        constraints.project_onto_bounds(mu);

        let workspace = RefCell::new(workspace);
        let scratch = &self.scratch;
        let (cost_evaluations, gradient_evaluations) = (Cell::new(0usize), Cell::new(0usize));
        let psi = |u: &[f64], xi: &[f64], value: &mut f64| -> FunctionCallResult {
            cost_evaluations.set(cost_evaluations.get() + 1);
            let mut cost = problem.cost(&mut workspace.borrow_mut(), u);
            if let (Some(linear), Some((&penalty, y))) = (linear, xi.split_first()) {
                if penalty > 0.0 {
                    let scratch = &mut *scratch.borrow_mut();
                    cost += 0.5 * penalty * penalty_residual(linear, u, y, penalty, scratch);
                }
            }
            if !cost.is_finite() {
                return Err(SolverError::NotFiniteComputation("the problem's cost"));
            }
            *value = cost;
            Ok(())
        };
        let d_psi = |u: &[f64], xi: &[f64], gradient: &mut [f64]| -> FunctionCallResult {
            gradient_evaluations.set(gradient_evaluations.get() + 1);
            let cost = problem.cost_gradient(&mut workspace.borrow_mut(), u, gradient);
            if let (Some(linear), Some((&penalty, y))) = (linear, xi.split_first()) {
                let scratch = &mut *scratch.borrow_mut();
                // Aᵀ(t − Π(t)) vanishes where every row is inside its interval.
                if penalty_residual(linear, u, y, penalty, scratch) > 0.0 {
                    linear.apply_transpose(&scratch.residual, &mut scratch.pullback);
                    for (g, p) in gradient.iter_mut().zip(&scratch.pullback) {
                        *g += penalty * p;
                    }
                }
            }
            if !cost.is_finite() || gradient.iter().any(|g| !g.is_finite()) {
                return Err(SolverError::NotFiniteComputation("the problem's gradient"));
            }
            Ok(())
        };
        let f1 = linear.map(|linear| {
            move |u: &[f64], out: &mut [f64]| -> FunctionCallResult {
                linear.apply(u, out);
                Ok(())
            }
        });
        let set_c = linear.map(|l| Rectangle::new(Some(l.lower()), Some(l.upper())));
        let set_y = linear.map(|_| BallInf::new(None, MULTIPLIER_BOUND));
        let bounds = Rectangle::new(Some(constraints.lower()), Some(constraints.upper()));
        let alm_problem =
            AlmProblem::new(bounds, set_c, set_y, psi, d_psi, f1, NO_MAPPING, rows, 0);

        let s = self.settings;
        let cache = sized_cache(&mut self.cache, dimension, rows, &s);
        let mut optimizer = AlmOptimizer::new(cache, alm_problem)
            .with_max_outer_iterations(s.max_outer_iterations)
            .with_max_inner_iterations(s.max_inner_iterations)
            .with_epsilon_tolerance(s.tolerance)
            .with_initial_inner_tolerance(s.tolerance)
            .with_delta_tolerance(s.constraint_tolerance)
            .with_penalty_update_factor(s.penalty_update_factor)
            .with_initial_penalty(s.initial_penalty)
            .with_initial_lagrange_multipliers(&self.zeros);
        if let Some(limit) = settings.time_limit {
            optimizer = optimizer.with_max_duration(limit.saturating_sub(started.elapsed()));
        }
        let outcome = optimizer.solve(mu);
        let workspace = workspace.into_inner();
        let mut report = match outcome {
            Ok(status) => {
                let mut report = SolveReport::new(map_status(status.exit_status()));
                report.iterations = status.num_inner_iterations();
                report.optimality = status.last_problem_norm_fpr();
                report
            }
            Err(_) => {
                mu.copy_from_slice(&self.start);
                SolveReport::new(SolveStatus::NumericalFailure)
            }
        };
        if mu.iter().any(|m| !m.is_finite()) {
            mu.copy_from_slice(&self.start);
            report.status = SolveStatus::NumericalFailure;
        }
        report.cost = problem.cost(workspace, mu);
        report.max_violation = constraints.max_violation(mu);
        report.cost_evaluations = cost_evaluations.get() + 1;
        report.gradient_evaluations = gradient_evaluations.get();
        report.elapsed = started.elapsed();
        Ok(report)
    }
}
