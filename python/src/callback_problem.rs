//! A nonlinear program defined by Python callables: cost, gradient, optional Gauss-Newton
//! residuals, named cost terms, bounds, linear rows, nonlinear rows and discrete modes.

use std::sync::atomic::AtomicBool;

use mpc_core::{
    Constraints, CoreError, CostTerms, DenseMatrix, DiscreteModes, GaussNewton, LinearConstraints,
    NonlinearConstraints, Problem,
};
use pyo3::prelude::*;
use pyo3::types::PyTuple;

use crate::callback::{array, as_matrix, as_vector, CallbackState};
use crate::errors::{array_error, core_error, invalid};
use crate::limits::{check_rows, check_variables, count};

/// Gauss-Newton residuals `r(x)` with Jacobian `∂r/∂x`; the cost is `½‖r‖² + offset`.
struct Residuals {
    count: usize,
    offset: f64,
    values: Py<PyAny>,
    jacobian: Py<PyAny>,
}

/// Nonlinear rows `lower ≤ g(x) ≤ upper` with Jacobian `∂g/∂x` (rows × n).
struct Rows {
    values: Py<PyAny>,
    jacobian: Py<PyAny>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    names: Vec<String>,
}

/// Discrete modes: `modes(x)` gives the assignment x implies; the cost callbacks receive the
/// frozen one as their second argument.
struct Modes {
    function: Py<PyAny>,
    current: Vec<usize>,
}

/// The problem the solvers see: Python callables behind [`Problem`] and its capabilities.
pub struct CallbackProblem {
    dimension: usize,
    constraints: Constraints,
    cost: Py<PyAny>,
    gradient: Py<PyAny>,
    residuals: Option<Residuals>,
    rows: Option<Rows>,
    terms: Vec<(String, Py<PyAny>)>,
    modes: Option<Modes>,
}

/// The per-solve scratch of a [`CallbackProblem`]: the callback failure state.
#[derive(Debug, Default)]
pub struct CallbackWorkspace {
    /// The first failure and the number of Python calls.
    pub state: CallbackState,
}

impl CallbackProblem {
    /// The arguments of a cost-side callback: `(x,)`, or `(x, modes)` with modes.
    fn arguments<'py>(&self, py: Python<'py>, mu: &[f64]) -> PyResult<Bound<'py, PyTuple>> {
        let x = array(py, mu);
        match &self.modes {
            Some(modes) => PyTuple::new(
                py,
                [x.into_any(), PyTuple::new(py, &modes.current)?.into_any()],
            ),
            None => PyTuple::new(py, [x.into_any()]),
        }
    }

    fn call_scalar(
        &self,
        ws: &mut CallbackWorkspace,
        name: &str,
        f: &Py<PyAny>,
        mu: &[f64],
    ) -> f64 {
        if ws.state.failed() {
            return f64::NAN;
        }
        Python::with_gil(|py| match self.arguments(py, mu) {
            Ok(args) => {
                let value = ws.state.call(py, name, f, args);
                ws.state.scalar(name, value)
            }
            Err(e) => {
                ws.state.fail(name, format!("could not be called: {e}"));
                f64::NAN
            }
        })
    }

    /// Calls `f` on µ (and the modes) and lets `read` check its result into `out`; `out` is NaN
    /// once a callback has failed.
    fn call_into(
        &self,
        ws: &mut CallbackWorkspace,
        name: &str,
        f: &Py<PyAny>,
        mu: &[f64],
        out: &mut [f64],
        read: impl FnOnce(&mut CallbackState, Option<Bound<'_, PyAny>>, &mut [f64]),
    ) {
        if ws.state.failed() {
            out.fill(f64::NAN);
            return;
        }
        Python::with_gil(|py| match self.arguments(py, mu) {
            Ok(args) => {
                let value = ws.state.call(py, name, f, args);
                read(&mut ws.state, value, out);
            }
            Err(e) => {
                ws.state.fail(name, format!("could not be called: {e}"));
                out.fill(f64::NAN);
            }
        });
    }

    fn call_vector(
        &self,
        ws: &mut CallbackWorkspace,
        name: &str,
        f: &Py<PyAny>,
        mu: &[f64],
        out: &mut [f64],
    ) {
        self.call_into(ws, name, f, mu, out, |state, value, out| {
            state.vector(name, value, out)
        });
    }

    fn call_matrix(
        &self,
        ws: &mut CallbackWorkspace,
        name: &str,
        f: &Py<PyAny>,
        mu: &[f64],
        out: &mut DenseMatrix,
    ) {
        let (rows, cols) = (out.rows(), out.cols());
        self.call_into(ws, name, f, mu, out.as_mut_slice(), |state, value, out| {
            state.matrix(name, value, rows, cols, out)
        });
    }
}

