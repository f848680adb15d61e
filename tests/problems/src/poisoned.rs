//! A one-variable problem whose cost or gradient turns NaN, for the solvers' failure paths.

use mpc_core::{Constraints, Problem};

/// A cost that is NaN everywhere, or whose gradient turns NaN for `µ₀ > 0.5`.
pub struct Poisoned {
    /// The bounds and linear rows (one variable).
    pub constraints: Constraints,
    /// Whether the cost is NaN everywhere (else only the gradient, for `µ₀ > 0.5`).
    pub everywhere: bool,
}

impl Problem for Poisoned {
    type Workspace = ();
    fn dimension(&self) -> usize {
        1
    }
    fn workspace(&self) {}
    fn constraints(&self) -> &Constraints {
        &self.constraints
    }
    fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
        if self.everywhere {
            f64::NAN
        } else {
            (mu[0] - 2.0).powi(2)
        }
    }
    fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
        gradient[0] = if mu[0] > 0.5 {
            f64::NAN
        } else {
            2.0 * (mu[0] - 2.0)
        };
        self.cost(ws, mu)
    }
}
