//! OpEn's PANOC as an [`mpc_core::Solver`]: the peer solver of the benchmark.

use std::cell::{Cell, RefCell};
use std::time::Instant;

use mpc_core::{
    check_solve_arguments, CoreError, DenseMatrix, LinearConstraints, NonlinearConstraints,
    Problem, SolveReport, SolveStatus, Solver, SolverSettings,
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
/// - the linear constraints `l ≤ Aµ + c ≤ u` and the nonlinear ones `l_g ≤ g(µ) ≤ u_g`
///   ([`NonlinearConstraints`]) are the ALM mapping F₁(µ) = [Aµ + c; g(µ)] into the box
///   C = [l; l_g] … [u; u_g], with multipliers y (reset to 0 at every solve, like the SQP
///   solvers' duals);
/// - the inner cost is ψ(µ) = f(µ) + (c/2)·dist²(F₁(µ) + y/c, C), with gradient
///   ∇f(µ) + c ∂F₁ᵀ(t − Π_C(t)), t = F₁(µ) + y/c, evaluated without allocation (F₁(µ) is reused
///   between ψ and ∇ψ at the same µ, and ∂F₁ᵀ — Aᵀ and the Jacobian of g — is skipped when every
///   row is inside its interval).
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
    sides: Sides,
}

/// The sides of the box C the constraint mapping F₁ lies in: the linear rows', then the
/// nonlinear rows'.
#[derive(Debug, Default)]
struct Sides {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

#[derive(Debug)]
struct SizedCache {
    dimension: usize,
    rows: usize,
    tolerance: f64,
    lbfgs_memory: usize,
    alm: AlmCache,
}

/// Buffers of the penalty term: F₁(µ) = [Aµ + c; g(µ)] for the cached µ, the residual
/// `t − Π(t)`, ∂F₁ᵀ of it, the sides of C and the Jacobian of g.
#[derive(Debug)]
struct PenaltyScratch {
    cached: bool,
    cached_mu: Vec<f64>,
    mapped: Vec<f64>,
    residual: Vec<f64>,
    pullback: Vec<f64>,
    jacobian: DenseMatrix,
}

impl Default for PenaltyScratch {
    fn default() -> Self {
        Self {
            cached: false,
            cached_mu: Vec::new(),
            mapped: Vec::new(),
            residual: Vec::new(),
            pullback: Vec::new(),
            jacobian: DenseMatrix::zeros(0, 0),
        }
    }
}

impl PenaltyScratch {
    /// Sizes the buffers for `dimension` variables, `linear` rows and `nonlinear` rows and writes
    /// the sides of C into `sides`; allocates only when a size grows.
    fn prepare<W>(
        &mut self,
        dimension: usize,
        linear: Option<&LinearConstraints>,
        nonlinear: Option<&dyn NonlinearConstraints<Workspace = W>>,
        sides: &mut Sides,
    ) {
        let rows = linear.map_or(0, LinearConstraints::rows)
            + nonlinear.map_or(0, |g| g.constraint_count());
        self.cached = false;
        self.cached_mu.resize(dimension, 0.0);
        self.mapped.resize(rows, 0.0);
        self.residual.resize(rows, 0.0);
        self.pullback.resize(dimension, 0.0);
        sides.lower.clear();
        sides.upper.clear();
        if let Some(linear) = linear {
            sides.lower.extend_from_slice(linear.lower());
            sides.upper.extend_from_slice(linear.upper());
        }
        if let Some(g) = nonlinear {
            sides.lower.extend_from_slice(g.lower());
            sides.upper.extend_from_slice(g.upper());
            let p = g.constraint_count();
            if (self.jacobian.rows(), self.jacobian.cols()) != (p, dimension) {
                self.jacobian = DenseMatrix::zeros(p, dimension);
            }
        }
    }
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

/// F₁(µ) = [Aµ + c; g(µ)] into `scratch.mapped`, cached for the last µ: PANOC evaluates ψ and
/// ∇ψ at the same point back to back. With `jacobian`, the Jacobian of g is evaluated too (and
/// the cache refreshed).
fn map_constraints<W>(
    linear: Option<&LinearConstraints>,
    nonlinear: Option<&dyn NonlinearConstraints<Workspace = W>>,
    workspace: &mut W,
    mu: &[f64],
    jacobian: bool,
    scratch: &mut PenaltyScratch,
) {
    if scratch.cached && !jacobian && scratch.cached_mu == mu {
        return;
    }
    let split = linear.map_or(0, LinearConstraints::rows);
    let (linear_part, nonlinear_part) = scratch.mapped.split_at_mut(split);
    if let Some(linear) = linear {
        linear.apply(mu, linear_part);
    }
    if let Some(g) = nonlinear {
        if jacobian {
            g.values_jacobian(workspace, mu, nonlinear_part, &mut scratch.jacobian);
        } else {
            g.values(workspace, mu, nonlinear_part);
        }
    }
    scratch.cached_mu.copy_from_slice(mu);
    scratch.cached = true;
}

/// `t − Π_C(t)` with `t = F₁(µ) + y/c_pen` into `scratch.residual` (F₁ as
/// [`map_constraints`] left it); returns ‖t − Π(t)‖².
fn penalty_residual(
    sides: &Sides,
    multipliers: &[f64],
    penalty: f64,
    scratch: &mut PenaltyScratch,
) -> f64 {
    let mut squared = 0.0;
    for (row, (r, (m, y))) in scratch
        .residual
        .iter_mut()
        .zip(scratch.mapped.iter().zip(multipliers))
        .enumerate()
    {
        let t = m + y / penalty;
        *r = t - t.clamp(sides.lower[row], sides.upper[row]);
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
        let nonlinear = problem.nonlinear_constraints();
        let dimension = problem.dimension();
        let split = constraints.linear_rows();
        let rows = split + nonlinear.map_or(0, |g| g.constraint_count());
        self.zeros.clear();
        self.zeros.resize(rows, 0.0);
        self.scratch
            .get_mut()
            .prepare(dimension, linear, nonlinear, &mut self.sides);
        let sides = &self.sides;
        self.start.clear();
        self.start.extend_from_slice(mu);
        constraints.project_onto_bounds(mu);

        let workspace = RefCell::new(workspace);
        let scratch = &self.scratch;
        let (cost_evaluations, gradient_evaluations) = (Cell::new(0usize), Cell::new(0usize));
        let psi = |u: &[f64], xi: &[f64], value: &mut f64| -> FunctionCallResult {
            cost_evaluations.set(cost_evaluations.get() + 1);
            let workspace = &mut **workspace.borrow_mut();
            let mut cost = problem.cost(workspace, u);
            if let (true, Some((&penalty, y))) = (rows > 0, xi.split_first()) {
                if penalty > 0.0 {
                    let scratch = &mut *scratch.borrow_mut();
                    map_constraints(linear, nonlinear, workspace, u, false, scratch);
                    cost += 0.5 * penalty * penalty_residual(sides, y, penalty, scratch);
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
            let workspace = &mut **workspace.borrow_mut();
            let cost = problem.cost_gradient(workspace, u, gradient);
            if let (true, Some((&penalty, y))) = (rows > 0, xi.split_first()) {
                let scratch = &mut *scratch.borrow_mut();
                map_constraints(linear, nonlinear, workspace, u, false, scratch);
                // ∂F₁ᵀ(t − Π(t)) vanishes where every row is inside its interval.
                if penalty_residual(sides, y, penalty, scratch) > 0.0 {
                    if let Some(linear) = linear {
                        linear.apply_transpose(&scratch.residual[..split], &mut scratch.pullback);
                        for (g, p) in gradient.iter_mut().zip(&scratch.pullback) {
                            *g += penalty * p;
                        }
                    }
                    if nonlinear.is_some() && scratch.residual[split..].iter().any(|r| *r != 0.0) {
                        map_constraints(linear, nonlinear, workspace, u, true, scratch);
                        let residual = &scratch.residual[split..];
                        for (i, g) in gradient.iter_mut().enumerate() {
                            let column = scratch.jacobian.column(i);
                            let pulled: f64 = column.iter().zip(residual).map(|(j, r)| j * r).sum();
                            *g += penalty * pulled;
                        }
                    }
                }
            }
            if !cost.is_finite() || gradient.iter().any(|g| !g.is_finite()) {
                return Err(SolverError::NotFiniteComputation("the problem's gradient"));
            }
            Ok(())
        };
        let f1 = (rows > 0).then_some(|u: &[f64], out: &mut [f64]| -> FunctionCallResult {
            let (linear_part, nonlinear_part) = out.split_at_mut(split);
            if let Some(linear) = linear {
                linear.apply(u, linear_part);
            }
            if let Some(g) = nonlinear {
                g.values(&mut workspace.borrow_mut(), u, nonlinear_part);
            }
            Ok(())
        });
        let set_c = (rows > 0).then(|| Rectangle::new(Some(&sides.lower), Some(&sides.upper)));
        let set_y = (rows > 0).then(|| BallInf::new(None, MULTIPLIER_BOUND));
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
                report.constraint_tolerance = settings.constraint_tolerance;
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
        if let Some(g) = nonlinear {
            let values = &mut self.scratch.get_mut().mapped[split..];
            g.values(workspace, mu, values);
            report.max_violation = report.max_violation.max(g.max_violation(values));
        }
        report.cost_evaluations = cost_evaluations.get() + 1;
        report.gradient_evaluations = gradient_evaluations.get();
        report.elapsed = started.elapsed();
        Ok(report)
    }
}

#[cfg(test)]
mod tests {
    use mpc_core::{
        Constraints, DenseMatrix, LinearConstraints, NonlinearConstraints, Problem, Solver,
        SolverSettings,
    };

    use super::PanocSolver;

    /// min ½‖µ − (2, 1)‖² on the unit disk µ₀² + µ₁² ≤ 1 (a nonlinear row), optionally also
    /// with the linear row µ₀ − µ₁ ≥ 0.5 and the bound µ₁ ≥ −0.5.
    struct Disk {
        constraints: Constraints,
        sides: ([f64; 1], [f64; 1]),
    }

    impl Problem for Disk {
        type Workspace = ();
        fn dimension(&self) -> usize {
            2
        }
        fn workspace(&self) {}
        fn constraints(&self) -> &Constraints {
            &self.constraints
        }
        fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
            0.5 * ((mu[0] - 2.0).powi(2) + (mu[1] - 1.0).powi(2))
        }
        fn cost_gradient(&self, w: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
            gradient.copy_from_slice(&[mu[0] - 2.0, mu[1] - 1.0]);
            self.cost(w, mu)
        }
        fn nonlinear_constraints(&self) -> Option<&dyn NonlinearConstraints<Workspace = ()>> {
            Some(self)
        }
    }

    impl NonlinearConstraints for Disk {
        type Workspace = ();
        fn constraint_count(&self) -> usize {
            1
        }
        fn lower(&self) -> &[f64] {
            &self.sides.0
        }
        fn upper(&self) -> &[f64] {
            &self.sides.1
        }
        fn values(&self, _: &mut (), mu: &[f64], values: &mut [f64]) {
            values[0] = mu[0] * mu[0] + mu[1] * mu[1];
        }
        fn values_jacobian(
            &self,
            w: &mut (),
            mu: &[f64],
            values: &mut [f64],
            jacobian: &mut DenseMatrix,
        ) {
            self.values(w, mu, values);
            jacobian.set(0, 0, 2.0 * mu[0]);
            jacobian.set(0, 1, 2.0 * mu[1]);
        }
    }

    fn solve(problem: &Disk) -> [f64; 2] {
        let mut mu = [0.0, 0.0];
        let settings = SolverSettings::default().with_tolerance(1e-8);
        let report = PanocSolver::new()
            .solve(problem, &mut (), &mut mu, &settings)
            .unwrap();
        assert!(report.status.is_converged(), "{report:?}");
        assert!(report.max_violation <= 1e-5, "{report:?}");
        mu
    }

    #[test]
    fn panoc_solves_a_nonlinear_row_through_the_augmented_lagrangian() {
        let disk = Disk {
            constraints: Constraints::unconstrained(2),
            sides: ([f64::NEG_INFINITY], [1.0]),
        };
        // The projection of (2, 1) onto the disk: (2, 1)/√5.
        let mu = solve(&disk);
        let root5 = 5.0_f64.sqrt();
        assert!((mu[0] - 2.0 / root5).abs() < 1e-4 && (mu[1] - 1.0 / root5).abs() < 1e-4);
    }

    #[test]
    fn panoc_combines_linear_and_nonlinear_rows() {
        // With µ₀ − µ₁ ≥ 1.2 as well: the optimum is where the line meets the circle,
        // µ = ((1.2 + √(2 − 1.44))/2, (−1.2 + √(2 − 1.44))/2).
        let line = LinearConstraints::new(
            DenseMatrix::from_rows(&[&[1.0, -1.0]], 2).unwrap(),
            vec![0.0],
            vec![1.2],
            vec![f64::INFINITY],
        )
        .unwrap();
        let disk = Disk {
            constraints: Constraints::unconstrained(2).with_linear(line).unwrap(),
            sides: ([f64::NEG_INFINITY], [1.0]),
        };
        let mu = solve(&disk);
        let root = (2.0_f64 - 1.44).sqrt();
        let expected = [(1.2 + root) / 2.0, (-1.2 + root) / 2.0];
        assert!(
            (mu[0] - expected[0]).abs() < 1e-4 && (mu[1] - expected[1]).abs() < 1e-4,
            "{mu:?} against {expected:?}"
        );
    }
}