impl Problem for CallbackProblem {
    type Workspace = CallbackWorkspace;

    fn dimension(&self) -> usize {
        self.dimension
    }

    fn workspace(&self) -> CallbackWorkspace {
        CallbackWorkspace::default()
    }

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    fn cost(&self, ws: &mut CallbackWorkspace, mu: &[f64]) -> f64 {
        self.call_scalar(ws, "cost", &self.cost, mu)
    }

    fn cost_gradient(&self, ws: &mut CallbackWorkspace, mu: &[f64], gradient: &mut [f64]) -> f64 {
        self.call_vector(ws, "gradient", &self.gradient, mu, gradient);
        self.cost(ws, mu)
    }

    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = CallbackWorkspace>> {
        self.residuals.is_some().then_some(self as _)
    }

    fn cost_terms(&self) -> Option<&dyn CostTerms<Workspace = CallbackWorkspace>> {
        (!self.terms.is_empty()).then_some(self as _)
    }

    fn nonlinear_constraints(
        &self,
    ) -> Option<&dyn NonlinearConstraints<Workspace = CallbackWorkspace>> {
        self.rows.is_some().then_some(self as _)
    }
}

impl GaussNewton for CallbackProblem {
    type Workspace = CallbackWorkspace;

    fn residual_count(&self) -> usize {
        self.residuals.as_ref().map_or(0, |r| r.count)
    }

    fn cost_offset(&self) -> f64 {
        self.residuals.as_ref().map_or(0.0, |r| r.offset)
    }

    fn residuals(
        &self,
        ws: &mut CallbackWorkspace,
        mu: &[f64],
        residuals: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        let Some(r) = &self.residuals else { return };
        self.call_vector(ws, "residuals", &r.values, mu, residuals);
        self.call_matrix(ws, "residuals_jacobian", &r.jacobian, mu, jacobian);
    }
}

impl CostTerms for CallbackProblem {
    type Workspace = CallbackWorkspace;

    fn term_count(&self) -> usize {
        self.terms.len()
    }

    fn term_name(&self, term: usize) -> &str {
        &self.terms[term].0
    }

    fn term_cost_gradient(
        &self,
        ws: &mut CallbackWorkspace,
        term: usize,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        let (name, function) = &self.terms[term];
        if ws.state.failed() {
            gradient.fill(f64::NAN);
            return f64::NAN;
        }
        Python::with_gil(|py| {
            let value = self
                .arguments(py, mu)
                .ok()
                .and_then(|args| ws.state.call(py, name, function, args));
            let Some(value) = value else {
                gradient.fill(f64::NAN);
                return f64::NAN;
            };
            match value.extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>() {
                Ok((cost, grad)) => {
                    ws.state.vector(name, Some(grad), gradient);
                    ws.state.scalar(name, Some(cost))
                }
                Err(_) => {
                    ws.state
                        .fail(name, "did not return a (value, gradient) pair".into());
                    gradient.fill(f64::NAN);
                    f64::NAN
                }
            }
        })
    }
}

impl NonlinearConstraints for CallbackProblem {
    type Workspace = CallbackWorkspace;

    fn constraint_count(&self) -> usize {
        self.rows.as_ref().map_or(0, |r| r.lower.len())
    }

    fn lower(&self) -> &[f64] {
        self.rows.as_ref().map_or(&[], |r| &r.lower)
    }

    fn upper(&self) -> &[f64] {
        self.rows.as_ref().map_or(&[], |r| &r.upper)
    }

    fn row_name(&self, row: usize) -> Option<&str> {
        self.rows
            .as_ref()
            .and_then(|r| r.names.get(row))
            .map(String::as_str)
    }

