//! The stage-wise OCP layer from Python: dynamics, stage and terminal residuals and path
//! constraints as Python callables per stage, solved under single shooting
//! (`mpc_core::ocp::ShootingProblem`) by any solver.
//!
//! A Jacobian callable left out is replaced by central differences of the function (2 calls per
//! state and input entry, step `ε^(1/3)·max(1, |zᵢ|)`).

use std::sync::atomic::AtomicBool;

use mpc_core::ocp::{OcpDimensions, OcpModel, ShootingProblem, StageJacobians};
use mpc_core::{DenseMatrix, Problem, Solver};
use numpy::PyArray2;
use pyo3::prelude::*;

use crate::callback::{array, as_matrix, as_vector, CallbackState};
use crate::errors::{array_error, core_error, invalid};
use crate::experiment::matrix;
use crate::limits::{check_rows, check_variables, count};
use crate::reentry::SolveGuard;
use crate::solve::{solver_named, solver_settings};

/// A stage function `f(k, x, u)` with its optional Jacobian callable `(k, x, u) -> (∂f/∂x, ∂f/∂u)`.
struct StageFunction {
    name: &'static str,
    rows: usize,
    function: Py<PyAny>,
    jacobians: Option<Py<PyAny>>,
}

/// The OCP model the shooting problem sees.
pub struct PythonOcpModel {
    dimensions: OcpDimensions,
    dynamics: StageFunction,
    residuals: StageFunction,
    terminal: Option<StageFunction>,
    path: Option<StageFunction>,
    input_lower: Vec<f64>,
    input_upper: Vec<f64>,
    state_lower: Vec<f64>,
    state_upper: Vec<f64>,
    path_lower: Vec<f64>,
    path_upper: Vec<f64>,
}

/// The model's scratch: the callback failure state and a difference buffer.
#[derive(Debug, Default)]
pub struct OcpCallbackWorkspace {
    /// The first failure and the number of Python calls.
    pub state: CallbackState,
    plus: Vec<f64>,
    minus: Vec<f64>,
    point: Vec<f64>,
}

/// `f(k, x, u)` (or `f(x)` for the terminal function, `stage = None`) into `out`.
fn evaluate(
    ws: &mut CallbackState,
    f: &StageFunction,
    stage: Option<usize>,
    state: &[f64],
    input: &[f64],
    out: &mut [f64],
) {
    if ws.failed() {
        out.fill(f64::NAN);
        return;
    }
    Python::with_gil(|py| {
        let value = match stage {
            Some(k) => ws.call(
                py,
                f.name,
                &f.function,
                (k, array(py, state), array(py, input)),
            ),
            None => ws.call(py, f.name, &f.function, (array(py, state),)),
        };
        ws.vector(f.name, value, out);
    });
}

