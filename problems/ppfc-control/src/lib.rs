//! # ppfc-control
//!
//! The overall control scheme of Fig. 4 of the decoupled PPFC, on top of its OCP
//! ([`ppfc_ocp`]): what a robot integrator deploys.
//!
//! - [`PpfcController`]: one control cycle from a measured joint state: block (a), the OCP
//!   solved on `mpc_core::RecedingHorizon`; the decoupling of the translation along the tool axis
//!   ([`normal_translation`], [`remove_normal_translation`]); block (d), an
//!   [`ExternalController`] such as the [`LayerHeightController`]; the [`LimitStage`] that keeps
//!   every command within the velocity, acceleration and jerk limits; the [`MeasurementGuard`]
//!   and [`ReadingGate`] on the inputs; the [`SkinGuard`], a velocity barrier on a
//!   [`SkinModel`] that keeps the nozzle off the skin;
//! - [`StopRule`]: when a run must stop (path lost, stall, limits).
//!
//! The simulated experiment, reports and the CLI are in `ppfc`, which re-exports this crate.
//!
//! Units: SI (m, rad, s); every vector is in the robot's base frame.

#![warn(missing_docs)]

mod controller;
mod decoupling;
mod external_controller;
mod limit_stage;
mod measurement_guard;
mod reading_gate;
mod skin_guard;
mod stop_rule;

pub use controller::{ControllerSettings, PpfcController, StepReport};
pub use decoupling::{
    normal_translation, pseudo_inverse_apply, remove_normal_translation, tool_linear_velocity,
};
pub use external_controller::{ExternalController, LayerHeightController};
pub use limit_stage::{LimitAction, LimitStage};
pub use measurement_guard::{
    Implausible, MeasurementGuard, MeasurementGuardSettings, MAX_CONTINUOUS_ANGLE,
};
pub use reading_gate::{GateDecision, ReadingGate, ReadingGateSettings};
pub use skin_guard::{SkinGuard, SkinModel};
pub use stop_rule::{ProgressMonitor, StopReason, StopRule};
