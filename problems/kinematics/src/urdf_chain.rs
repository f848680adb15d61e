//! Building a [`Chain`] from a URDF: finding the joint path from base to tip,
//! folding fixed joints, aligning joint axes and reading limits.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Vector3};
use urdf_rs::{Joint, JointType, Robot};

use crate::chain::Chain;
use crate::error::{KinematicsError, LinkRole, UrdfSource};
use crate::joint::JointKind;
use crate::limits::JointLimits;
use crate::transform::{rotation_with_z_along, RigidTransform};

impl Chain {
    /// Parses URDF text and builds the chain from link `base` to link `tip`
    /// (identity tool). Position and velocity limits come from the URDF's
    /// `<limit>` elements; acceleration and jerk limits from URDF 1.2
    /// `<limit acceleration jerk>` attributes where present, otherwise
    /// `f64::INFINITY` (unknown) until set with
    /// [`with_acceleration_and_jerk_limits`](Self::with_acceleration_and_jerk_limits)
    /// or [`with_limits`](Self::with_limits).
    ///
    /// # Errors
    /// [`KinematicsError::MalformedUrdf`] with the parser's message, and every
    /// error of [`from_urdf_robot`](Self::from_urdf_robot).
    pub fn from_urdf_str(urdf: &str, base: &str, tip: &str) -> Result<Chain, KinematicsError> {
        let robot =
            urdf_rs::read_from_string(urdf).map_err(|source| KinematicsError::MalformedUrdf {
                origin: UrdfSource::Text,
                source,
            })?;
        Self::from_urdf_robot(&robot, base, tip)
    }

    /// Reads a URDF file and builds the chain from link `base` to link `tip`,
    /// as [`from_urdf_str`](Self::from_urdf_str).
    ///
    /// # Errors
    /// [`KinematicsError::UrdfRead`] if the file cannot be read,
    /// [`KinematicsError::MalformedUrdf`] naming the file and carrying the
    /// parser's message, and every error of
    /// [`from_urdf_robot`](Self::from_urdf_robot).
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base: &str,
        tip: &str,
    ) -> Result<Chain, KinematicsError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| KinematicsError::UrdfRead {
            path: path.to_path_buf(),
            source,
        })?;
        let robot =
            urdf_rs::read_from_string(&text).map_err(|source| KinematicsError::MalformedUrdf {
                origin: UrdfSource::File(path.to_path_buf()),
                source,
            })?;
        Self::from_urdf_robot(&robot, base, tip)
    }

    /// Builds the chain from link `base` to link `tip` of an already parsed
    /// URDF, as [`from_urdf_str`](Self::from_urdf_str). Only the joints on
    /// the path matter; other branches of the tree are ignored.
    ///
    /// # Errors
    /// - [`KinematicsError::LinkNotFound`]: `base` or `tip` is not a link.
    /// - [`KinematicsError::NotATree`]: a link has two parent joints, or the
    ///   joints above `tip` form a cycle.
    /// - [`KinematicsError::NoPath`]: `tip` is not a descendant of `base`.
    /// - [`KinematicsError::UnsupportedJointType`]: a floating, planar or
    ///   spherical joint on the path.
    /// - [`KinematicsError::MimicJoint`]: a mimic joint on the path.
    /// - [`KinematicsError::ZeroJointAxis`], [`KinematicsError::NonFiniteOrigin`]:
    ///   degenerate joint geometry on the path.
    /// - [`KinematicsError::NoMovableJoint`]: the path has no movable joint.
    /// - [`KinematicsError::InvalidLimit`]: missing or invalid URDF limits.
    pub fn from_urdf_robot(robot: &Robot, base: &str, tip: &str) -> Result<Chain, KinematicsError> {
        for (link, role) in [(base, LinkRole::Base), (tip, LinkRole::Tip)] {
            if !robot.links.iter().any(|candidate| candidate.name == link) {
                return Err(KinematicsError::LinkNotFound {
                    link: link.to_owned(),
                    role,
                });
            }
        }
        let path = joint_path(robot, base, tip)?;

        let mut joint_names = Vec::new();
        let mut joint_kinds = Vec::new();
        let mut joint_placements = Vec::new();
        let mut position_min = Vec::new();
        let mut position_max = Vec::new();
        let mut velocity_max = Vec::new();
        let mut acceleration_max = Vec::new();
        let mut jerk_max = Vec::new();
        // Constant transform accumulated since the last movable joint's frame.
        let mut pending = RigidTransform::identity();
        for joint in path {
            let origin = joint_origin(joint)?;
            let kind = match joint.joint_type {
                JointType::Fixed => {
                    pending = pending.then(&origin);
                    continue;
                }
                JointType::Revolute => JointKind::Revolute,
                JointType::Continuous => JointKind::Continuous,
                JointType::Prismatic => JointKind::Prismatic,
                JointType::Floating => return Err(unsupported(joint, "floating")),
                JointType::Planar => return Err(unsupported(joint, "planar")),
                JointType::Spherical => return Err(unsupported(joint, "spherical")),
            };
            if let Some(mimic) = &joint.mimic {
                return Err(KinematicsError::MimicJoint {
                    joint: joint.name.clone(),
                    leader: mimic.joint.clone(),
                });
            }
            let alignment = rotation_with_z_along(&unit_axis(joint)?);
            joint_placements.push(
                pending
                    .then(&origin)
                    .then(&RigidTransform::from_rotation(alignment)),
            );
            pending = RigidTransform::from_rotation(alignment.transpose());

            let limit = &joint.limit;
            let (lower, upper) = if kind.has_position_limits() {
                (limit.lower, limit.upper)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            };
            joint_names.push(joint.name.clone());
            joint_kinds.push(kind);
            position_min.push(lower);
            position_max.push(upper);
            velocity_max.push(limit.velocity);
            acceleration_max.push(limit.acceleration);
            jerk_max.push(limit.jerk);
        }
        if joint_names.is_empty() {
            return Err(KinematicsError::NoMovableJoint {
                base: base.to_owned(),
                tip: tip.to_owned(),
            });
        }
        let limits = JointLimits {
            position_min,
            position_max,
            velocity_max,
            acceleration_max,
            jerk_max,
        };
        limits.validate(&joint_names, &joint_kinds)?;
        Ok(Chain {
            base_link: base.to_owned(),
            tip_link: tip.to_owned(),
            joint_names,
            joint_kinds,
            joint_placements,
            last_joint_to_tip: pending,
            tool: Isometry3::identity(),
            last_joint_to_tool: pending,
            limits,
        })
    }
}

