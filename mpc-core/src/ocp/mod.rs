//! The stage-wise optimal control layer: a problem written stage by stage ([`OcpModel`]:
//! dynamics, Gauss-Newton stage residuals, path constraints, bounds) becomes a [`crate::Problem`]
//! over the input sequence by single shooting ([`ShootingProblem`]), with the rollout, the
//! adjoint gradient, the Gauss-Newton residual Jacobian and the constraint Jacobian built by the
//! framework. [`Rk4`] turns continuous dynamics `ẋ = F(x, u)` into a discrete stage map with its
//! sensitivities. With the `autodiff` feature, `GenericOcp` stage functions written once,
//! generic over the scalar, are differentiated by dual numbers (`Automatic`).

#[cfg(feature = "autodiff")]
mod automatic;
mod continuous_dynamics;
mod jacobian_target;
mod matrix_product;
mod ocp_model;
mod rk4;
mod shooting;
mod shooting_workspace;
mod stage_modes;

#[cfg(feature = "autodiff")]
pub use automatic::{Automatic, AutomaticWorkspace, GenericOcp, Scalar};
pub use continuous_dynamics::ContinuousDynamics;
pub use ocp_model::{OcpDimensions, OcpModel, StageJacobians};
pub use rk4::Rk4;
pub use shooting::ShootingProblem;
pub use shooting_workspace::ShootingWorkspace;
pub use stage_modes::StageModes;
