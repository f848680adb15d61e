//! Typed errors of the framework's vocabulary.

use thiserror::Error;

/// A set-up mistake detected by mpc-core: dimensions, settings or constraint data that do not fit;
/// or a [`crate::RecedingHorizon`] that made no progress for too many cycles in a row.
///
/// What happens *during* a solve is reported as a [`crate::SolveStatus`], never as an error.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CoreError {
    /// A vector or matrix has the wrong size.
    #[error("dimension mismatch for {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was passed (e.g. "warm start", "bounds lower", "linear constraint matrix rows").
        what: &'static str,
        /// The size the problem or constraint set requires.
        expected: usize,
        /// The size that was given.
        found: usize,
    },
    /// A number that must be finite (or a non-NaN bound) is not.
    #[error("{what}[{index}] is not a valid number ({value})")]
    NonFinite {
        /// Which vector holds the bad value.
        what: &'static str,
        /// Index of the bad entry.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A lower bound exceeds its upper bound, so the constraint set is empty.
    #[error("{what}[{index}]: lower bound {lower} exceeds upper bound {upper}")]
    EmptyInterval {
        /// Which pair of bounds ("bounds" or "linear constraints").
        what: &'static str,
        /// Index of the bad pair.
        index: usize,
        /// The lower bound.
        lower: f64,
        /// The upper bound.
        upper: f64,
    },
    /// A setting is out of its valid range.
    #[error("invalid setting `{field}`: {reason}")]
    InvalidSetting {
        /// Name of the field.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A discrete mode value is not valid for the problem.
    #[error("mode {index} has invalid value {value}: {reason}")]
    InvalidMode {
        /// Position of the mode in the assignment.
        index: usize,
        /// The rejected value.
        value: usize,
        /// Why it is rejected.
        reason: String,
    },
    /// The receding-horizon runner made no progress for `cycles` cycles in a row: each fell back
    /// to the shifted previous solution or applied a solve that took no iteration
    /// ([`crate::RecedingHorizon::with_idle_limit`]).
    #[error(
        "no progress for {cycles} control cycles in a row (each fell back or its solve took no \
         iteration; the last ended `{status}`): the problem may have no feasible point from this \
         state, or the per-cycle budget is too small for one iteration"
    )]
    NoProgress {
        /// Consecutive cycles without progress.
        cycles: usize,
        /// The status of the last of them.
        status: crate::SolveStatus,
    },
}
