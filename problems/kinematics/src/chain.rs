//! The immutable description of a serial chain: joints, constant transforms,
//! tool frame and limits.

use nalgebra::Isometry3;

use crate::error::{KinematicsError, LimitKind};
use crate::joint::JointKind;
use crate::limit_source::{known_robot, LimitSource, LimitSources};
use crate::limits::JointLimits;
use crate::transform::RigidTransform;
use crate::workspace::KinematicsWorkspace;

/// Largest reach accepted for a chain (m): the sum of the lengths of its
/// constant offsets from base to tip link (joint origins, fixed joints
/// folded in) and of its prismatic joints' travel, max(|min|, |max|). No
/// robot comes near 1000 km, and the bound keeps every position, Jacobian
/// and rate derivative finite, far from floating-point overflow. The tool
/// ([`Chain::with_tool`]) is not counted.
pub const MAX_CHAIN_REACH: f64 = 1.0e6;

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
    /// Where each acceleration and jerk limit came from; `Unknown` exactly
    /// where the limit is infinite.
    pub(crate) limit_sources: LimitSources,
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
    /// The [`limit_sources`](Self::limit_sources) follow: an acceleration or
    /// jerk entry equal to the current one keeps its source, an infinite
    /// one becomes [`LimitSource::Unknown`] and any other
    /// [`LimitSource::Explicit`].
    ///
    /// # Errors
    /// [`KinematicsError::LimitsLength`] if a table does not have
    /// [`dof`](Self::dof) entries, [`KinematicsError::InvalidLimit`] (naming
    /// the joint) if an entry is invalid; see [`JointLimits`] for the rules;
    /// [`KinematicsError::ChainReachTooLarge`] if prismatic travel makes the
    /// chain reach farther than [`MAX_CHAIN_REACH`].
    pub fn with_limits(mut self, limits: JointLimits) -> Result<Chain, KinematicsError> {
        limits.validate(&self.joint_names, &self.joint_kinds)?;
        self.check_reach(&limits)?;
        let follow = |new: &[f64], old: &[f64], sources: &mut [LimitSource]| {
            for ((new, old), source) in new.iter().zip(old).zip(sources) {
                if new.is_infinite() {
                    *source = LimitSource::Unknown;
                } else if new != old {
                    *source = LimitSource::Explicit;
                }
            }
        };
        follow(
            &limits.acceleration_max,
            &self.limits.acceleration_max,
            &mut self.limit_sources.acceleration,
        );
        follow(
            &limits.jerk_max,
            &self.limits.jerk_max,
            &mut self.limit_sources.jerk,
        );
        self.limits = limits;
        Ok(self)
    }

    /// Replaces the acceleration and jerk limits from a per-robot side
    /// table (rad/s² and rad/s³, or m/s² and m/s³ for prismatic joints),
    /// keeping position and velocity limits. Sources as in
    /// [`with_limits`](Self::with_limits).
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

    /// Fills every still unknown (infinite) acceleration limit with
    /// `acceleration` and every unknown jerk limit with `jerk`, recording
    /// [`LimitSource::Default`]; known limits are kept. The same value
    /// serves every joint, in its coordinate's units: rad/s² and rad/s³ for
    /// rotational joints, m/s² and m/s³ for prismatic ones. Afterwards
    /// [`has_unknown_rate_limits`](Self::has_unknown_rate_limits) is false.
    ///
    /// # Errors
    /// [`KinematicsError::InvalidDefaultLimit`] if `acceleration` or `jerk`
    /// is not finite and > 0.
    pub fn with_default_rate_limits(
        mut self,
        acceleration: f64,
        jerk: f64,
    ) -> Result<Chain, KinematicsError> {
        for (kind, value) in [
            (LimitKind::Acceleration, acceleration),
            (LimitKind::Jerk, jerk),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(KinematicsError::InvalidDefaultLimit { kind, value });
            }
        }
        let fill = |values: &mut [f64], sources: &mut [LimitSource], default: f64| {
            for (value, source) in values.iter_mut().zip(sources) {
                if value.is_infinite() {
                    *value = default;
                    *source = LimitSource::Default;
                }
            }
        };
        fill(
            &mut self.limits.acceleration_max,
            &mut self.limit_sources.acceleration,
            acceleration,
        );
        fill(
            &mut self.limits.jerk_max,
            &mut self.limit_sources.jerk,
            jerk,
        );
        Ok(self)
    }

    /// Where each acceleration and jerk limit came from (URDF, a known
    /// robot's published table, a default, the caller), one entry per joint.
    pub fn limit_sources(&self) -> &LimitSources {
        &self.limit_sources
    }

    /// Whether some joint has no acceleration or no jerk limit (an infinite
    /// entry, source [`LimitSource::Unknown`]).
    pub fn has_unknown_rate_limits(&self) -> bool {
        self.limits
            .acceleration_max
            .iter()
            .chain(&self.limits.jerk_max)
            .any(|value| value.is_infinite())
    }

    /// The joints without an acceleration or jerk limit: (joint index,
    /// [`LimitKind::Acceleration`] or [`LimitKind::Jerk`]), acceleration
    /// entries first, each in joint order. Empty when
    /// [`has_unknown_rate_limits`](Self::has_unknown_rate_limits) is false.
    pub fn unknown_rate_limits(&self) -> Vec<(usize, LimitKind)> {
        [
            (LimitKind::Acceleration, &self.limits.acceleration_max),
            (LimitKind::Jerk, &self.limits.jerk_max),
        ]
        .into_iter()
        .flat_map(|(kind, values)| {
            values
                .iter()
                .enumerate()
                .filter(|(_, value)| value.is_infinite())
                .map(move |(index, _)| (index, kind))
        })
        .collect()
    }

    /// The maker's ready (home) configuration (rad or m, one entry per joint) when the chain's
    /// joint names are exactly a known robot's (the Franka Emika Panda's `panda_joint1` …
    /// `panda_joint7`: [`PANDA_READY`](crate::PANDA_READY)); `None` for any other chain.
    pub fn known_ready_pose(&self) -> Option<&'static [f64]> {
        known_robot(&self.joint_names).map(|robot| robot.ready_pose)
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

    /// Refuses a chain that, with `limits`, reaches farther than
    /// [`MAX_CHAIN_REACH`].
    ///
    /// # Errors
    /// [`KinematicsError::ChainReachTooLarge`].
    pub(crate) fn check_reach(&self, limits: &JointLimits) -> Result<(), KinematicsError> {
        let offsets: f64 = self
            .joint_placements
            .iter()
            .chain([&self.last_joint_to_tip])
            .map(|placement| placement.translation.norm())
            .sum();
        let travel: f64 = self
            .joint_kinds
            .iter()
            .zip(limits.position_min.iter().zip(&limits.position_max))
            .filter(|(kind, _)| **kind == JointKind::Prismatic)
            .map(|(_, (lower, upper))| lower.abs().max(upper.abs()))
            .sum();
        let reach = offsets + travel;
        // Written so that a NaN reach is refused too.
        if reach <= MAX_CHAIN_REACH {
            Ok(())
        } else {
            Err(KinematicsError::ChainReachTooLarge {
                base: self.base_link.clone(),
                tip: self.tip_link.clone(),
                reach,
                limit: MAX_CHAIN_REACH,
            })
        }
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
