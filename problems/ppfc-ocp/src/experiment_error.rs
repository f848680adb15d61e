//! Typed errors of the simulated experiment (in `ppfc`), defined here so that [`crate::PpfcError`],
//! the one error type of the PPFC crates, can carry them.

use thiserror::Error;

use crate::error::PathError;

/// What is wrong with an experiment parameter or input of the simulated bioprinting experiment.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ExperimentError {
    /// A configuration field is out of range.
    #[error("invalid {section} parameter `{field}`: {reason}")]
    InvalidParameter {
        /// The configuration the field belongs to (`surface`, `raster`, `calibration`, …).
        section: &'static str,
        /// The field's name, as in the configuration file.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// An input that needs at least one element is empty.
    #[error("`{which}` is empty")]
    Empty {
        /// Which input (`source`, `target`, `values`, …).
        which: &'static str,
    },
    /// An input contains a NaN or infinite value.
    #[error("`{which}`: element {index} is not finite")]
    NonFinite {
        /// Which input.
        which: &'static str,
        /// Index of the offending element (0-based).
        index: usize,
    },
    /// A slice that must be sorted in ascending order is not.
    #[error("`{which}` is not sorted in ascending order at element {index}")]
    NotSorted {
        /// Which input.
        which: &'static str,
        /// Index of the first element smaller than its predecessor.
        index: usize,
    },
    /// Fewer elements than needed.
    #[error("`{which}` needs at least {needed} elements, got {found}")]
    TooFew {
        /// Which input.
        which: &'static str,
        /// Minimum count.
        needed: usize,
        /// Count given.
        found: usize,
    },
    /// The singular value decomposition of a rigid fit did not converge.
    #[error("the SVD of the 3 × 3 cross-covariance matrix did not converge")]
    SvdFailed,
    /// A generated or transformed path is not a valid desired path.
    #[error(transparent)]
    Path(#[from] PathError),
}