/// The Jacobians of `f` at (x, u): from its Jacobian callable, or central differences.
fn jacobians(
    ws: &mut OcpCallbackWorkspace,
    f: &StageFunction,
    stage: Option<usize>,
    state: &[f64],
    input: &[f64],
    state_jacobian: &mut DenseMatrix,
    input_jacobian: Option<&mut DenseMatrix>,
) {
    if let Some(callable) = &f.jacobians {
        let name = format!(
            "{}_jacobian{}",
            f.name,
            if stage.is_some() { "s" } else { "" }
        );
        if ws.state.failed() {
            state_jacobian.as_mut_slice().fill(f64::NAN);
            if let Some(input_jacobian) = input_jacobian {
                input_jacobian.as_mut_slice().fill(f64::NAN);
            }
            return;
        }
        Python::with_gil(|py| {
            let value = match stage {
                Some(k) => {
                    ws.state
                        .call(py, &name, callable, (k, array(py, state), array(py, input)))
                }
                None => ws.state.call(py, &name, callable, (array(py, state),)),
            };
            let (rows, nx) = (state_jacobian.rows(), state_jacobian.cols());
            match (value, input_jacobian) {
                (Some(value), Some(input_jacobian)) => {
                    match value.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>() {
                        Ok((jx, ju)) => {
                            let nu = input_jacobian.cols();
                            ws.state.matrix(
                                &name,
                                Some(jx),
                                rows,
                                nx,
                                state_jacobian.as_mut_slice(),
                            );
                            ws.state.matrix(
                                &name,
                                Some(ju),
                                rows,
                                nu,
                                input_jacobian.as_mut_slice(),
                            );
                        }
                        Err(_) => ws.state.fail(
                            &name,
                            "did not return a pair (∂/∂x, ∂/∂u) of 2-D arrays".into(),
                        ),
                    }
                }
                (value, None) => {
                    ws.state
                        .matrix(&name, value, rows, nx, state_jacobian.as_mut_slice())
                }
                (None, Some(input_jacobian)) => {
                    state_jacobian.as_mut_slice().fill(f64::NAN);
                    input_jacobian.as_mut_slice().fill(f64::NAN);
                }
            }
        });
        return;
    }
    let rows = f.rows;
    ws.plus.resize(rows, 0.0);
    ws.minus.resize(rows, 0.0);
    let columns = state.len() + input_jacobian.as_ref().map_or(0, |j| j.cols());
    ws.point.clear();
    ws.point.extend_from_slice(state);
    ws.point.extend_from_slice(input);
    let nx = state.len();
    let mut input_jacobian = input_jacobian;
    for j in 0..columns {
        let original = ws.point[j];
        let h = f64::EPSILON.cbrt() * original.abs().max(1.0);
        let mut plus = std::mem::take(&mut ws.plus);
        let mut minus = std::mem::take(&mut ws.minus);
        ws.point[j] = original + h;
        let (x, u) = ws.point.split_at(nx);
        evaluate(&mut ws.state, f, stage, x, u, &mut plus);
        ws.point[j] = original - h;
        let (x, u) = ws.point.split_at(nx);
        evaluate(&mut ws.state, f, stage, x, u, &mut minus);
        ws.point[j] = original;
        let column = if j < nx {
            state_jacobian.column_mut(j)
        } else {
            match input_jacobian.as_mut() {
                Some(jacobian) => jacobian.column_mut(j - nx),
                None => break,
            }
        };
        for ((c, p), m) in column.iter_mut().zip(&plus).zip(&minus) {
            *c = (p - m) / (2.0 * h);
        }
        ws.plus = plus;
        ws.minus = minus;
    }
}

/// A stage function and, when wanted, its Jacobians.
fn evaluate_stage(
    ws: &mut OcpCallbackWorkspace,
    f: &StageFunction,
    stage: usize,
    state: &[f64],
    input: &[f64],
    out: &mut [f64],
    wanted: Option<StageJacobians<'_>>,
) {
    evaluate(&mut ws.state, f, Some(stage), state, input, out);
    if let Some(StageJacobians {
        state: jx,
        input: ju,
    }) = wanted
    {
        jacobians(ws, f, Some(stage), state, input, jx, Some(ju));
    }
}

impl OcpModel for PythonOcpModel {
    type Workspace = OcpCallbackWorkspace;

    fn dimensions(&self) -> OcpDimensions {
        self.dimensions
    }

    fn workspace(&self) -> OcpCallbackWorkspace {
        OcpCallbackWorkspace::default()
    }

    fn dynamics(
        &self,
        ws: &mut OcpCallbackWorkspace,
        stage: usize,
        state: &[f64],
        input: &[f64],
        next: &mut [f64],
        wanted: Option<StageJacobians<'_>>,
    ) {
        evaluate_stage(ws, &self.dynamics, stage, state, input, next, wanted);
    }

    fn stage_residuals(
        &self,
        ws: &mut OcpCallbackWorkspace,
        stage: usize,
        state: &[f64],
        input: &[f64],
        residuals: &mut [f64],
        wanted: Option<StageJacobians<'_>>,
    ) {
        evaluate_stage(ws, &self.residuals, stage, state, input, residuals, wanted);
    }

    fn terminal_residuals(
        &self,
        ws: &mut OcpCallbackWorkspace,
        state: &[f64],
        residuals: &mut [f64],
        jacobian: Option<&mut DenseMatrix>,
    ) {
        let Some(f) = &self.terminal else { return };
        evaluate(&mut ws.state, f, None, state, &[], residuals);
        if let Some(jacobian) = jacobian {
            jacobians(ws, f, None, state, &[], jacobian, None);
        }
    }

    fn path_constraints(
        &self,
        ws: &mut OcpCallbackWorkspace,
        stage: usize,
        state: &[f64],
        input: &[f64],
        values: &mut [f64],
        wanted: Option<StageJacobians<'_>>,
    ) {
        let Some(f) = &self.path else { return };
        evaluate_stage(ws, f, stage, state, input, values, wanted);
    }