/// The joints from `base` down to `tip`, in that order.
fn joint_path<'robot>(
    robot: &'robot Robot,
    base: &str,
    tip: &str,
) -> Result<Vec<&'robot Joint>, KinematicsError> {
    let mut parent_joint: HashMap<&str, &Joint> = HashMap::with_capacity(robot.joints.len());
    for joint in &robot.joints {
        if parent_joint.insert(&joint.child.link, joint).is_some() {
            return Err(KinematicsError::NotATree {
                link: joint.child.link.clone(),
                detail: "it is the child of more than one joint",
            });
        }
    }
    let mut path = Vec::new();
    let mut link = tip;
    while link != base {
        let Some(joint) = parent_joint.get(link) else {
            return Err(KinematicsError::NoPath {
                base: base.to_owned(),
                tip: tip.to_owned(),
            });
        };
        if path.len() == robot.joints.len() {
            return Err(KinematicsError::NotATree {
                link: link.to_owned(),
                detail: "the joints above it form a cycle",
            });
        }
        path.push(*joint);
        link = &joint.parent.link;
    }
    path.reverse();
    Ok(path)
}

/// The joint's `<origin>` as a transform, checked to be finite.
fn joint_origin(joint: &Joint) -> Result<RigidTransform, KinematicsError> {
    let (xyz, rpy) = (joint.origin.xyz.0, joint.origin.rpy.0);
    if xyz.iter().chain(&rpy).all(|value| value.is_finite()) {
        Ok(RigidTransform::from_urdf_origin(xyz, rpy))
    } else {
        Err(KinematicsError::NonFiniteOrigin {
            joint: joint.name.clone(),
            xyz,
            rpy,
        })
    }
}

/// The joint's `<axis>`, normalised.
fn unit_axis(joint: &Joint) -> Result<Vector3<f64>, KinematicsError> {
    let axis = Vector3::from(joint.axis.xyz.0);
    let norm = axis.norm();
    if norm.is_finite() && norm > 0.0 {
        Ok(axis / norm)
    } else {
        Err(KinematicsError::ZeroJointAxis {
            joint: joint.name.clone(),
            axis: joint.axis.xyz.0,
        })
    }
}

fn unsupported(joint: &Joint, joint_type: &'static str) -> KinematicsError {
    KinematicsError::UnsupportedJointType {
        joint: joint.name.clone(),
        joint_type,
    }
}
