//! Calling Python from a solve: the arguments as numpy arrays, the results checked for shape and
//! finiteness, and the first failure kept so that the solve ends with a clear status.
//!
//! A callback that raises, returns the wrong shape or a non-finite number is recorded as a
//! [`CallbackFailure`] in the caller's [`CallbackState`]; from then on no Python is called and
//! every output is NaN, which every solver of the framework ends on (`numerical failure`), and
//! the bindings report the solve as `callback failed` with the recorded message.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;

/// The first failure of a Python callback: which callback, and what went wrong.
#[derive(Debug)]
pub struct CallbackFailure {
    /// The callback's name as the user passed it (`cost`, `gradient`, `constraints`, …).
    pub callback: String,
    /// What went wrong, in words (the Python exception's text for a raise).
    pub message: String,
    /// The Python exception, when the callback raised.
    pub exception: Option<PyErr>,
}

impl std::fmt::Display for CallbackFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "callback `{}` {}", self.callback, self.message)
    }
}

/// The failure state of one solve (held in the problem's workspace).
#[derive(Debug, Default)]
pub struct CallbackState {
    /// The first failure, if any.
    pub failure: Option<CallbackFailure>,
    /// Python calls made.
    pub calls: usize,
}

impl CallbackState {
    /// Whether a callback has failed (no more Python is called).
    pub fn failed(&self) -> bool {
        self.failure.is_some()
    }

    fn record(&mut self, callback: &str, message: String, exception: Option<PyErr>) {
        if self.failure.is_none() {
            self.failure = Some(CallbackFailure {
                callback: callback.to_owned(),
                message,
                exception,
            });
        }
    }

    /// Records a result that could not be converted to numbers; one whose entries are not
    /// numbers (strings, booleans) carries an `InvalidType` (a `TypeError`) naming the callback
    /// as the result's exception.
    fn record_conversion(&mut self, callback: &str, message: String, error: &PyErr) {
        let type_error = Python::with_gil(|py| {
            error
                .is_instance_of::<pyo3::exceptions::PyTypeError>(py)
                .then(|| format!("{message}: {}", error.value(py)))
        });
        match type_error {
            Some(message) => {
                let exception = crate::errors::invalid_type(callback, &message);
                self.record(callback, message, Some(exception));
            }
            None => self.record(callback, message, None),
        }
    }

    /// Calls `function(*args)`, recording a raise. `None` after a failure.
    pub fn call<'py>(
        &mut self,
        py: Python<'py>,
        name: &str,
        function: &Py<PyAny>,
        args: impl pyo3::call::PyCallArgs<'py>,
    ) -> Option<Bound<'py, PyAny>> {
        if self.failed() {
            return None;
        }
        self.calls += 1;
        match function.bind(py).call1(args) {
            Ok(value) => Some(value),
            Err(error) => {
                let message = format!("raised {}", error_text(py, &error));
                self.record(name, message, Some(error));
                None
            }
        }
    }

    /// `value` as a float, recording a wrong type or a non-finite number (NaN on failure).
    pub fn scalar(&mut self, name: &str, value: Option<Bound<'_, PyAny>>) -> f64 {
        let Some(value) = value else {
            return f64::NAN;
        };
        if value.is_instance_of::<pyo3::types::PyBool>() {
            let message = "returned a bool where a float was expected";
            let exception = crate::errors::invalid_type(name, message);
            self.record(name, message.into(), Some(exception));
            return f64::NAN;
        }
        match value.extract::<f64>() {
            Ok(v) if v.is_finite() => v,
            Ok(v) => {
                self.record(name, format!("returned a non-finite value {v}"), None);
                f64::NAN
            }
            Err(_) => {
                let message = format!("returned {} where a float was expected", type_name(&value));
                self.record(name, message, None);
                f64::NAN
            }
        }
    }

    /// Copies `value` (any 1-D array-like of floats) into `out`, recording a wrong length or a
    /// non-finite entry (`out` is NaN on failure).
    pub fn vector(&mut self, name: &str, value: Option<Bound<'_, PyAny>>, out: &mut [f64]) {
        let copied = value.and_then(|value| match as_vector(&value) {
            Ok(array) => {
                let view = array.as_array();
                if view.len() != out.len() {
                    self.record(
                        name,
                        format!("returned {} entries, expected {}", view.len(), out.len()),
                        None,
                    );
                    return None;
                }
                for (o, v) in out.iter_mut().zip(view.iter()) {
                    *o = *v;
                }
                Some(())
            }
            Err(error) => {
                let message = format!(
                    "returned {} where a 1-D array of {} floats was expected",
                    type_name(&value),
                    out.len()
                );
                self.record_conversion(name, message, &error);
                None
            }
        });
        if copied.is_none() {
            out.fill(f64::NAN);
        } else if let Some(index) = out.iter().position(|v| !v.is_finite()) {
            let message = format!(
                "returned a non-finite entry {} at index {index}",
                out[index]
            );
            self.record(name, message, None);
            out.fill(f64::NAN);
        }
    }

    /// Copies `value` (a 2-D array-like, `rows × cols`) into the column-major `out`, recording
    /// a wrong shape or a non-finite entry (`out` is NaN on failure).
    pub fn matrix(
        &mut self,
        name: &str,
        value: Option<Bound<'_, PyAny>>,
        rows: usize,
        cols: usize,
        out: &mut [f64],
    ) {
        let copied = value.and_then(|value| match as_matrix(&value) {
            Ok(array) => {
                let view = array.as_array();
                if view.shape() != [rows, cols] {
                    self.record(
                        name,
                        format!(
                            "returned shape {:?}, expected ({rows}, {cols})",
                            view.shape()
                        ),
                        None,
                    );
                    return None;
                }
                for ((r, c), v) in view.indexed_iter() {
                    out[c * rows + r] = *v;
                }
                Some(())
            }
            Err(error) => {
                let message = format!(
                    "returned {} where a ({rows}, {cols}) array of floats was expected",
                    type_name(&value)
                );
                self.record_conversion(name, message, &error);
                None
            }
        });
        if copied.is_none() {
            out.fill(f64::NAN);
        } else if let Some(index) = out.iter().position(|v| !v.is_finite()) {
            let (r, c) = (index % rows.max(1), index / rows.max(1));
            let message = format!("returned a non-finite entry {} at ({r}, {c})", out[index]);
            self.record(name, message, None);
            out.fill(f64::NAN);
        }
    }

    /// Records a failure found outside a callback's return value (e.g. a tuple of the wrong
    /// arity).
    pub fn fail(&mut self, name: &str, message: String) {
        self.record(name, message, None);
    }
}

