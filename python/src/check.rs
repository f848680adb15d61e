//! The derivative checkers on a Python-defined problem: the gradient (total and per named term),
//! the nonlinear rows' Jacobian (per row and entry) and the Gauss-Newton residuals, against
//! finite differences.

use mpc_core::Problem;
use mpc_solvers::{
    check_constraint_jacobian, check_gauss_newton, check_gradient, ComponentError,
    DifferenceMethod, Discrepancy, EntryError, GradientCheckOptions,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::callback::as_vector;
use crate::callback_problem::PyProblem;
use crate::errors::{array_error, core_error, invalid};
use crate::reentry::SolveGuard;

/// The derivative checks at one point. Each part is a dict (see the stubs); `str()` is the
/// checkers' own report, naming every failing component, term, row and entry.
#[pyclass(name = "DerivativeCheck", module = "ppfc_rs._native", frozen, get_all)]
pub struct DerivativeCheck {
    /// Whether every check passed (and no callback failed).
    pub passed: bool,
    /// The gradient against differences of the cost: `passed`, `cost`, `failures`,
    /// `failing_components`, `max_relative_error`, `worst`, `terms` (one dict per named term:
    /// `term`, `name`, `passed`, `cost`, `failures`, `max_relative_error`, `worst`) and
    /// `term_sum` (whether the terms add up to the cost and gradient).
    pub gradient: PyObject,
    /// The nonlinear rows' Jacobian against differences of the rows (`None` without rows):
    /// `passed`, `row_count`, `failures`, `failing_entries` ((row, column) pairs), `worst`
    /// (`row`, `column`, `analytic`, `numeric`, `error`, `tolerance`, `ratio`),
    /// `worst_row_name`.
    pub constraints: Option<PyObject>,
    /// The Gauss-Newton residuals (`None` without): `passed`, `residual_count`,
    /// `gradient_passed` (Jᵀr = ∇f), `jacobian_failures`, `jacobian_worst`.
    pub gauss_newton: Option<PyObject>,
    /// A callback's failure during the check (`None` when every call succeeded).
    pub error: Option<String>,
    /// The checkers' reports as text.
    pub text: String,
}

#[pymethods]
impl DerivativeCheck {
    fn __str__(&self) -> String {
        self.text.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "DerivativeCheck(passed={})",
            if self.passed { "True" } else { "False" }
        )
    }
}

/// A dict of a checker's record: its position fields (indices) and its values.
fn record<'py>(
    py: Python<'py>,
    positions: &[(&str, usize)],
    values: &[(&str, f64)],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (key, position) in positions {
        d.set_item(key, position)?;
    }
    for (key, value) in values {
        d.set_item(key, value)?;
    }
    Ok(d)
}

fn component<'py>(py: Python<'py>, e: &ComponentError) -> PyResult<Bound<'py, PyDict>> {
    record(
        py,
        &[("index", e.index)],
        &[
            ("analytic", e.analytic),
            ("numeric", e.numeric),
            ("error", e.error),
            ("tolerance", e.tolerance),
            ("ratio", e.ratio),
        ],
    )
}

fn entry<'py>(py: Python<'py>, e: &EntryError) -> PyResult<Bound<'py, PyDict>> {
    record(
        py,
        &[("row", e.row), ("column", e.column)],
        &[
            ("analytic", e.analytic),
            ("numeric", e.numeric),
            ("error", e.error),
            ("tolerance", e.tolerance),
            ("ratio", e.ratio),
        ],
    )
}

fn discrepancy<'py>(py: Python<'py>, e: &Discrepancy) -> PyResult<Bound<'py, PyDict>> {
    record(
        py,
        &[("index", e.index)],
        &[
            ("value", e.value),
            ("reference", e.reference),
            ("error", e.error),
            ("tolerance", e.tolerance),
            ("ratio", e.ratio),
        ],
    )
}

