//! Typed errors: every variant names the field that is wrong.

use mpc_core::CoreError;
use thiserror::Error;

/// A mistake in a [`crate::ReachConfig`] or in data passed between solves.
///
/// Field names are written as in the configuration (`"dt"`, `"weights.goal"`,
/// `"limits.position"`, `"goals[2]"`), so a message points straight at the bad entry.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ReachError {
    /// `link_lengths` is empty: the arm needs at least one link.
    #[error("`link_lengths` is empty: the arm needs at least one link")]
    NoLinks,
    /// A link length is zero or negative.
    #[error("`link_lengths[{index}]` is {value} m: link lengths must be > 0")]
    NonPositiveLinkLength {
        /// Index of the link (0 at the base).
        index: usize,
        /// The rejected length (m).
        value: f64,
    },
    /// `horizon` is 0: the prediction needs at least one step.
    #[error("`horizon` is 0: the prediction needs at least one step")]
    ZeroHorizon,
    /// The sampling period is zero or negative.
    #[error("`dt` is {value} s: the sampling period must be > 0")]
    NonPositiveDt {
        /// The rejected period (s).
        value: f64,
    },
    /// A cost weight is negative.
    #[error("`{field}` is {value}: weights must be ≥ 0")]
    NegativeWeight {
        /// `"weights.goal"`, `"weights.velocity"` or `"weights.input"`.
        field: &'static str,
        /// The rejected weight.
        value: f64,
    },
    /// A number that must be finite is NaN or infinite (limits may be infinite, never NaN).
    #[error("`{field}` is not a finite number ({value})")]
    NonFinite {
        /// The bad entry, with its index (e.g. `"goals[1]"`, `"state velocity[0]"`).
        field: String,
        /// The rejected value.
        value: f64,
    },
    /// `goals` is empty: the arm needs at least one goal to reach for.
    #[error("`goals` is empty: at least one goal is needed")]
    NoGoals,
    /// A per-joint vector does not have one entry per joint.
    #[error("`{field}` has {found} entries, expected {expected} (one per joint)")]
    WrongLength {
        /// The vector (e.g. `"limits.velocity_max"`, `"state position"`).
        field: &'static str,
        /// The number of joints.
        expected: usize,
        /// The length that was given.
        found: usize,
    },
    /// A limit interval is empty: its lower end exceeds its upper end.
    ///
    /// Symmetric limits `|x| ≤ max` are reported as the interval `[−max, max]`, so a negative
    /// `max` shows up here too.
    #[error("`{field}` of joint {joint}: lower limit {lower} exceeds upper limit {upper}")]
    EmptyLimit {
        /// `"limits.position"`, `"limits.velocity_max"` or `"limits.input_max"`.
        field: &'static str,
        /// Index of the joint.
        joint: usize,
        /// Lower end of the interval.
        lower: f64,
        /// Upper end of the interval.
        upper: f64,
    },
    /// An error from mpc-core (e.g. an invalid mode assignment).
    #[error(transparent)]
    Core(#[from] CoreError),
}