    fn values(&self, ws: &mut CallbackWorkspace, mu: &[f64], values: &mut [f64]) {
        let Some(r) = &self.rows else { return };
        self.call_vector(ws, "constraints", &r.values, mu, values);
    }

    fn values_jacobian(
        &self,
        ws: &mut CallbackWorkspace,
        mu: &[f64],
        values: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        let Some(r) = &self.rows else { return };
        self.call_vector(ws, "constraints", &r.values, mu, values);
        self.call_matrix(ws, "constraints_jacobian", &r.jacobian, mu, jacobian);
    }
}

impl DiscreteModes for CallbackProblem {
    fn mode_count(&self) -> usize {
        self.modes.as_ref().map_or(0, |m| m.current.len())
    }

    fn modes(&self) -> &[usize] {
        self.modes.as_ref().map_or(&[], |m| &m.current)
    }

    fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError> {
        let Some(m) = &mut self.modes else {
            return if modes.is_empty() {
                Ok(())
            } else {
                Err(CoreError::DimensionMismatch {
                    what: "modes",
                    expected: 0,
                    found: modes.len(),
                })
            };
        };
        if modes.len() != m.current.len() {
            return Err(CoreError::DimensionMismatch {
                what: "modes",
                expected: m.current.len(),
                found: modes.len(),
            });
        }
        m.current.copy_from_slice(modes);
        Ok(())
    }

    fn modes_for(&self, ws: &mut CallbackWorkspace, mu: &[f64], modes: &mut [usize]) {
        let Some(m) = &self.modes else { return };
        modes.copy_from_slice(&m.current);
        if ws.state.failed() {
            return;
        }
        Python::with_gil(|py| {
            let value = ws.state.call(py, "modes", &m.function, (array(py, mu),));
            let Some(value) = value else { return };
            match value.extract::<Vec<usize>>() {
                Ok(found) if found.len() == modes.len() => modes.copy_from_slice(&found),
                Ok(found) => ws.state.fail(
                    "modes",
                    format!("returned {} modes, expected {}", found.len(), modes.len()),
                ),
                Err(_) => ws.state.fail(
                    "modes",
                    "did not return a sequence of non-negative integers".into(),
                ),
            }
        });
    }
}

/// A nonlinear program `min f(x)` subject to `lower ≤ x ≤ upper`, linear rows
/// `linear_lower ≤ A x ≤ linear_upper` and nonlinear rows `constraints_lower ≤ g(x) ≤
/// constraints_upper`, each function a Python callable taking `x` (a read-only 1-D float array;
/// with `modes`, also the frozen modes as a tuple of ints).
///
/// At most 5000 variables (the solvers hold a dense n × n curvature). Solve it with
/// `ppfc_rs.solve(problem, x0, solver=...)`, check its derivatives with
/// `ppfc_rs.check_derivatives(problem, x)`.
#[pyclass(name = "Problem", module = "ppfc_rs._native", frozen)]
pub struct PyProblem {
    dimension: usize,
    constraints: Constraints,
    cost: Py<PyAny>,
    gradient: Py<PyAny>,
    residuals: Option<Residuals>,
    rows: Option<Rows>,
    terms: Vec<(String, Py<PyAny>)>,
    modes: Option<Modes>,
    /// Whether a solve or check of this problem is running (re-entry is refused).
    pub busy: AtomicBool,
}

/// `value` as a vector of `n` floats (`None` → `fill`), for a problem's data.
fn data_vector(
    what: &str,
    value: Option<&Bound<'_, PyAny>>,
    n: usize,
    fill: f64,
) -> PyResult<Vec<f64>> {
    let Some(value) = value else {
        return Ok(vec![fill; n]);
    };
    let array = as_vector(value).map_err(|e| array_error(what, "a 1-D float array", &e))?;
    let values = array.as_array().to_vec();
    if values.len() != n {
        return Err(invalid(
            what,
            format!("has {} entries, expected {n}", values.len()),
        ));
    }
    Ok(values)
}

fn callable(what: &str, value: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
    if value.is_callable() {
        Ok(value.clone().unbind())
    } else {
        Err(invalid(what, "is not callable"))
    }
}

