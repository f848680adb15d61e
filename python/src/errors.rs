//! The conversion of every Rust error type to the Python exceptions of `ppfc_rs.errors` (a
//! hierarchy written in Python, so that bad input is also a `ValueError`), with the Rust error's
//! message unchanged.

use mpc_benches::bench::BenchError;
use mpc_core::CoreError;
use mpc_kinematics::KinematicsError;
use ppfc::PpfcError;
use pyo3::import_exception;
use pyo3::prelude::*;

import_exception!(ppfc_rs.errors, Error);
import_exception!(ppfc_rs.errors, InvalidInput);
import_exception!(ppfc_rs.errors, ConfigError);
import_exception!(ppfc_rs.errors, PathError);
import_exception!(ppfc_rs.errors, RobotError);
import_exception!(ppfc_rs.errors, ExperimentError);

/// A message for an exception of class `E`.
fn raise<E: pyo3::PyTypeInfo>(message: String) -> PyErr {
    PyErr::new::<E, _>(message)
}

/// A framework error as a Python exception.
pub fn core_error(error: CoreError) -> PyErr {
    match error {
        CoreError::InvalidSetting { .. } => raise::<ConfigError>(error.to_string()),
        _ => raise::<InvalidInput>(error.to_string()),
    }
}

/// A PPFC error as a Python exception.
pub fn ppfc_error(error: PpfcError) -> PyErr {
    match error {
        PpfcError::Path(_) => raise::<PathError>(error.to_string()),
        PpfcError::Core(core) => core_error(core),
        PpfcError::Experiment(_) => raise::<ExperimentError>(error.to_string()),
        PpfcError::InvalidParameter { field, .. } if field.starts_with("robot") => {
            raise::<RobotError>(error.to_string())
        }
        PpfcError::InvalidState { .. } => raise::<InvalidInput>(error.to_string()),
        _ => raise::<ConfigError>(error.to_string()),
    }
}

/// A path error as a Python exception.
pub fn path_error(error: ppfc::PathError) -> PyErr {
    raise::<PathError>(error.to_string())
}

/// A kinematics error as a Python exception.
pub fn robot_error(error: KinematicsError) -> PyErr {
    raise::<RobotError>(error.to_string())
}

/// A bench error as a Python exception.
pub fn bench_error(error: BenchError) -> PyErr {
    match error {
        BenchError::Ppfc(ppfc) => ppfc_error(ppfc),
        BenchError::Core(core) => core_error(core),
        BenchError::InvalidOption { .. } => raise::<ConfigError>(error.to_string()),
        _ => raise::<ExperimentError>(error.to_string()),
    }
}

/// An invalid scenario or setting found by the bindings (the message names it).
pub fn config(message: String) -> PyErr {
    raise::<ConfigError>(message)
}

/// Bad input found by the bindings themselves (`what` names the argument).
pub fn invalid(what: &str, reason: impl std::fmt::Display) -> PyErr {
    raise::<InvalidInput>(format!("{what}: {reason}"))
}
