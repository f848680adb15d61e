//! Errors of the benchmark harness.

use std::path::PathBuf;

use thiserror::Error;

use ppfc::PpfcError;

/// Why a benchmark run could not be set up or its report not written.
///
/// Solver failures during a benchmark are not errors: they are counted in the report (a solve
/// that does not converge still has a time, a cost and a violation).
#[derive(Debug, Error)]
pub enum BenchError {
    /// An option is out of range (named, with the reason).
    #[error("invalid benchmark option `{option}`: {reason}")]
    InvalidOption {
        /// The option's name as on the command line.
        option: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The closed-loop run that records the states produced no usable state.
    #[error("the closed-loop recording produced {cycles} cycle(s); at least 2 are needed")]
    TooFewCycles {
        /// Cycles recorded.
        cycles: usize,
    },
    /// Setting up the scenario, the problem or the controller failed.
    #[error(transparent)]
    Ppfc(#[from] PpfcError),
    /// A framework error (dimensions, settings).
    #[error(transparent)]
    Core(#[from] mpc_core::CoreError),
    /// The report could not be serialised.
    #[error("cannot serialise the benchmark report: {0}")]
    Json(#[from] serde_json::Error),
    /// The report could not be written.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}