    fn path_bounds(&self) -> (&[f64], &[f64]) {
        (&self.path_lower, &self.path_upper)
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        (&self.input_lower, &self.input_upper)
    }

    fn state_bounds(&self) -> (&[f64], &[f64]) {
        (&self.state_lower, &self.state_upper)
    }
}

/// The result of an OCP solve.
#[pyclass(name = "OcpResult", module = "ppfc_rs._native", frozen, get_all)]
pub struct OcpResult {
    /// How the solve ended (as `SolveResult.status`, `callback failed` included).
    pub status: String,
    /// Whether `status` is `converged`.
    pub converged: bool,
    /// The inputs u_0 … u_{N−1} ((N, nu)).
    pub inputs: Py<PyArray2<f64>>,
    /// The states x_0 … x_N they give ((N + 1, nx)).
    pub states: Py<PyArray2<f64>>,
    /// The cost Σ ½‖r_k‖² + ½‖r_N‖².
    pub cost: f64,
    /// First-order optimality residual (∞-norm).
    pub optimality: f64,
    /// Largest violation of the input, state and path constraints.
    pub max_violation: f64,
    /// Solver iterations.
    pub iterations: usize,
    /// Wall time (s), Python callbacks included.
    pub solve_time: f64,
    /// Python calls made by the solve.
    pub callback_calls: usize,
    /// What failed, for `callback failed`.
    pub error: Option<String>,
    /// The exception a callback raised, if any.
    pub exception: Option<PyObject>,
}

/// An optimal control problem stage by stage:
/// `min Σ_{k<N} ½‖r_k(x_k, u_k)‖² + ½‖r_N(x_N)‖²` subject to `x_{k+1} = f_k(x_k, u_k)` from the
/// measured x_0, `input_lower ≤ u_k ≤ input_upper`, `state_lower ≤ x_k ≤ state_upper`
/// (k = 1 … N) and `path_lower ≤ h_k(x_k, u_k) ≤ path_upper`. Stage callables take `(k, x, u)`,
/// the terminal ones `(x)`; Jacobian callables return `(∂/∂x, ∂/∂u)` (the terminal one `∂/∂x`),
/// and when left out the bindings difference the function.
#[pyclass(name = "Ocp", module = "ppfc_rs._native", frozen)]
pub struct PyOcp {
    dimensions: OcpDimensions,
    dynamics: (Py<PyAny>, Option<Py<PyAny>>),
    residuals: (Py<PyAny>, Option<Py<PyAny>>),
    terminal: Option<(Py<PyAny>, Option<Py<PyAny>>)>,
    path: Option<(Py<PyAny>, Option<Py<PyAny>>)>,
    bounds: [Vec<f64>; 6],
    busy: AtomicBool,
}

fn bound(what: &str, value: Option<&Bound<'_, PyAny>>, n: usize, fill: f64) -> PyResult<Vec<f64>> {
    let Some(value) = value else {
        return Ok(vec![fill; n]);
    };
    let values = as_vector(value)
        .map_err(|e| array_error(what, "a 1-D float array", &e))?
        .as_array()
        .to_vec();
    if values.len() != n {
        return Err(invalid(
            what,
            format!("has {} entries, expected {n}", values.len()),
        ));
    }
    Ok(values)
}

