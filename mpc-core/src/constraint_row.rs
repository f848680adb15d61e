//! Which constraint a report or a check names.

use std::fmt;

use crate::Problem;

/// The kind of constraint a row index counts in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ConstraintKind {
    /// A bound `loᵢ ≤ µᵢ ≤ hiᵢ` (index i of µ).
    Bound,
    /// A linear row `lᵢ ≤ (Aµ + c)ᵢ ≤ uᵢ` of [`crate::LinearConstraints`].
    Linear,
    /// A row `lᵢ ≤ gᵢ(µ) ≤ uᵢ` of [`crate::NonlinearConstraints`].
    Nonlinear,
}

/// One constraint row and how far a point violates it.
///
/// # Example
/// ```
/// use mpc_core::{ConstraintKind, ConstraintRow};
/// let row = ConstraintRow { kind: ConstraintKind::Nonlinear, index: 2, violation: 0.5 };
/// assert_eq!(row.to_string(), "nonlinear row 2 (violated by 5.000e-1)");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintRow {
    /// Which kind of constraint.
    pub kind: ConstraintKind,
    /// Its index among the constraints of that kind.
    pub index: usize,
    /// The violation `max(l − v, v − u, 0)` of its value `v` (∞ for a NaN value).
    pub violation: f64,
}

impl ConstraintRow {
    /// The name `problem` gave this row, if any: a nonlinear row's
    /// [`crate::NonlinearConstraints::row_name`] (bounds and linear rows are named by their
    /// index).
    ///
    /// # Example
    /// ```
    /// use mpc_core::{ConstraintKind, ConstraintRow, Constraints, Problem};
    /// # struct Free(Constraints);
    /// # impl Problem for Free {
    /// #     type Workspace = ();
    /// #     fn dimension(&self) -> usize { 1 }
    /// #     fn workspace(&self) {}
    /// #     fn constraints(&self) -> &Constraints { &self.0 }
    /// #     fn cost(&self, _: &mut (), _: &[f64]) -> f64 { 0.0 }
    /// #     fn cost_gradient(&self, _: &mut (), _: &[f64], g: &mut [f64]) -> f64 { g.fill(0.0); 0.0 }
    /// # }
    /// let row = ConstraintRow { kind: ConstraintKind::Bound, index: 0, violation: 1.0 };
    /// assert_eq!(row.name(&Free(Constraints::unconstrained(1))), None);
    /// ```
    pub fn name<'p, P: Problem + ?Sized>(&self, problem: &'p P) -> Option<&'p str> {
        match self.kind {
            ConstraintKind::Nonlinear => problem.nonlinear_constraints()?.row_name(self.index),
            ConstraintKind::Bound | ConstraintKind::Linear => None,
        }
    }
}

impl fmt::Display for ConstraintRow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let kind = match self.kind {
            ConstraintKind::Bound => "bound",
            ConstraintKind::Linear => "linear row",
            ConstraintKind::Nonlinear => "nonlinear row",
        };
        write!(
            f,
            "{kind} {} (violated by {:.3e})",
            self.index, self.violation
        )
    }
}
