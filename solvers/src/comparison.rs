//! Records of one comparison: a vector component or matrix entry against its difference
//! quotient, or the two sides of an identity.

use std::fmt;

/// Error over tolerance, with a NaN error counting as infinitely far out.
pub(crate) fn ratio(error: f64, tolerance: f64) -> f64 {
    if error.is_nan() {
        f64::INFINITY
    } else if tolerance > 0.0 {
        error / tolerance
    } else if error == 0.0 {
        0.0
    } else {
        f64::INFINITY
    }
}

/// One gradient component compared with its difference quotient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComponentError {
    /// Index `i` of the component.
    pub index: usize,
    /// The analytic value.
    pub analytic: f64,
    /// The difference quotient.
    pub numeric: f64,
    /// `|analytic − numeric|`.
    pub error: f64,
    /// The tolerance the error was held to.
    pub tolerance: f64,
    /// `error / tolerance` (above 1 fails; ∞ for a NaN).
    pub ratio: f64,
}

impl fmt::Display for ComponentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "component {}: analytic {:e}, numeric {:e}, error {:.3e} = {:.3e} × tolerance {:.3e}",
            self.index, self.analytic, self.numeric, self.error, self.ratio, self.tolerance
        )
    }
}

/// The two sides of an identity that should hold up to rounding, at one index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Discrepancy {
    /// Index of the component (0 for a scalar identity).
    pub index: usize,
    /// The side under test (e.g. the sum of the term gradients).
    pub value: f64,
    /// The side it must equal (e.g. the total gradient).
    pub reference: f64,
    /// `|value − reference|`.
    pub error: f64,
    /// The tolerance the error was held to.
    pub tolerance: f64,
    /// `error / tolerance` (above 1 fails; ∞ for a NaN).
    pub ratio: f64,
}

impl Discrepancy {
    /// Compares `value` with `reference` within `tolerance`.
    pub(crate) fn new(index: usize, value: f64, reference: f64, tolerance: f64) -> Self {
        let error = (value - reference).abs();
        Self {
            index,
            value,
            reference,
            error,
            tolerance,
            ratio: ratio(error, tolerance),
        }
    }

    /// Whether the identity holds within its tolerance.
    pub fn passed(&self) -> bool {
        self.ratio <= 1.0
    }
}

impl fmt::Display for Discrepancy {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "[{}]: {:e} vs {:e}, error {:.3e} = {:.3e} × tolerance {:.3e}",
            self.index, self.value, self.reference, self.error, self.ratio, self.tolerance
        )
    }
}

/// One matrix entry compared with its difference quotient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EntryError {
    /// Row of the entry (the residual, or the gradient component).
    pub row: usize,
    /// Column of the entry (the component of µ differenced).
    pub column: usize,
    /// The analytic value.
    pub analytic: f64,
    /// The difference quotient.
    pub numeric: f64,
    /// `|analytic − numeric|`.
    pub error: f64,
    /// The tolerance the error was held to.
    pub tolerance: f64,
    /// `error / tolerance` (above 1 fails; ∞ for a NaN).
    pub ratio: f64,
}

impl EntryError {
    /// The entry of a column-major `rows`-row matrix that a flat component error refers to.
    pub(crate) fn from_flat(error: ComponentError, rows: usize) -> Self {
        let rows = rows.max(1);
        Self {
            row: error.index % rows,
            column: error.index / rows,
            analytic: error.analytic,
            numeric: error.numeric,
            error: error.error,
            tolerance: error.tolerance,
            ratio: error.ratio,
        }
    }
}

impl fmt::Display for EntryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "entry ({}, {}): analytic {:e}, numeric {:e}, error {:.3e} = {:.3e} × tolerance {:.3e}",
            self.row,
            self.column,
            self.analytic,
            self.numeric,
            self.error,
            self.ratio,
            self.tolerance
        )
    }
}
