//! Range checks with uniform messages ("must be in [lo, hi] unit, got value"), shared by every
//! validated setting of the PPFC crates.

use std::ops::RangeInclusive;

use crate::error::PpfcError;

/// A value for a message: plain between 1e-4 and 1e6 in magnitude (and 0), otherwise in
/// scientific notation (`1e9`, `1e-15`), `NaN` and `inf` as such.
pub fn shown(value: f64) -> String {
    if value == 0.0 || !value.is_finite() || (1e-4..1e6).contains(&value.abs()) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// A unit for a message: empty, or the unit after a space.
fn spaced(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// `Ok` when `value` lies in the closed range [lo, hi] (NaN never does); otherwise the error
/// `error` makes of "must be in [lo, hi] unit, got value".
pub fn within<E>(
    value: f64,
    (lo, hi): (f64, f64),
    unit: &str,
    error: impl FnOnce(String) -> E,
) -> Result<(), E> {
    if (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(error(format!(
            "must be in [{}, {}]{}, got {}",
            shown(lo),
            shown(hi),
            spaced(unit),
            shown(value)
        )))
    }
}

/// `Ok` when `value` lies in the half-open range (lo, hi] (NaN never does); otherwise the error
/// `error` makes of "must be in (lo, hi] unit, got value".
pub fn above<E>(
    value: f64,
    (lo, hi): (f64, f64),
    unit: &str,
    error: impl FnOnce(String) -> E,
) -> Result<(), E> {
    if value > lo && value <= hi {
        Ok(())
    } else {
        Err(error(format!(
            "must be in ({}, {}]{}, got {}",
            shown(lo),
            shown(hi),
            spaced(unit),
            shown(value)
        )))
    }
}

/// `Ok` when the count `value` lies in `range`; otherwise the error `error` makes of
/// "must be in lo..=hi unit, got value".
pub fn count_within<E>(
    value: usize,
    range: RangeInclusive<usize>,
    unit: &str,
    error: impl FnOnce(String) -> E,
) -> Result<(), E> {
    if range.contains(&value) {
        Ok(())
    } else {
        Err(error(format!(
            "must be in {}..={}{}, got {value}",
            range.start(),
            range.end(),
            spaced(unit)
        )))
    }
}

/// The [`PpfcError::InvalidSetting`] of `[section] key` with a given reason (no file).
pub fn setting(section: &'static str, key: &'static str) -> impl FnOnce(String) -> PpfcError {
    move |reason| PpfcError::InvalidSetting {
        file: None,
        section,
        key,
        reason,
    }
}