/// Checks the analytic derivatives of `problem` at `x` against finite differences: `method`
/// `central` (O(h²)) or `richardson` (O(h⁴)), relative step `step` (default: the method's),
/// an entry passing when `|analytic − numeric| ≤ absolute_tolerance · scale +
/// relative_tolerance · |numeric|`.
#[pyfunction]
#[pyo3(signature = (problem, x, *, method="central", step=None, relative_tolerance=1e-6, absolute_tolerance=1e-6))]
pub fn check_derivatives(
    py: Python<'_>,
    problem: &PyProblem,
    x: &Bound<'_, PyAny>,
    method: &str,
    step: Option<f64>,
    relative_tolerance: f64,
    absolute_tolerance: f64,
) -> PyResult<DerivativeCheck> {
    let method = match method {
        "central" => DifferenceMethod::Central,
        "richardson" => DifferenceMethod::Richardson,
        other => {
            return Err(invalid(
                "method",
                format!("unknown difference method `{other}`; valid: central, richardson"),
            ))
        }
    };
    let options = GradientCheckOptions::default()
        .with_method(method)
        .with_step(step)
        .with_relative_tolerance(relative_tolerance)
        .with_absolute_tolerance(absolute_tolerance);
    options.validate().map_err(core_error)?;
    let mu = as_vector(x)
        .map_err(|e| array_error("x", "a 1-D float array", &e))?
        .as_array()
        .to_vec();
    let _checking = SolveGuard::enter(&problem.busy, "problem")?;
    let instance = problem.instance(py);
    let mut workspace = instance.workspace();
    let gradient = check_gradient(&instance, &mut workspace, &mu, &options).map_err(core_error)?;
    let constraints =
        check_constraint_jacobian(&instance, &mut workspace, &mu, &options).map_err(core_error)?;
    let gauss_newton =
        check_gauss_newton(&instance, &mut workspace, &mu, &options).map_err(core_error)?;
    let error = match workspace.state.failure.take() {
        Some(failure) => Some(crate::callback::interrupt_or(py, failure)?.to_string()),
        None => None,
    };

    let mut text = gradient.to_string();
    let g = PyDict::new(py);
    g.set_item("passed", gradient.passed)?;
    g.set_item("cost", gradient.cost)?;
    g.set_item("failures", gradient.failures)?;
    g.set_item("failing_components", gradient.failing_components.clone())?;
    g.set_item("max_relative_error", gradient.max_relative_error)?;
    g.set_item(
        "worst",
        gradient
            .worst
            .as_ref()
            .map(|w| component(py, w))
            .transpose()?,
    )?;
    let terms = gradient
        .terms
        .iter()
        .map(|t| {
            let d = PyDict::new(py);
            d.set_item("term", t.term)?;
            d.set_item("name", &t.name)?;
            d.set_item("passed", t.passed)?;
            d.set_item("cost", t.cost)?;
            d.set_item("failures", t.failures)?;
            d.set_item("max_relative_error", t.max_relative_error)?;
            d.set_item(
                "worst",
                t.worst.as_ref().map(|w| component(py, w)).transpose()?,
            )?;
            Ok(d)
        })
        .collect::<PyResult<Vec<_>>>()?;
    g.set_item("terms", terms)?;
    let term_sum = gradient
        .term_sum
        .as_ref()
        .map(|s| -> PyResult<_> {
            let d = PyDict::new(py);
            d.set_item("passed", s.passed)?;
            d.set_item("cost", discrepancy(py, &s.cost)?)?;
            d.set_item(
                "gradient",
                s.gradient
                    .as_ref()
                    .map(|e| discrepancy(py, e))
                    .transpose()?,
            )?;
            Ok(d)
        })
        .transpose()?;
    g.set_item("term_sum", term_sum)?;

    let mut passed = gradient.passed && error.is_none();
    let constraints = match constraints {
        Some(report) => {
            text.push('\n');
            text.push_str(&report.to_string());
            passed &= report.passed;
            let d = PyDict::new(py);
            d.set_item("passed", report.passed)?;
            d.set_item("row_count", report.row_count)?;
            d.set_item("failures", report.failures)?;
            d.set_item("failing_entries", report.failing_entries.clone())?;
            d.set_item(
                "worst",
                report.worst.as_ref().map(|w| entry(py, w)).transpose()?,
            )?;
            d.set_item("worst_row_name", report.worst_row_name.clone())?;
            d.set_item("inconsistent_value", report.inconsistent_value)?;
            Some(d.into_any().unbind())
        }
        None => None,
    };
    let gauss_newton = match gauss_newton {
        Some(report) => {
            text.push('\n');
            text.push_str(&report.to_string());
            passed &= report.passed;
            let d = PyDict::new(py);
            d.set_item("passed", report.passed)?;
            d.set_item("residual_count", report.residual_count)?;
            d.set_item("gradient_passed", report.gradient_passed)?;
            d.set_item("jacobian_failures", report.jacobian_failures)?;
            d.set_item(
                "jacobian_worst",
                report
                    .jacobian_worst
                    .as_ref()
                    .map(|w| entry(py, w))
                    .transpose()?,
            )?;
            Some(d.into_any().unbind())
        }
        None => None,
    };
    if let Some(error) = &error {
        text.push_str(&format!("\n{error}"));
    }
    Ok(DerivativeCheck {
        passed,
        gradient: g.into_any().unbind(),
        constraints,
        gauss_newton,
        error,
        text,
    })
}
