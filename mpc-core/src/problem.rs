//! The required problem trait: a nonlinear program in a decision vector µ ∈ Rᵐ.

use crate::{Constraints, CostTerms, Curvature, GaussNewton, NonlinearConstraints, StageStructure};

/// A nonlinear program `min f(µ)` subject to [`Constraints`], with an analytic gradient.
///
/// A problem is an immutable description used through `&self` during a solve; everything that
/// changes per evaluation lives in [`Problem::Workspace`], created once by [`Problem::workspace`]
/// and passed `&mut`. Data that changes between solves (a measured state, frozen discrete modes)
/// is set through `&mut self` by the problem's own methods.
///
/// Optional capabilities are discovered at run time: [`Problem::gauss_newton`],
/// [`Problem::curvature`], [`Problem::cost_terms`], [`Problem::stage_structure`] and
/// [`Problem::nonlinear_constraints`] return `None` unless the problem offers them.
///
/// # Allocation
/// `cost` and `cost_gradient` must not allocate; `workspace` is where allocation happens.
///
/// # Example
/// ```
/// use mpc_core::{Constraints, Problem};
///
/// /// f(µ) = Σ (µᵢ − 1)², with 0 ≤ µ ≤ 0.5.
/// struct Shifted { constraints: Constraints }
///
/// impl Problem for Shifted {
///     type Workspace = ();
///     fn dimension(&self) -> usize { self.constraints.dimension() }
///     fn workspace(&self) -> Self::Workspace {}
///     fn constraints(&self) -> &Constraints { &self.constraints }
///     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
///         mu.iter().map(|m| (m - 1.0).powi(2)).sum()
///     }
///     fn cost_gradient(&self, ws: &mut (), mu: &[f64], gradient: &mut [f64]) -> f64 {
///         for (g, m) in gradient.iter_mut().zip(mu) { *g = 2.0 * (m - 1.0); }
///         self.cost(ws, mu)
///     }
/// }
///
/// let problem = Shifted { constraints: Constraints::with_bounds(vec![0.0; 2], vec![0.5; 2])? };
/// let mut gradient = [0.0; 2];
/// let f = problem.cost_gradient(&mut (), &[0.0, 0.5], &mut gradient);
/// assert_eq!((f, gradient), (1.25, [-2.0, -1.0]));
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
pub trait Problem {
    /// Per-evaluation scratch data, created once for a problem size.
    type Workspace;

    /// Number of decision variables `m`.
    fn dimension(&self) -> usize;

    /// Creates the workspace (the one place where a problem allocates).
    fn workspace(&self) -> Self::Workspace;

    /// The constraint set; it must have [`Problem::dimension`] entries.
    fn constraints(&self) -> &Constraints;

    /// The cost `f(µ)`.
    fn cost(&self, workspace: &mut Self::Workspace, mu: &[f64]) -> f64;

    /// The cost `f(µ)`, with its gradient `∇f(µ)` written into `gradient` (`m` entries).
    fn cost_gradient(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64;

    /// Gauss-Newton residuals, when the cost is `½‖r(µ)‖² + c`.
    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = Self::Workspace>> {
        None
    }

    /// A curvature matrix (exact Hessian or a positive semidefinite approximation).
    fn curvature(&self) -> Option<&dyn Curvature<Workspace = Self::Workspace>> {
        None
    }

    /// Access to the individual cost terms whose sum is the cost.
    fn cost_terms(&self) -> Option<&dyn CostTerms<Workspace = Self::Workspace>> {
        None
    }

    /// The stage structure of an optimal control problem, if the problem offers it.
    fn stage_structure(&self) -> Option<&dyn StageStructure<Workspace = Self::Workspace>> {
        None
    }

    /// Nonlinear constraints `l ≤ g(µ) ≤ u`, on top of [`Problem::constraints`].
    fn nonlinear_constraints(
        &self,
    ) -> Option<&dyn NonlinearConstraints<Workspace = Self::Workspace>> {
        None
    }
}
