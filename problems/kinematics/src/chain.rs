//! The immutable description of a serial chain: joints, constant transforms,
//! tool frame and limits.

use nalgebra::Isometry3;

use crate::error::KinematicsError;
use crate::joint::JointKind;
use crate::limits::JointLimits;
use crate::transform::RigidTransform;
use crate::workspace::KinematicsWorkspace;

/// A serial kinematic chain from a base link to a tool frame attached to a
/// tip link, with n ≥ 1 revolute, continuous or prismatic joints.
///
/// Build it from a URDF ([`from_urdf_str`](Self::from_urdf_str),
/// [`from_urdf_file`](Self::from_urdf_file),
/// [`from_urdf_robot`](Self::from_urdf_robot)) or take the embedded Franka
/// Emika Panda ([`panda`](Self::panda)); attach a tool with
/// [`with_tool`](Self::with_tool). Then evaluate it into a
/// [`KinematicsWorkspace`] made once by [`workspace`](Self::workspace):
/// [`update`](Self::update) computes the tool pose and Jacobian,
/// [`jacobian_rate_derivative`](Self::jacobian_rate_derivative) the
/// derivative of J(q) q̇ with respect to q. Neither allocates.
///
/// All results are in the base link's frame, in SI units (m, rad).
///
/// # Example
/// ```
/// use mpc_kinematics::{Chain, PANDA_READY};
/// use nalgebra::{Isometry3, Vector3};
///
/// // The Panda flange with a nozzle 0.1 m further along its z axis.
/// let chain = Chain::panda().with_tool(Isometry3::translation(0.0, 0.0, 0.1));
/// let mut ws = chain.workspace();
///
/// chain.update(&PANDA_READY, &mut ws)?;
/// // In the ready pose the tool points straight down.
/// assert!((ws.tool_axis() - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12);
/// assert_eq!(ws.jacobian().shape(), (6, 7));
///
/// let qdot = [0.1, -0.2, 0.3, 0.0, 0.5, -0.1, 0.2];
/// chain.jacobian_rate_derivative(&qdot, &mut ws)?;
/// assert_eq!(ws.linear_rate_derivative().shape(), (3, 7));
/// # Ok::<(), mpc_kinematics::KinematicsError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Chain {
    pub(crate) base_link: String,
    pub(crate) tip_link: String,
    pub(crate) joint_names: Vec<String>,
    pub(crate) joint_kinds: Vec<JointKind>,
    /// Per joint: the constant transform from the previous joint's moved,
    /// axis-aligned frame (or the base frame, for the first joint) to this
    /// joint's axis-aligned frame, whose z axis is the joint axis. Fixed URDF
    /// joints in between are folded in.
    pub(crate) joint_placements: Vec<RigidTransform>,
    /// From the last joint's moved, axis-aligned frame to the tip link.
    pub(crate) last_joint_to_tip: RigidTransform,
    /// From the tip link to the tool frame.
    pub(crate) tool: Isometry3<f64>,
    /// `last_joint_to_tip · tool`, what the evaluation applies.
    pub(crate) last_joint_to_tool: RigidTransform,
    pub(crate) limits: JointLimits,
}

impl Chain {
    /// Replaces the tool frame: `tool` is the fixed transform from the tip
    /// link's frame to the tool tip (for example the print-head nozzle), in m.
    /// Positions, tool axis and Jacobians then refer to the tool tip. The
    /// default is the identity (the tool frame is the tip link's frame).
    pub fn with_tool(mut self, tool: Isometry3<f64>) -> Chain {
        self.last_joint_to_tool = self
            .last_joint_to_tip
            .then(&RigidTransform::from_isometry(&tool));
        self.tool = tool;
        self
    }

    /// Replaces all joint limits.
    ///
    /// # Errors
    /// [`KinematicsError::LimitsLength`] if a table does not have
    /// [`dof`](Self::dof) entries, [`KinematicsError::InvalidLimit`] (naming
    /// the joint) if an entry is invalid; see [`JointLimits`] for the rules.
    pub fn with_limits(mut self, limits: JointLimits) -> Result<Chain, KinematicsError> {
        limits.validate(&self.joint_names, &self.joint_kinds)?;
        self.limits = limits;
        Ok(self)
    }

    /// Replaces the acceleration and jerk limits (which URDF 1.0 cannot hold)
    /// from a per-robot side table, keeping position and velocity limits.
    ///
    /// # Errors
    /// As [`with_limits`](Self::with_limits).
    pub fn with_acceleration_and_jerk_limits(
        self,
        acceleration_max: &[f64],
        jerk_max: &[f64],
    ) -> Result<Chain, KinematicsError> {
        let limits = JointLimits {
            acceleration_max: acceleration_max.to_vec(),
            jerk_max: jerk_max.to_vec(),
            ..self.limits.clone()
        };
        self.with_limits(limits)
    }

    /// Number of joints n (≥ 1), the length of q and q̇.
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Names of the movable joints, base to tip: index i is coordinate q_i.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Kinds of the movable joints, base to tip.
    pub fn joint_kinds(&self) -> &[JointKind] {
        &self.joint_kinds
    }

    /// The joint limits, one entry per joint.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// Name of the base link, whose frame all results are expressed in.
    pub fn base_link(&self) -> &str {
        &self.base_link
    }

    /// Name of the tip link the tool is attached to.
    pub fn tip_link(&self) -> &str {
        &self.tip_link
    }

    /// The tool frame relative to the tip link (m).
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }

    /// New evaluation buffers sized for this chain. This is the only call
    /// that allocates; reuse the workspace for every evaluation.
    pub fn workspace(&self) -> KinematicsWorkspace {
        KinematicsWorkspace::new(self.dof())
    }
}