fn function(what: &str, value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Py<PyAny>>> {
    match value {
        Some(v) if v.is_callable() => Ok(Some(v.clone().unbind())),
        Some(_) => Err(invalid(what, "is not callable")),
        None => Ok(None),
    }
}

#[pymethods]
impl PyOcp {
    #[new]
    #[pyo3(signature = (
        horizon, state_dimension, input_dimension, dynamics, stage_residuals, stage_residual_count,
        *, dynamics_jacobians=None, stage_residuals_jacobians=None,
        terminal_residuals=None, terminal_residual_count=0, terminal_residuals_jacobian=None,
        path_constraints=None, path_constraint_count=0, path_constraints_jacobians=None,
        path_lower=None, path_upper=None, input_lower=None, input_upper=None,
        state_lower=None, state_upper=None,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        horizon: i64,
        state_dimension: i64,
        input_dimension: i64,
        dynamics: &Bound<'_, PyAny>,
        stage_residuals: &Bound<'_, PyAny>,
        stage_residual_count: i64,
        dynamics_jacobians: Option<&Bound<'_, PyAny>>,
        stage_residuals_jacobians: Option<&Bound<'_, PyAny>>,
        terminal_residuals: Option<&Bound<'_, PyAny>>,
        terminal_residual_count: i64,
        terminal_residuals_jacobian: Option<&Bound<'_, PyAny>>,
        path_constraints: Option<&Bound<'_, PyAny>>,
        path_constraint_count: i64,
        path_constraints_jacobians: Option<&Bound<'_, PyAny>>,
        path_lower: Option<&Bound<'_, PyAny>>,
        path_upper: Option<&Bound<'_, PyAny>>,
        input_lower: Option<&Bound<'_, PyAny>>,
        input_upper: Option<&Bound<'_, PyAny>>,
        state_lower: Option<&Bound<'_, PyAny>>,
        state_upper: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let horizon = count("horizon", horizon)?;
        let state_dimension = count("state_dimension", state_dimension)?;
        let input_dimension = count("input_dimension", input_dimension)?;
        let stage_residual_count = count("stage_residual_count", stage_residual_count)?;
        let terminal_residual_count = count("terminal_residual_count", terminal_residual_count)?;
        let path_constraint_count = count("path_constraint_count", path_constraint_count)?;
        let variables = horizon.saturating_mul(input_dimension);
        check_variables("horizon × input_dimension", variables)?;
        if state_dimension == 0 {
            return Err(invalid("state_dimension", "must be at least 1"));
        }
        let per_stage = |count: usize| horizon.saturating_mul(count);
        check_rows(
            "stage_residual_count",
            per_stage(stage_residual_count),
            variables,
        )?;
        check_rows(
            "terminal_residual_count",
            terminal_residual_count,
            variables,
        )?;
        check_rows(
            "horizon × state_dimension",
            per_stage(state_dimension),
            variables,
        )?;
        check_rows(
            "path_constraint_count",
            per_stage(path_constraint_count),
            variables,
        )?;
        let required = |what: &str, v: &Bound<'_, PyAny>| {
            function(what, Some(v))?.ok_or_else(|| invalid(what, "is required"))
        };
        for (given, function, what) in [
            (
                terminal_residuals_jacobian,
                terminal_residuals,
                "terminal_residuals_jacobian",
            ),
            (
                path_constraints_jacobians,
                path_constraints,
                "path_constraints_jacobians",
            ),
        ] {
            if given.is_some() && function.is_none() {
                return Err(invalid(
                    what,
                    "given without the function it differentiates",
                ));
            }
        }
        let terminal = match (terminal_residuals, terminal_residual_count) {
            (Some(f), n) if n > 0 => Some((
                required("terminal_residuals", f)?,
                function("terminal_residuals_jacobian", terminal_residuals_jacobian)?,
            )),
            (None, 0) => None,
            _ => {
                return Err(invalid(
                    "terminal_residuals",
                    "give terminal_residuals with terminal_residual_count ≥ 1 together",
                ))
            }
        };
        let path = match (path_constraints, path_constraint_count) {
            (Some(f), n) if n > 0 => Some((
                required("path_constraints", f)?,
                function("path_constraints_jacobians", path_constraints_jacobians)?,
            )),
            (None, 0) => None,
            _ => {
                return Err(invalid(
                    "path_constraints",
                    "give path_constraints with path_constraint_count ≥ 1 together",
                ))
            }
        };
        let states = if state_lower.is_some() || state_upper.is_some() {
            state_dimension
        } else {
            0
        };
        let bounds = [
            bound(
                "input_lower",
                input_lower,
                input_dimension,
                f64::NEG_INFINITY,
            )?,
            bound("input_upper", input_upper, input_dimension, f64::INFINITY)?,
            bound("state_lower", state_lower, states, f64::NEG_INFINITY)?,
            bound("state_upper", state_upper, states, f64::INFINITY)?,
            bound(
                "path_lower",
                path_lower,
                path_constraint_count,
                f64::NEG_INFINITY,
            )?,
            bound(
                "path_upper",
                path_upper,
                path_constraint_count,
                f64::INFINITY,
            )?,
        ];
        Ok(Self {
            dimensions: OcpDimensions {
                horizon,
                state: state_dimension,
                input: input_dimension,
                stage_residuals: stage_residual_count,
                terminal_residuals: terminal_residual_count,
                path_constraints: path_constraint_count,
            },
            dynamics: (
                required("dynamics", dynamics)?,
                function("dynamics_jacobians", dynamics_jacobians)?,
            ),
            residuals: (
                required("stage_residuals", stage_residuals)?,
                function("stage_residuals_jacobians", stage_residuals_jacobians)?,
            ),
            terminal,
            path,
            bounds,
            busy: AtomicBool::new(false),
        })
    }

    /// Solves from the measured state `x0` with the solver named `solver`, warm-started from
    /// `inputs` ((N, nu); default zeros projected onto the input bounds).
    #[pyo3(signature = (x0, inputs=None, solver="pg-sqp", *, tolerance=None, constraint_tolerance=None, max_iterations=None, time_limit=None))]
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        py: Python<'_>,
        x0: &Bound<'_, PyAny>,
        inputs: Option<&Bound<'_, PyAny>>,
        solver: &str,
        tolerance: Option<f64>,
        constraint_tolerance: Option<f64>,
        max_iterations: Option<i64>,
        time_limit: Option<f64>,
    ) -> PyResult<OcpResult> {
        let settings =
            solver_settings(tolerance, constraint_tolerance, max_iterations, time_limit)?;
        let mut algorithm = solver_named(solver)?;
        let x0 = bound("x0", Some(x0), self.dimensions.state, 0.0)?;
        let _solving = SolveGuard::enter(&self.busy, "ocp")?;
        let problem = ShootingProblem::new(self.model(py), &x0).map_err(core_error)?;
        let (n, nu) = (self.dimensions.horizon, self.dimensions.input);
        let mut mu = match inputs {
            Some(warm) => {
                let warm =
                    as_matrix(warm).map_err(|e| array_error("inputs", "a 2-D float array", &e))?;
                let warm = warm.as_array();
                if warm.shape() != [n, nu] {
                    return Err(invalid(
                        "inputs",
                        format!("has shape {:?}, expected ({n}, {nu})", warm.shape()),
                    ));
                }
                warm.iter().copied().collect()
            }
            None => {
                let c = problem.constraints();
                (0..n * nu)
                    .map(|i| 0.0f64.clamp(c.lower()[i], c.upper()[i]))
                    .collect::<Vec<_>>()
            }
        };
        let mut ws = problem.workspace();
        let report = algorithm
            .solve(&problem, &mut ws, &mut mu, &settings)
            .map_err(core_error)?;
        problem.rollout(&mut ws, &mu, false);
        let states = matrix(py, ws.states(), n + 1, self.dimensions.state).unbind();
        let failure = match ws.model.state.failure.take() {
            Some(f) => Some(crate::callback::interrupt_or(py, f)?),
            None => None,
        };
        let (status, error, exception) = match failure {
            Some(f) => (
                "callback failed".to_owned(),
                Some(f.to_string()),
                f.exception.map(|e| e.into_value(py).into_any()),
            ),
            None => (report.status.to_string(), None, None),
        };
        Ok(OcpResult {
            converged: status == "converged",
            status,
            inputs: matrix(py, &mu, n, nu).unbind(),
            states,
            cost: report.cost,
            optimality: report.optimality,
            max_violation: report.max_violation,
            iterations: report.iterations,
            solve_time: report.elapsed.as_secs_f64(),
            callback_calls: ws.model.state.calls,
            error,
            exception,
        })
    }

    /// (horizon, state dimension, input dimension).
    #[getter]
    fn dimensions(&self) -> (usize, usize, usize) {
        (
            self.dimensions.horizon,
            self.dimensions.state,
            self.dimensions.input,
        )
    }
}

impl PyOcp {
    fn model(&self, py: Python<'_>) -> PythonOcpModel {
        let d = self.dimensions;
        let stage = |name, rows, (f, j): &(Py<PyAny>, Option<Py<PyAny>>)| StageFunction {
            name,
            rows,
            function: f.clone_ref(py),
            jacobians: j.as_ref().map(|j| j.clone_ref(py)),
        };
        let [input_lower, input_upper, state_lower, state_upper, path_lower, path_upper] =
            self.bounds.clone();
        PythonOcpModel {
            dimensions: d,
            dynamics: stage("dynamics", d.state, &self.dynamics),
            residuals: stage("stage_residuals", d.stage_residuals, &self.residuals),
            terminal: self
                .terminal
                .as_ref()
                .map(|t| stage("terminal_residuals", d.terminal_residuals, t)),
            path: self
                .path
                .as_ref()
                .map(|p| stage("path_constraints", d.path_constraints, p)),
            input_lower,
            input_upper,
            state_lower,
            state_upper,
            path_lower,
            path_upper,
        }
    }
}
