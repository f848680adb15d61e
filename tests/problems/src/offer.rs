//! Which capabilities a test problem offers beside its cost and gradient.

/// The derivative capabilities a test problem offers, so that one problem exercises each
/// curvature source of the solvers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Offer {
    /// The gradient only: the solvers use damped BFGS.
    Gradient,
    /// [`mpc_core::Problem::curvature`] with the exact Hessian.
    ExactHessian,
    /// [`mpc_core::Problem::gauss_newton`] with the residuals of a sum-of-squares cost.
    GaussNewton,
}
