//! The nonlinear-constraints capability: `l ≤ g(µ) ≤ u` with its Jacobian.

use crate::{interval_violation, DenseMatrix, JacobianPattern};

/// Nonlinear two-sided constraints `l ≤ g(µ) ≤ u`, `g: Rᵐ → Rᵖ`.
///
/// Rows with `l = u` are equalities; an infinite side is free. Bounds on µ and linear rows stay in
/// [`crate::Constraints`]: a row that is linear in µ belongs there (solvers keep linear rows exact
/// and every iterate feasible for them), not here.
///
/// The values and the Jacobian are written into caller-provided buffers. A problem whose
/// constraints share work with its cost (the kinematics of one prediction, say) may also offer
/// [`NonlinearConstraints::cost_gradient_values_jacobian`], which solvers call instead of two
/// separate evaluations.
///
/// # Allocation
/// No method may allocate; scratch space belongs in the problem's workspace.
///
/// # Example
/// ```
/// use mpc_core::{DenseMatrix, NonlinearConstraints};
///
/// /// The unit disc `µ₀² + µ₁² ≤ 1`.
/// struct Disc { lower: [f64; 1], upper: [f64; 1] }
///
/// impl NonlinearConstraints for Disc {
///     type Workspace = ();
///     fn constraint_count(&self) -> usize { 1 }
///     fn lower(&self) -> &[f64] { &self.lower }
///     fn upper(&self) -> &[f64] { &self.upper }
///     fn values(&self, _: &mut (), mu: &[f64], values: &mut [f64]) {
///         values[0] = mu[0] * mu[0] + mu[1] * mu[1];
///     }
///     fn values_jacobian(&self, w: &mut (), mu: &[f64], values: &mut [f64], jacobian: &mut DenseMatrix) {
///         self.values(w, mu, values);
///         jacobian.set(0, 0, 2.0 * mu[0]);
///         jacobian.set(0, 1, 2.0 * mu[1]);
///     }
/// }
///
/// let disc = Disc { lower: [f64::NEG_INFINITY], upper: [1.0] };
/// let (mut values, mut jacobian) = ([0.0], DenseMatrix::zeros(1, 2));
/// disc.values_jacobian(&mut (), &[1.0, 1.0], &mut values, &mut jacobian);
/// assert_eq!((values[0], jacobian.get(0, 1)), (2.0, 2.0));
/// assert_eq!(disc.max_violation(&values), 1.0);
/// ```
pub trait NonlinearConstraints {
    /// The problem's workspace type.
    type Workspace;

    /// Number of rows `p`.
    fn constraint_count(&self) -> usize;

    /// The lower sides `l` (`p` entries; `-∞` leaves a row's lower side free).
    fn lower(&self) -> &[f64];

    /// The upper sides `u` (`p` entries; `+∞` leaves a row's upper side free).
    fn upper(&self) -> &[f64];

    /// A name for row `row` (e.g. `"tilt cone, step 3"`), used when a report or a check names a
    /// row; `None` (the default) lets the caller name it by its index.
    fn row_name(&self, row: usize) -> Option<&str> {
        let _ = row;
        None
    }

    /// Writes `g(µ)` into `values` (`p` entries).
    fn values(&self, workspace: &mut Self::Workspace, mu: &[f64], values: &mut [f64]);

    /// Writes `g(µ)` into `values` and the dense Jacobian `∂g/∂µ` (p × m, every entry written)
    /// into `jacobian`.
    fn values_jacobian(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        values: &mut [f64],
        jacobian: &mut DenseMatrix,
    );

    /// The structural nonzeros of each row of `∂g/∂µ`, when the problem offers the sparse-row
    /// form (long horizons, where each row touches few variables). Default `None`.
    fn jacobian_pattern(&self) -> Option<&JacobianPattern> {
        None
    }

    /// Writes `g(µ)` into `values` and the Jacobian's entries at the positions of
    /// [`NonlinearConstraints::jacobian_pattern`] (row by row, in the pattern's order) into
    /// `jacobian_values`. Returns `false` (the default, writing nothing) when the sparse-row form
    /// is not offered.
    fn values_sparse_jacobian(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        values: &mut [f64],
        jacobian_values: &mut [f64],
    ) -> bool {
        let _ = (workspace, mu, values, jacobian_values);
        false
    }

    /// Adds `Σᵢ wᵢ ∇²gᵢ(µ)` (m × m, both triangles) to `hessian`, for the Hessian of the
    /// Lagrangian. Returns `false` (the default, adding nothing) when the constraints' curvature
    /// is not offered; solvers then approximate it.
    fn add_weighted_hessian(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        weights: &[f64],
        hessian: &mut DenseMatrix,
    ) -> bool {
        let _ = (workspace, mu, weights, hessian);
        false
    }

    /// The cost `f(µ)`, its gradient (into `gradient`), `g(µ)` and `∂g/∂µ` in one pass, when the
    /// problem evaluates them together; `None` (the default, writing nothing) makes a solver
    /// call [`crate::Problem::cost_gradient`] and [`NonlinearConstraints::values_jacobian`].
    fn cost_gradient_values_jacobian(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
        values: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) -> Option<f64> {
        let _ = (workspace, mu, gradient, values, jacobian);
        None
    }

    /// Largest violation `max(l − g, g − u, 0)` over the rows of the values `g` (a NaN value
    /// counts as an infinite violation).
    fn max_violation(&self, values: &[f64]) -> f64 {
        values
            .iter()
            .zip(self.lower().iter().zip(self.upper()))
            .map(|(&g, (&l, &u))| interval_violation(g, l, u))
            .fold(0.0, f64::max)
    }
}
