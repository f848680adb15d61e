//! Solving a Python-defined problem with any solver by name, and the report as a Python object.

use std::str::FromStr;
use std::time::Duration;

use mpc_core::{DiscreteModes, ModeLoop, ModeLoopSettings, Problem, Solver, SolverSettings};
use mpc_solvers::{AnySolver, MultiplierEstimate, SolverKind, DEFAULT_ACTIVITY_TOLERANCE};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::callback::as_vector;
use crate::callback_problem::{CallbackWorkspace, PyProblem};
use crate::errors::{array_error, core_error, invalid};
use crate::limits::count;
use crate::reentry::SolveGuard;

/// The multipliers at a solution, in the convention `∇f = Σ yᵢ ∇cᵢ` (`yᵢ > 0` where a lower side
/// holds, `< 0` at an upper side, 0 for an inactive constraint), estimated on the constraints
/// active at the returned point.
#[pyclass(name = "Multipliers", module = "ppfc_rs._native", frozen, get_all)]
pub struct PyMultipliers {
    /// One per variable (bounds).
    pub bounds: Py<PyArray1<f64>>,
    /// One per linear row.
    pub linear: Py<PyArray1<f64>>,
    /// One per nonlinear row.
    pub nonlinear: Py<PyArray1<f64>>,
    /// ∞-norm of the KKT residual computed from them.
    pub kkt_residual: f64,
}

/// The report of one solve.
#[pyclass(name = "SolveResult", module = "ppfc_rs._native", frozen, get_all)]
pub struct SolveResult {
    /// How the solve ended: `converged`, `stalled`, `iteration limit`, `time limit`,
    /// `infeasible start`, `locally infeasible`, `numerical failure`, or `callback failed`
    /// (a Python callback raised or returned a wrong shape or a non-finite number: see `error`).
    pub status: String,
    /// Whether `status` is `converged`.
    pub converged: bool,
    /// The solver's name.
    pub solver: String,
    /// The returned point.
    pub x: Py<PyArray1<f64>>,
    /// Cost at `x`.
    pub cost: f64,
    /// First-order optimality residual at `x` (∞-norm).
    pub optimality: f64,
    /// Largest constraint violation at `x`.
    pub max_violation: f64,
    /// The most violated constraint when it exceeds the tolerance, in words (else `None`).
    pub worst_constraint: Option<String>,
    /// Major iterations (summed over the mode loop's solves).
    pub iterations: usize,
    /// Cost-only evaluations.
    pub cost_evaluations: usize,
    /// Gradient evaluations.
    pub gradient_evaluations: usize,
    /// Wall time of the solve (s), Python callbacks included.
    pub solve_time: f64,
    /// Inner solves of the mode loop (Algorithm 2); 1 without modes.
    pub outer_iterations: usize,
    /// The frozen modes of the returned point (`None` without modes).
    pub modes: Option<Vec<usize>>,
    /// Multipliers at `x` (`None` when the solve failed or a callback failed).
    pub multipliers: Option<Py<PyMultipliers>>,
    /// Python calls made by the solve.
    pub callback_calls: usize,
    /// What failed, for `callback failed` (the callback's name and what it did).
    pub error: Option<String>,
    /// The exception a callback raised (`None` otherwise), to re-raise or inspect.
    pub exception: Option<PyObject>,
}

#[pymethods]
impl SolveResult {
    fn __repr__(&self) -> String {
        format!(
            "SolveResult(status={:?}, solver={:?}, cost={:.6e}, optimality={:.3e}, max_violation={:.3e}, iterations={}, solve_time={:.3e} s{})",
            self.status,
            self.solver,
            self.cost,
            self.optimality,
            self.max_violation,
            self.iterations,
            self.solve_time,
            self.error
                .as_ref()
                .map_or(String::new(), |e| format!(", error={e:?}"))
        )
    }
}

/// Solver settings from keyword arguments (`None` keeps the default).
pub fn solver_settings(
    tolerance: Option<f64>,
    constraint_tolerance: Option<f64>,
    max_iterations: Option<i64>,
    time_limit: Option<f64>,
) -> PyResult<SolverSettings> {
    let mut settings = SolverSettings::default();
    if let Some(t) = tolerance {
        settings.tolerance = t;
    }
    if let Some(t) = constraint_tolerance {
        settings.constraint_tolerance = t;
    }
    if let Some(n) = max_iterations {
        settings.max_iterations = count("max_iterations", n)?;
    }
    if let Some(seconds) = time_limit {
        let limit = Duration::try_from_secs_f64(seconds).map_err(|_| {
            invalid(
                "time_limit",
                format!("must be finite and ≥ 0 s, got {seconds}"),
            )
        })?;
        settings.time_limit = Some(limit);
    }
    settings.validate().map_err(core_error)?;
    Ok(settings)
}