#[pymethods]
impl PyProblem {
    #[new]
    #[pyo3(signature = (
        dimension, cost, gradient, *, lower=None, upper=None,
        linear_matrix=None, linear_lower=None, linear_upper=None,
        constraints=None, constraints_jacobian=None, constraints_lower=None,
        constraints_upper=None, constraint_names=None,
        residuals=None, residuals_jacobian=None, residual_count=None, cost_offset=0.0,
        terms=None, modes=None, initial_modes=None,
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        dimension: i64,
        cost: &Bound<'_, PyAny>,
        gradient: &Bound<'_, PyAny>,
        lower: Option<&Bound<'_, PyAny>>,
        upper: Option<&Bound<'_, PyAny>>,
        linear_matrix: Option<&Bound<'_, PyAny>>,
        linear_lower: Option<&Bound<'_, PyAny>>,
        linear_upper: Option<&Bound<'_, PyAny>>,
        constraints: Option<&Bound<'_, PyAny>>,
        constraints_jacobian: Option<&Bound<'_, PyAny>>,
        constraints_lower: Option<&Bound<'_, PyAny>>,
        constraints_upper: Option<&Bound<'_, PyAny>>,
        constraint_names: Option<Vec<String>>,
        residuals: Option<&Bound<'_, PyAny>>,
        residuals_jacobian: Option<&Bound<'_, PyAny>>,
        residual_count: Option<i64>,
        cost_offset: f64,
        terms: Option<Vec<(String, Bound<'_, PyAny>)>>,
        modes: Option<&Bound<'_, PyAny>>,
        initial_modes: Option<Vec<i64>>,
    ) -> PyResult<Self> {
        let dimension = count("dimension", dimension)?;
        check_variables("dimension", dimension)?;
        let residual_count = residual_count
            .map(|n| count("residual_count", n))
            .transpose()?;
        let initial_modes = initial_modes
            .map(|modes| {
                modes
                    .into_iter()
                    .map(|m| count("initial_modes", m))
                    .collect::<PyResult<Vec<_>>>()
            })
            .transpose()?;
        let lower = data_vector("lower", lower, dimension, f64::NEG_INFINITY)?;
        let upper = data_vector("upper", upper, dimension, f64::INFINITY)?;
        let mut set = Constraints::with_bounds(lower, upper).map_err(core_error)?;
        if let Some(matrix) = linear_matrix {
            let a = as_matrix(matrix)
                .map_err(|e| array_error("linear_matrix", "a 2-D float array", &e))?;
            let a = a.as_array();
            let (rows, cols) = (a.nrows(), a.ncols());
            if cols != dimension {
                return Err(invalid(
                    "linear_matrix",
                    format!("has {cols} columns, expected {dimension} (one per variable)"),
                ));
            }
            let mut dense = DenseMatrix::zeros(rows, cols);
            for ((r, c), v) in a.indexed_iter() {
                dense.set(r, c, *v);
            }
            let l = data_vector("linear_lower", linear_lower, rows, f64::NEG_INFINITY)?;
            let u = data_vector("linear_upper", linear_upper, rows, f64::INFINITY)?;
            let linear =
                LinearConstraints::new(dense, vec![0.0; rows], l, u).map_err(core_error)?;
            set = set.with_linear(linear).map_err(core_error)?;
        } else if linear_lower.is_some() || linear_upper.is_some() {
            return Err(invalid(
                "linear_lower/linear_upper",
                "given without linear_matrix",
            ));
        }
        let rows = match (constraints, constraints_jacobian) {
            (Some(values), Some(jacobian)) => {
                let count =
                    match (constraints_lower, constraints_upper) {
                        (Some(l), _) | (None, Some(l)) => as_vector(l)
                            .map_err(|e| {
                                array_error("constraints_lower/upper", "a 1-D float array", &e)
                            })?
                            .len()?,
                        (None, None) => return Err(invalid(
                            "constraints",
                            "give constraints_lower and/or constraints_upper (one entry per row)",
                        )),
                    };
                check_rows("constraints", count, dimension)?;
                let l = data_vector(
                    "constraints_lower",
                    constraints_lower,
                    count,
                    f64::NEG_INFINITY,
                )?;
                let u = data_vector("constraints_upper", constraints_upper, count, f64::INFINITY)?;
                let names = constraint_names.unwrap_or_default();
                if !names.is_empty() && names.len() != count {
                    return Err(invalid(
                        "constraint_names",
                        format!("has {} names for {count} rows", names.len()),
                    ));
                }
                Some(Rows {
                    values: callable("constraints", values)?,
                    jacobian: callable("constraints_jacobian", jacobian)?,
                    lower: l,
                    upper: u,
                    names,
                })
            }
            (None, None) => None,
            _ => {
                return Err(invalid(
                    "constraints",
                    "give both constraints and constraints_jacobian",
                ))
            }
        };
        let residuals = match (residuals, residuals_jacobian, residual_count) {
            (Some(r), Some(j), Some(count)) if count > 0 => {
                check_rows("residual_count", count, dimension)?;
                if !cost_offset.is_finite() {
                    return Err(invalid("cost_offset", "must be finite"));
                }
                Some(Residuals {
                    count,
                    offset: cost_offset,
                    values: callable("residuals", r)?,
                    jacobian: callable("residuals_jacobian", j)?,
                })
            }
            (None, None, None) => None,
            _ => {
                return Err(invalid(
                    "residuals",
                    "give residuals, residuals_jacobian and residual_count ≥ 1 together",
                ))
            }
        };
        let terms = terms
            .unwrap_or_default()
            .into_iter()
            .map(|(name, f)| Ok((name.clone(), callable(&format!("term `{name}`"), &f)?)))
            .collect::<PyResult<Vec<_>>>()?;
        let modes =
            match (modes, initial_modes) {
                (Some(f), Some(initial)) if !initial.is_empty() => Some(Modes {
                    function: callable("modes", f)?,
                    current: initial,
                }),
                (None, None) => None,
                _ => return Err(invalid(
                    "modes",
                    "give modes (a callable x → ints) and initial_modes (at least one) together",
                )),
            };
        Ok(Self {
            dimension,
            constraints: set,
            cost: callable("cost", cost)?,
            gradient: callable("gradient", gradient)?,
            residuals,
            rows,
            terms,
            modes,
            busy: AtomicBool::new(false),
        })
    }

