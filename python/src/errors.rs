//! The conversion of every Rust error type to the Python exceptions of `ppfc_rs.errors` (a
//! hierarchy written in Python, so that bad input is also a `ValueError`), with the Rust error's
//! message unchanged.

use mpc_benches::bench::BenchError;
use mpc_core::CoreError;
use mpc_kinematics::KinematicsError;
use ppfc::PpfcError;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::sync::GILOnceCell;
use pyo3::types::PyType;

/// The module `ppfc_rs.errors`, looked up once when the extension is imported, so that raising
/// never imports (an import can fail, e.g. at the recursion limit, and must not abort).
static ERRORS: GILOnceCell<Py<PyModule>> = GILOnceCell::new();

/// Looks up `ppfc_rs.errors` (called by the module's initialisation).
pub fn register(py: Python<'_>) -> PyResult<()> {
    let module = py.import("ppfc_rs.errors")?;
    let _ = ERRORS.set(py, module.unbind());
    Ok(())
}

/// An exception of the class `ppfc_rs.errors.<name>` with `message` (a `RuntimeError` with the
/// same message should the class be missing).
fn raise(name: &str, message: String) -> PyErr {
    Python::with_gil(|py| {
        let class = ERRORS
            .get(py)
            .and_then(|module| module.bind(py).getattr(name).ok())
            .and_then(|class| class.downcast_into::<PyType>().ok());
        match class {
            Some(class) => PyErr::from_type(class, message),
            None => PyRuntimeError::new_err(message),
        }
    })
}

/// A framework error as a Python exception.
pub fn core_error(error: CoreError) -> PyErr {
    match error {
        CoreError::InvalidSetting { .. } => raise("ConfigError", error.to_string()),
        _ => raise("InvalidInput", error.to_string()),
    }
}

/// A PPFC error as a Python exception.
pub fn ppfc_error(error: PpfcError) -> PyErr {
    match error {
        PpfcError::Path(_) => raise("PathError", error.to_string()),
        PpfcError::Core(core) => core_error(core),
        PpfcError::Experiment(_) => raise("ExperimentError", error.to_string()),
        PpfcError::InvalidSetting {
            section: "robot", ..
        } => raise("RobotError", error.to_string()),
        PpfcError::InvalidParameter { field, .. } if field.starts_with("robot") => {
            raise("RobotError", error.to_string())
        }
        PpfcError::InvalidState { .. } => raise("InvalidInput", error.to_string()),
        _ => raise("ConfigError", error.to_string()),
    }
}

/// A path error as a Python exception.
pub fn path_error(error: ppfc::PathError) -> PyErr {
    raise("PathError", error.to_string())
}

/// A kinematics error as a Python exception.
pub fn robot_error(error: KinematicsError) -> PyErr {
    raise("RobotError", error.to_string())
}

/// A bench error as a Python exception.
pub fn bench_error(error: BenchError) -> PyErr {
    match error {
        BenchError::Ppfc(ppfc) => ppfc_error(ppfc),
        BenchError::Core(core) => core_error(core),
        BenchError::InvalidOption { .. } => raise("ConfigError", error.to_string()),
        _ => raise("ExperimentError", error.to_string()),
    }
}

/// An invalid scenario or setting found by the bindings (the message names it).
pub fn config(message: String) -> PyErr {
    raise("ConfigError", message)
}

/// Bad input found by the bindings themselves (`what` names the argument).
pub fn invalid(what: &str, reason: impl std::fmt::Display) -> PyErr {
    raise("InvalidInput", format!("{what}: {reason}"))
}

/// An argument or callback result of the wrong type (`what` names it): `InvalidType`, an
/// `InvalidInput` that is also a `TypeError`.
pub fn invalid_type(what: &str, reason: impl std::fmt::Display) -> PyErr {
    raise("InvalidType", format!("{what}: {reason}"))
}

/// The error of converting the argument `what` to an array (`expected`, e.g. "a 1-D float
/// array"): entries that are not numbers give `InvalidType`, any other failure `InvalidInput`.
pub fn array_error(what: &str, expected: &str, error: &PyErr) -> PyErr {
    Python::with_gil(|py| {
        if error.is_instance_of::<pyo3::exceptions::PyTypeError>(py) {
            invalid_type(what, format!("not {expected}: {}", error.value(py)))
        } else {
            invalid(what, format!("not {expected} ({error})"))
        }
    })
}