/// The solver named `name`.
pub fn solver_named(name: &str) -> PyResult<AnySolver> {
    let kind = SolverKind::from_str(name).map_err(|e| invalid("solver", e))?;
    Ok(AnySolver::new(kind))
}

/// Solves `problem` from `x0` with the solver named `solver` (`pg-sqp`, `clarabel-sqp`, `rti`).
///
/// A problem with discrete modes is solved through the mode loop (the paper's Algorithm 2, at
/// most `max_outer_iterations` inner solves). Errors in the arguments raise; a failed solve, a
/// callback that raises or returns NaN, come back as the result's `status`.
#[pyfunction]
#[pyo3(signature = (
    problem, x0, solver="pg-sqp", *, tolerance=None, constraint_tolerance=None,
    max_iterations=None, time_limit=None, max_outer_iterations=10,
))]
#[allow(clippy::too_many_arguments)]
pub fn solve(
    py: Python<'_>,
    problem: &PyProblem,
    x0: &Bound<'_, PyAny>,
    solver: &str,
    tolerance: Option<f64>,
    constraint_tolerance: Option<f64>,
    max_iterations: Option<i64>,
    time_limit: Option<f64>,
    max_outer_iterations: i64,
) -> PyResult<SolveResult> {
    let settings = solver_settings(tolerance, constraint_tolerance, max_iterations, time_limit)?;
    let loop_settings = ModeLoopSettings::default()
        .with_max_outer_iterations(count("max_outer_iterations", max_outer_iterations)?);
    loop_settings.validate().map_err(core_error)?;
    let mut algorithm = solver_named(solver)?;
    let mut mu = as_vector(x0)
        .map_err(|e| array_error("x0", "a 1-D float array", &e))?
        .as_array()
        .to_vec();
    let _solving = SolveGuard::enter(&problem.busy, "problem")?;
    let mut instance = problem.instance(py);
    let mut workspace = instance.workspace();
    let with_modes = instance.mode_count() > 0;
    let (report, outer_iterations, iterations, cost_evaluations, gradient_evaluations, elapsed) =
        if with_modes {
            let report = ModeLoop::new()
                .run(
                    &mut instance,
                    &mut workspace,
                    &mut algorithm,
                    &mut mu,
                    &settings,
                    &loop_settings,
                )
                .map_err(core_error)?;
            (
                report.solve,
                report.outer_iterations,
                report.total_iterations,
                report.total_cost_evaluations,
                report.total_gradient_evaluations,
                report.elapsed,
            )
        } else {
            let report = algorithm
                .solve(&instance, &mut workspace, &mut mu, &settings)
                .map_err(core_error)?;
            (
                report,
                1,
                report.iterations,
                report.cost_evaluations,
                report.gradient_evaluations,
                report.elapsed,
            )
        };
    let failure = workspace.state.failure.take();
    let multipliers = if failure.is_none() && report.status.is_regular_stop() {
        multipliers_at(py, &instance, &mut workspace, &mu)?
    } else {
        None
    };
    let callback_calls = workspace.state.calls;
    let failure = match failure {
        Some(f) => Some(crate::callback::interrupt_or(py, f)?),
        None => None,
    };
    let (status, error, exception) = match failure {
        Some(failure) => (
            "callback failed".to_owned(),
            Some(failure.to_string()),
            failure.exception.map(|e| e.into_value(py).into_any()),
        ),
        None => (report.status.to_string(), None, None),
    };
    Ok(SolveResult {
        converged: status == "converged",
        status,
        solver: algorithm.name().to_owned(),
        x: PyArray1::from_vec(py, mu).unbind(),
        cost: report.cost,
        optimality: report.optimality,
        max_violation: report.max_violation,
        worst_constraint: report.worst_constraint.map(|row| row.to_string()),
        iterations,
        cost_evaluations,
        gradient_evaluations,
        solve_time: elapsed.as_secs_f64(),
        outer_iterations,
        modes: with_modes.then(|| instance.modes().to_vec()),
        multipliers,
        callback_calls,
        error,
        exception,
    })
}

/// The multiplier estimate at `mu` (`None` when a callback fails during it).
fn multipliers_at(
    py: Python<'_>,
    problem: &crate::callback_problem::CallbackProblem,
    workspace: &mut CallbackWorkspace,
    mu: &[f64],
) -> PyResult<Option<Py<PyMultipliers>>> {
    let mut estimate = MultiplierEstimate::new();
    let Ok(found) = estimate.at(problem, workspace, mu, DEFAULT_ACTIVITY_TOLERANCE) else {
        return Ok(None);
    };
    if workspace.state.failed() {
        return Ok(None);
    }
    let multipliers = PyMultipliers {
        bounds: PyArray1::from_slice(py, &found.bounds).unbind(),
        linear: PyArray1::from_slice(py, &found.linear).unbind(),
        nonlinear: PyArray1::from_slice(py, &found.nonlinear).unbind(),
        kkt_residual: found.kkt_residual,
    };
    Ok(Some(Py::new(py, multipliers)?))
}