    /// Number of variables n.
    #[getter]
    fn dimension(&self) -> usize {
        self.dimension
    }

    /// Number of nonlinear rows.
    #[getter]
    fn constraint_count(&self) -> usize {
        self.rows.as_ref().map_or(0, |r| r.lower.len())
    }

    /// Number of discrete modes (0 without).
    #[getter]
    fn mode_count(&self) -> usize {
        self.modes.as_ref().map_or(0, |m| m.current.len())
    }

    fn __repr__(&self) -> String {
        format!(
            "Problem(dimension={}, linear_rows={}, nonlinear_rows={}, residuals={}, terms={}, modes={})",
            self.dimension,
            self.constraints.linear().map_or(0, |l| l.rows()),
            self.constraint_count(),
            self.residuals.as_ref().map_or(0, |r| r.count),
            self.terms.len(),
            self.mode_count(),
        )
    }
}

impl PyProblem {
    /// A fresh [`CallbackProblem`] for one solve or check (its modes start at `initial_modes`).
    pub fn instance(&self, py: Python<'_>) -> CallbackProblem {
        CallbackProblem {
            dimension: self.dimension,
            constraints: self.constraints.clone(),
            cost: self.cost.clone_ref(py),
            gradient: self.gradient.clone_ref(py),
            residuals: self.residuals.as_ref().map(|r| Residuals {
                count: r.count,
                offset: r.offset,
                values: r.values.clone_ref(py),
                jacobian: r.jacobian.clone_ref(py),
            }),
            rows: self.rows.as_ref().map(|r| Rows {
                values: r.values.clone_ref(py),
                jacobian: r.jacobian.clone_ref(py),
                lower: r.lower.clone(),
                upper: r.upper.clone(),
                names: r.names.clone(),
            }),
            terms: self
                .terms
                .iter()
                .map(|(name, f)| (name.clone(), f.clone_ref(py)))
                .collect(),
            modes: self.modes.as_ref().map(|m| Modes {
                function: m.function.clone_ref(py),
                current: m.current.clone(),
            }),
        }
    }
}
