//! Building a [`Chain`] from a URDF: bounding and pre-scanning the text,
//! finding the joint path from base to tip, folding fixed joints, aligning
//! joint axes and reading limits (with their sources).

use std::collections::HashMap;
use std::fs::File;
use std::io::Read;
use std::path::Path;

use nalgebra::{Isometry3, Vector3};
use urdf_rs::{Joint, JointType, Robot};

use crate::chain::Chain;
use crate::chain_ends::{find_chain_ends, ChainEnds};
use crate::error::{KinematicsError, LinkRole, UrdfSource};
use crate::joint::JointKind;
use crate::limit_source::{known_robot, LimitSource, LimitSources};
use crate::limits::JointLimits;
use crate::transform::{rotation_with_z_along, RigidTransform};
use crate::urdf_scan::{check_size, scan, URDF_MAX_BYTES};
use crate::urdf_tree::check_tree;

impl Chain {
    /// Parses URDF text and builds the chain from link `base` to link `tip`
    /// (identity tool).
    ///
    /// Before the text reaches the parser, a linear pre-scan refuses text
    /// longer than [`URDF_MAX_BYTES`](crate::URDF_MAX_BYTES), elements
    /// nested deeper than [`URDF_MAX_DEPTH`](crate::URDF_MAX_DEPTH) and XML
    /// structure it cannot follow, so no input overflows the parser's stack
    /// or takes it quadratic time.
    ///
    /// Limits: position and velocity limits come from the URDF's `<limit>`
    /// elements. Acceleration and jerk limits come from their
    /// `acceleration`, `deceleration` (the acceleration limit is the smaller
    /// of the two) and `jerk` attributes whatever the URDF's `version`
    /// (urdf-rs alone keeps them only for `version="1.2"` or later); where a
    /// joint has none, from the published table of a known robot whose joint
    /// names are exactly the chain's (the Franka Emika Panda's
    /// `panda_joint1` … `panda_joint7`: [`PANDA_ACCELERATION_MAX`](crate::PANDA_ACCELERATION_MAX),
    /// [`PANDA_JERK_MAX`](crate::PANDA_JERK_MAX)); otherwise they stay
    /// `f64::INFINITY` (unknown), see
    /// [`has_unknown_rate_limits`](Self::has_unknown_rate_limits) and
    /// [`with_default_rate_limits`](Self::with_default_rate_limits).
    /// [`limit_sources`](Self::limit_sources) says which applied where.
    ///
    /// # Errors
    /// [`KinematicsError::UrdfTooLarge`], [`KinematicsError::UrdfTooDeep`],
    /// [`KinematicsError::UrdfSyntax`] and
    /// [`KinematicsError::InvalidLimitAttribute`] from the pre-scan,
    /// [`KinematicsError::MalformedUrdf`] with the parser's message,
    /// [`KinematicsError::UrdfJointMismatch`] if scan and parser disagree on
    /// the joints, and every error of
    /// [`from_urdf_robot`](Self::from_urdf_robot). All name the text as
    /// [`UrdfSource::Text`].
    pub fn from_urdf_str(urdf: &str, base: &str, tip: &str) -> Result<Chain, KinematicsError> {
        from_text(urdf, UrdfSource::Text, base, tip)
    }

    /// Reads a URDF file and builds the chain from link `base` to link `tip`,
    /// as [`from_urdf_str`](Self::from_urdf_str). A file larger than
    /// [`URDF_MAX_BYTES`](crate::URDF_MAX_BYTES) is refused from its metadata,
    /// before it is read, and at most that many bytes (+ 1) are ever read.
    ///
    /// # Errors
    /// [`KinematicsError::UrdfRead`] if the file cannot be opened or read
    /// (or is not UTF-8), and every error of
    /// [`from_urdf_str`](Self::from_urdf_str), naming the file
    /// ([`UrdfSource::File`]).
    pub fn from_urdf_file(
        path: impl AsRef<Path>,
        base: &str,
        tip: &str,
    ) -> Result<Chain, KinematicsError> {
        let path = path.as_ref();
        let origin = UrdfSource::File(path.to_path_buf());
        let text = read_bounded(path, &origin)?;
        from_text(&text, origin, base, tip)
    }

