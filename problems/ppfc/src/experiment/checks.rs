//! Shorthands for the experiment's [`ExperimentError`]s.

use super::ExperimentError;

/// Shorthand for [`ExperimentError::InvalidParameter`].
pub(crate) fn invalid(
    section: &'static str,
    field: &'static str,
    reason: String,
) -> ExperimentError {
    ExperimentError::InvalidParameter {
        section,
        field,
        reason,
    }
}

/// Checks that every entry of `values` is finite.
pub(crate) fn check_finite(
    section: &'static str,
    field: &'static str,
    values: &[f64],
) -> Result<(), ExperimentError> {
    match values.iter().find(|v| !v.is_finite()) {
        None => Ok(()),
        Some(bad) => Err(invalid(
            section,
            field,
            format!("must be finite, got {bad}"),
        )),
    }
}
