//! Continuous-time dynamics `ẋ = F(x, u)`, for an integrator to discretise.

use crate::ocp::StageJacobians;

/// Continuous dynamics `ẋ = F(x, u)` with `∂F/∂x` and `∂F/∂u`, time-invariant; an
/// [`crate::ocp::Rk4`] step turns them into the stage map of an [`crate::ocp::OcpModel`].
pub trait ContinuousDynamics {
    /// Writes `F(x, u)` into `derivative` and, when asked, `∂F/∂x` (nx × nx) and `∂F/∂u`
    /// (nx × nu).
    fn derivative(
        &self,
        state: &[f64],
        input: &[f64],
        derivative: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    );
}