    /// Parses URDF text and builds the chain from `base` to `tip`, finding the links not given
    /// (`None`) as [`find_chain_ends`](crate::find_chain_ends) does: the root of the tree and
    /// the one leaf that ends its chain of movable joints. Returns the chain (identity tool)
    /// and which links were chosen, and how. Otherwise as
    /// [`from_urdf_str`](Self::from_urdf_str).
    ///
    /// # Errors
    /// Every error of [`from_urdf_str`](Self::from_urdf_str) and of
    /// [`find_chain_ends`](crate::find_chain_ends).
    pub fn from_urdf_str_auto(
        urdf: &str,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<(Chain, ChainEnds), KinematicsError> {
        from_text_auto(urdf, UrdfSource::Text, base, tip)
    }

    /// Reads a URDF file and builds the chain as
    /// [`from_urdf_str_auto`](Self::from_urdf_str_auto), with the file's bounds of
    /// [`from_urdf_file`](Self::from_urdf_file).
    ///
    /// # Errors
    /// Every error of [`from_urdf_file`](Self::from_urdf_file) and of
    /// [`find_chain_ends`](crate::find_chain_ends).
    pub fn from_urdf_file_auto(
        path: impl AsRef<Path>,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> Result<(Chain, ChainEnds), KinematicsError> {
        let path = path.as_ref();
        let origin = UrdfSource::File(path.to_path_buf());
        let text = read_bounded(path, &origin)?;
        from_text_auto(&text, origin, base, tip)
    }

    /// Builds the chain from link `base` to link `tip` of an already parsed
    /// URDF, as [`from_urdf_str`](Self::from_urdf_str). Only the joints on
    /// the path matter; other branches of the tree are ignored.
    ///
    /// The parsed [`Robot`] holds acceleration and jerk limits only if the
    /// text said `version="1.2"` or later (urdf-rs drops them otherwise, and
    /// the text is gone): prefer [`from_urdf_str`](Self::from_urdf_str) or
    /// [`from_urdf_file`](Self::from_urdf_file), which read them from the
    /// text. Known robots get their published tables here too.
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
    /// - [`KinematicsError::ChainReachTooLarge`]: joint offsets and prismatic
    ///   travel sum to more than [`MAX_CHAIN_REACH`](crate::MAX_CHAIN_REACH).
    pub fn from_urdf_robot(robot: &Robot, base: &str, tip: &str) -> Result<Chain, KinematicsError> {
        let rates: Vec<RateLimits> = robot
            .joints
            .iter()
            .map(|joint| RateLimits {
                acceleration: smaller(joint.limit.acceleration, joint.limit.deceleration),
                jerk: joint.limit.jerk,
            })
            .collect();
        build(robot, &rates, base, tip)
    }
}

/// Acceleration and jerk limit of one URDF joint (infinite: not given).
struct RateLimits {
    /// rad/s² or m/s².
    acceleration: f64,
    /// rad/s³ or m/s³.
    jerk: f64,
}

/// The smaller of two limits, NaN if either is (so that validation refuses
/// it rather than `f64::min` silently dropping it).
fn smaller(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

/// The text of the URDF file `path`, refused from its metadata if it is not a regular file (a
/// device such as `/dev/zero`, a FIFO that would block the open) or is larger than
/// [`URDF_MAX_BYTES`], and never read more than one byte beyond it.
fn read_bounded(path: &Path, origin: &UrdfSource) -> Result<String, KinematicsError> {
    let read_error = |source| KinematicsError::UrdfRead {
        path: path.to_path_buf(),
        source,
    };
    if !std::fs::metadata(path).map_err(read_error)?.is_file() {
        return Err(read_error(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file (a directory, device, FIFO or socket)",
        )));
    }
    let file = File::open(path).map_err(read_error)?;
    check_size(file.metadata().map_err(read_error)?.len(), origin)?;
    // The metadata may not tell (a pipe, a file still growing): never
    // read more than one byte over the limit.
    let mut text = String::new();
    file.take(URDF_MAX_BYTES as u64 + 1)
        .read_to_string(&mut text)
        .map_err(read_error)?;
    Ok(text)
}

/// Pre-scans `text`, parses it and builds the chain with the rate limits
/// read by the scan.
fn from_text(
    text: &str,
    origin: UrdfSource,
    base: &str,
    tip: &str,
) -> Result<Chain, KinematicsError> {
    let (robot, rates) = parse(text, origin)?;
    build(&robot, &rates, base, tip)
}

/// [`from_text`] with the links not given found by [`find_chain_ends`].
fn from_text_auto(
    text: &str,
    origin: UrdfSource,
    base: Option<&str>,
    tip: Option<&str>,
) -> Result<(Chain, ChainEnds), KinematicsError> {
    let (robot, rates) = parse(text, origin)?;
    check_tree(&robot)?;
    let ends = find_chain_ends(&robot, base, tip)?;
    let chain = build(&robot, &rates, &ends.base, &ends.tip)?;
    Ok((chain, ends))
}

/// Pre-scans and parses `text`: the robot and the rate limits of its joints, in document order.
fn parse(text: &str, origin: UrdfSource) -> Result<(Robot, Vec<RateLimits>), KinematicsError> {
    let scanned = scan(text, &origin)?;
    let robot =
        urdf_rs::read_from_string(text).map_err(|source| KinematicsError::MalformedUrdf {
            origin: origin.clone(),
            source,
        })?;
    if let Some(index) = (0..scanned.len().max(robot.joints.len())).find(|&index| {
        match (scanned.get(index), robot.joints.get(index)) {
            (Some(scanned), Some(parsed)) => scanned.name != parsed.name,
            _ => true,
        }
    }) {
        return Err(KinematicsError::UrdfJointMismatch {
            origin,
            scanned: scanned.len(),
            parsed: robot.joints.len(),
            index,
        });
    }
    let unknown = f64::INFINITY;
    let rates: Vec<RateLimits> = scanned
        .iter()
        .map(|joint| RateLimits {
            acceleration: smaller(
                joint.acceleration.unwrap_or(unknown),
                joint.deceleration.unwrap_or(unknown),
            ),
            jerk: joint.jerk.unwrap_or(unknown),
        })
        .collect();
    Ok((robot, rates))
}

/// Builds the chain from `base` to `tip`; `rates[i]` holds the rate limits of
/// `robot.joints[i]`.
fn build(
    robot: &Robot,
    rates: &[RateLimits],
    base: &str,
    tip: &str,
) -> Result<Chain, KinematicsError> {
    check_tree(robot)?;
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
    for index in path {
        let joint = &robot.joints[index];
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
        let unknown = RateLimits {
            acceleration: f64::INFINITY,
            jerk: f64::INFINITY,
        };
        let rate = rates.get(index).unwrap_or(&unknown);
        joint_names.push(joint.name.clone());
        joint_kinds.push(kind);
        position_min.push(lower);
        position_max.push(upper);
        velocity_max.push(limit.velocity);
        acceleration_max.push(rate.acceleration);
        jerk_max.push(rate.jerk);
    }
    if joint_names.is_empty() {
        return Err(KinematicsError::NoMovableJoint {
            base: base.to_owned(),
            tip: tip.to_owned(),
        });
    }
    let source_of = |value: &f64| {
        if value.is_infinite() {
            LimitSource::Unknown
        } else {
            LimitSource::Urdf
        }
    };
    let mut limit_sources = LimitSources {
        acceleration: acceleration_max.iter().map(source_of).collect(),
        jerk: jerk_max.iter().map(source_of).collect(),
    };
    if let Some(robot) = known_robot(&joint_names) {
        for (values, sources, table) in [
            (
                &mut acceleration_max,
                &mut limit_sources.acceleration,
                robot.acceleration_max,
            ),
            (&mut jerk_max, &mut limit_sources.jerk, robot.jerk_max),
        ] {
            for ((value, source), known) in values.iter_mut().zip(sources.iter_mut()).zip(table) {
                if value.is_infinite() {
                    *value = *known;
                    *source = LimitSource::KnownRobot(robot.name);
                }
            }
        }
    }
    let limits = JointLimits {
        position_min,
        position_max,
        velocity_max,
        acceleration_max,
        jerk_max,
    };
    limits.validate(&joint_names, &joint_kinds)?;
    let chain = Chain {
        base_link: base.to_owned(),
        tip_link: tip.to_owned(),
        joint_names,
        joint_kinds,
        joint_placements,
        last_joint_to_tip: pending,
        tool: Isometry3::identity(),
        last_joint_to_tool: pending,
        limits,
        limit_sources,
    };
    chain.check_reach(&chain.limits)?;
    Ok(chain)
}

/// The indices in `robot.joints` of the joints from `base` down to `tip`, in
/// that order.
fn joint_path(robot: &Robot, base: &str, tip: &str) -> Result<Vec<usize>, KinematicsError> {
    let mut parent_joint: HashMap<&str, usize> = HashMap::with_capacity(robot.joints.len());
    for (index, joint) in robot.joints.iter().enumerate() {
        if parent_joint.insert(&joint.child.link, index).is_some() {
            return Err(KinematicsError::NotATree {
                link: joint.child.link.clone(),
                detail: "it is the child of more than one joint",
            });
        }
    }
    let mut path = Vec::new();
    let mut link = tip;
    while link != base {
        let Some(&index) = parent_joint.get(link) else {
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
        path.push(index);
        link = &robot.joints[index].parent.link;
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
