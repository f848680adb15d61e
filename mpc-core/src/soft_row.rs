//! A constraint row declared soft: its violation is allowed and priced in the cost.

use crate::{ConstraintKind, CoreError};

/// One constraint row made soft: instead of `l ≤ v(µ) ≤ u` the problem pays
/// `ρ s + ½ w s²` for a slack `s ≥ 0` with `l − s ≤ v(µ) ≤ u + s` ([`crate::Softened`]).
///
/// `kind` and `index` name the row as a [`crate::ConstraintRow`] does: a bound of µ (both sides
/// of `loᵢ ≤ µᵢ ≤ hiᵢ`), a linear row of [`crate::LinearConstraints`] or a row of
/// [`crate::NonlinearConstraints`]. The ℓ1 weight `ρ` makes the penalty exact: once `ρ` exceeds
/// the magnitude of the hard problem's multiplier of the row, a solution that can satisfy the
/// row does (s = 0); the quadratic weight `w` adds curvature, so the slack is smooth in the data
/// when the row cannot be satisfied. Weights are in cost units per unit of the row's value.
///
/// # Example
/// ```
/// use mpc_core::{ConstraintKind, SoftRow};
/// let row = SoftRow::linear(3, 1e3).with_quadratic(10.0);
/// assert_eq!((row.kind, row.index, row.l1_weight, row.quadratic_weight), (ConstraintKind::Linear, 3, 1e3, 10.0));
/// assert_eq!(row.penalty(0.5), 1e3 * 0.5 + 0.5 * 10.0 * 0.25);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoftRow {
    /// Which kind of constraint the row is.
    pub kind: ConstraintKind,
    /// Its index among the constraints of that kind.
    pub index: usize,
    /// `ρ ≥ 0`: the exact ℓ1 weight of the slack.
    pub l1_weight: f64,
    /// `w ≥ 0`: the quadratic weight of the slack.
    pub quadratic_weight: f64,
}

impl SoftRow {
    /// The bound `loᵢ ≤ µᵢ ≤ hiᵢ` of variable `index`, soft with ℓ1 weight `l1_weight`.
    pub fn bound(index: usize, l1_weight: f64) -> Self {
        Self::new(ConstraintKind::Bound, index, l1_weight)
    }

    /// Linear row `index`, soft with ℓ1 weight `l1_weight`.
    pub fn linear(index: usize, l1_weight: f64) -> Self {
        Self::new(ConstraintKind::Linear, index, l1_weight)
    }

    /// Nonlinear row `index`, soft with ℓ1 weight `l1_weight`.
    pub fn nonlinear(index: usize, l1_weight: f64) -> Self {
        Self::new(ConstraintKind::Nonlinear, index, l1_weight)
    }

    /// Row `index` of `kind`, soft with ℓ1 weight `l1_weight` and no quadratic weight.
    pub fn new(kind: ConstraintKind, index: usize, l1_weight: f64) -> Self {
        Self {
            kind,
            index,
            l1_weight,
            quadratic_weight: 0.0,
        }
    }

    /// The same row with quadratic weight `quadratic_weight`.
    pub fn with_quadratic(mut self, quadratic_weight: f64) -> Self {
        self.quadratic_weight = quadratic_weight;
        self
    }

    /// The penalty `ρ s + ½ w s²` of slack `s`.
    pub fn penalty(&self, slack: f64) -> f64 {
        self.l1_weight * slack + 0.5 * self.quadratic_weight * slack * slack
    }

    /// The penalty's derivative `ρ + w s`.
    pub fn penalty_slope(&self, slack: f64) -> f64 {
        self.l1_weight + self.quadratic_weight * slack
    }

    /// Checks the weights: finite, non-negative, not both zero.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] naming the row.
    pub fn validate(&self) -> Result<(), CoreError> {
        let weights = [self.l1_weight, self.quadratic_weight];
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) || weights == [0.0, 0.0] {
            return Err(CoreError::InvalidSetting {
                field: "soft row weights",
                reason: format!(
                    "{}: the ℓ1 weight {} and the quadratic weight {} must be finite and \
                     non-negative, and not both zero",
                    self.describe(),
                    self.l1_weight,
                    self.quadratic_weight
                ),
            });
        }
        Ok(())
    }

    /// The row as a phrase ("linear row 3").
    pub(crate) fn describe(&self) -> String {
        let kind = match self.kind {
            ConstraintKind::Bound => "bound",
            ConstraintKind::Linear => "linear row",
            ConstraintKind::Nonlinear => "nonlinear row",
        };
        format!("{kind} {}", self.index)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_are_checked_and_the_row_named() {
        assert!(SoftRow::bound(0, 1.0).validate().is_ok());
        assert!(SoftRow::bound(0, 0.0)
            .with_quadratic(2.0)
            .validate()
            .is_ok());
        for bad in [
            SoftRow::nonlinear(4, 0.0),
            SoftRow::nonlinear(4, -1.0),
            SoftRow::nonlinear(4, f64::NAN),
            SoftRow::nonlinear(4, 1.0).with_quadratic(f64::INFINITY),
        ] {
            let error = bad.validate().unwrap_err().to_string();
            assert!(error.contains("nonlinear row 4"), "{error}");
        }
    }

    #[test]
    fn the_slope_is_the_derivative_of_the_penalty() {
        let row = SoftRow::linear(0, 3.0).with_quadratic(5.0);
        let (s, h) = (0.7, 1e-6);
        let central = (row.penalty(s + h) - row.penalty(s - h)) / (2.0 * h);
        assert!((central - row.penalty_slope(s)).abs() < 1e-8);
    }
}