/// `failure` back, unless its exception is a `KeyboardInterrupt` or `SystemExit` (not an
/// `Exception`): that one is raised again, as Python would, once the solve has returned.
pub fn interrupt_or(py: Python<'_>, failure: CallbackFailure) -> PyResult<CallbackFailure> {
    let CallbackFailure {
        callback,
        message,
        exception,
    } = failure;
    match exception {
        Some(e) if !e.is_instance_of::<pyo3::exceptions::PyException>(py) => Err(e),
        exception => Ok(CallbackFailure {
            callback,
            message,
            exception,
        }),
    }
}

/// `values` as a fresh read-only numpy array (a copy: a callback may keep it).
pub fn array<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    let array = PyArray1::from_slice(py, values);
    array.readwrite().make_nonwriteable();
    array
}

/// Calls `f` with `value` as a slice of floats: a contiguous float64 array is read in place,
/// anything else 1-D and array-like (a list, an int or float32 array, a strided view) is
/// converted first. `what` names the argument in the error.
pub fn with_vector<R>(
    what: &str,
    value: &Bound<'_, PyAny>,
    f: impl FnOnce(&[f64]) -> PyResult<R>,
) -> PyResult<R> {
    if let Ok(array) = value.downcast::<PyArray1<f64>>() {
        let view = array.readonly();
        if let Ok(slice) = view.as_slice() {
            return f(slice);
        }
    }
    let converted =
        as_vector(value).map_err(|e| crate::errors::array_error(what, "a 1-D float array", &e))?;
    let values = converted.as_array().to_vec();
    f(&values)
}

/// `value` as a float64 numpy array: integers are converted, entries that are not numbers
/// (strings, booleans, objects) are refused with a `TypeError`, never converted.
fn numeric_array<'py>(value: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let numpy = value.py().import("numpy")?;
    let array = numpy.call_method1("asarray", (value,))?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "its entries are of type {}, not numbers",
            dtype.str()?
        )));
    }
    numpy.call_method1("asarray", (array, "float64"))
}

/// Any 1-D array-like of numbers (array, list, tuple; integers are converted; strings,
/// booleans and objects are a `TypeError`).
pub fn as_vector<'py>(value: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArray1<'py, f64>> {
    if let Ok(array) = value.downcast::<PyArray1<f64>>() {
        return Ok(array.readonly());
    }
    let converted = numeric_array(value)?;
    if converted.getattr("ndim")?.extract::<usize>()? != 1 {
        return Err(pyo3::exceptions::PyValueError::new_err("not 1-D"));
    }
    Ok(converted.downcast_into::<PyArray1<f64>>()?.readonly())
}

/// Any 2-D array-like of numbers (as [`as_vector`]).
pub fn as_matrix<'py>(value: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArray2<'py, f64>> {
    if let Ok(array) = value.downcast::<numpy::PyArray2<f64>>() {
        return Ok(array.readonly());
    }
    let converted = numeric_array(value)?;
    if converted.getattr("ndim")?.extract::<usize>()? != 2 {
        return Err(pyo3::exceptions::PyValueError::new_err("not 2-D"));
    }
    Ok(converted
        .downcast_into::<numpy::PyArray2<f64>>()?
        .readonly())
}

/// The text of a Python exception: `TypeName: message`.
fn error_text(py: Python<'_>, error: &PyErr) -> String {
    let name = error
        .get_type(py)
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "exception".to_owned());
    format!("{name}: {}", error.value(py))
}

/// The Python type name of `value`.
fn type_name(value: &Bound<'_, PyAny>) -> String {
    value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "an object".to_owned())
}
