//! The skin guard: a velocity barrier that keeps the nozzle from approaching the skin faster
//! than it can stop before it, whatever the OCP, the external controller or the path ask.

use mpc_kinematics::KinematicsWorkspace;
use nalgebra::Vector3;

use crate::decoupling::{normal_translation, tool_linear_velocity};
use crate::external_controller::LayerHeightController;

/// What the controller knows of the skin: a surface model in the robot's base frame (a
/// registered scan, or in simulation the simulated skin).
pub trait SkinModel {
    /// The signed clearance (m; negative inside the skin) of the base-frame point `p` (m) and
    /// the skin's outward unit normal there (base frame); `None` where the model says nothing.
    fn clearance(&self, p: &Vector3<f64>) -> Option<(f64, Vector3<f64>)>;
}

/// The barrier ḋ ≥ −k (d − d_stop) on the nozzle's clearance d from the skin (along the skin's
/// outward normal m): a joint velocity command whose tool velocity approaches the skin faster
/// than k (d − d_stop) gets the minimum-norm joint motion J⁺[e·m; 0] added that removes the
/// excess e, so the tool's approach speed is exactly that bound (and, inside d_stop, the tool
/// moves out). Every other component of the tool motion is kept.
///
/// k is [`LayerHeightController::MAX_LOOP_GAIN`] / (∆t + the plant's response delay): the loop
/// the barrier closes with the delayed, lagged plant is the layer-height loop's, and at that gain
/// it does not overshoot d_stop.
pub struct SkinGuard {
    model: Box<dyn SkinModel + Send>,
    stop_clearance: f64,
    rate: f64,
}

impl SkinGuard {
    /// Default clearance d_stop (m) the barrier keeps: 0.1 mm, an eighth of the paper's 0.8 mm
    /// layer height.
    pub const DEFAULT_STOP_CLEARANCE: f64 = 0.1e-3;

    /// A guard on `model` for a loop of period `dt` (s) with a plant that responds after
    /// `response_delay` (s), keeping [`Self::DEFAULT_STOP_CLEARANCE`].
    pub fn new(model: Box<dyn SkinModel + Send>, dt: f64, response_delay: f64) -> Self {
        Self {
            model,
            stop_clearance: Self::DEFAULT_STOP_CLEARANCE,
            rate: LayerHeightController::MAX_LOOP_GAIN / (dt + response_delay),
        }
    }

    /// The barrier's rate k (1/s).
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// The clearance d_stop (m) the barrier keeps.
    pub fn stop_clearance(&self) -> f64 {
        self.stop_clearance
    }

    /// Limits `command` (joint velocities, rad/s) at the configuration of `kinematics` (updated
    /// by the caller) so that the tool approaches the skin no faster than k (d − d_stop); `scratch`
    /// holds one entry per joint. Returns whether the command was changed. Nothing changes where
    /// the model gives no clearance, or when the correction is not finite. No allocation.
    pub fn limit(
        &self,
        kinematics: &KinematicsWorkspace,
        command: &mut [f64],
        scratch: &mut [f64],
    ) -> bool {
        let Some((clearance, outward)) = self.model.clearance(kinematics.position()) else {
            return false;
        };
        let approach = -outward.dot(&tool_linear_velocity(kinematics, command));
        let allowed = self.rate * (clearance - self.stop_clearance);
        let excess = approach - allowed;
        if excess.is_nan() || excess <= 0.0 {
            return false;
        }
        if !normal_translation(kinematics, &outward, excess, scratch)
            || !scratch.iter().all(|v| v.is_finite())
        {
            return false;
        }
        for (c, s) in command.iter_mut().zip(scratch.iter()) {
            *c += s;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_kinematics::{Chain, PANDA_READY};

    /// A flat skin at height `z` (m), normal +z.
    struct Floor(f64);

    impl SkinModel for Floor {
        fn clearance(&self, p: &Vector3<f64>) -> Option<(f64, Vector3<f64>)> {
            Some((p.z - self.0, Vector3::z()))
        }
    }

    #[test]
    fn a_fast_approach_is_cut_to_the_barrier_and_the_rest_of_the_motion_kept() {
        let chain = Chain::panda();
        let mut ws = chain.workspace();
        chain.update(&PANDA_READY, &mut ws).unwrap();
        let z = ws.position().z;
        // 2 mm above the skin, at period 10 ms and no plant delay: k = 25 1/s.
        let guard = SkinGuard::new(Box::new(Floor(z - 2e-3)), 0.01, 0.0);
        let allowed = guard.rate() * (2e-3 - guard.stop_clearance());
        let mut scratch = [0.0; 7];
        // A command moving the tool down at 0.1 m/s and sideways at 0.05 m/s.
        let mut command = [0.0; 7];
        let twist = nalgebra::Vector6::new(0.05, 0.0, -0.1, 0.0, 0.0, 0.0);
        assert!(crate::pseudo_inverse_apply(&ws, &twist, &mut command));
        assert!(guard.limit(&ws, &mut command, &mut scratch));
        let v = tool_linear_velocity(&ws, &command);
        assert!((-v.z - allowed).abs() < 1e-9, "{v:?} vs {allowed}");
        assert!((v.x - 0.05).abs() < 1e-9, "{v:?}");
        // A slow approach is left alone; inside d_stop the tool is pushed out.
        let mut slow = [0.0; 7];
        let twist = nalgebra::Vector6::new(0.0, 0.0, -0.5 * allowed, 0.0, 0.0, 0.0);
        assert!(crate::pseudo_inverse_apply(&ws, &twist, &mut slow));
        let before = slow;
        assert!(!guard.limit(&ws, &mut slow, &mut scratch));
        assert_eq!(slow, before);
        let inside = SkinGuard::new(Box::new(Floor(z + 1e-3)), 0.01, 0.0);
        let mut rest = [0.0; 7];
        assert!(inside.limit(&ws, &mut rest, &mut scratch));
        assert!(tool_linear_velocity(&ws, &rest).z > 0.0);
    }
}
