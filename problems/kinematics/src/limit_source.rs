//! Where each acceleration and jerk limit of a chain came from, and the
//! robots whose published limits the crate knows.

use std::fmt;

use crate::panda::{PANDA_ACCELERATION_MAX, PANDA_JERK_MAX, PANDA_READY, PANDA_ROBOT_NAME};

/// Where one acceleration or jerk limit of a [`Chain`](crate::Chain) came
/// from. A limit is `f64::INFINITY` exactly when its source is
/// [`Unknown`](Self::Unknown).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitSource {
    /// Read from the URDF's `<limit acceleration|deceleration|jerk>`
    /// attribute (whatever the URDF's `version`). A symmetric acceleration
    /// limit takes the smaller of `acceleration` and `deceleration`.
    Urdf,
    /// The URDF gave none, and its joints are those of a robot whose
    /// published limits the crate holds: the value is from that table
    /// (the name, e.g. [`PANDA_ROBOT_NAME`]).
    KnownRobot(&'static str),
    /// Filled with a per-robot default by
    /// [`Chain::with_default_rate_limits`](crate::Chain::with_default_rate_limits).
    Default,
    /// Set by the caller with [`Chain::with_limits`](crate::Chain::with_limits)
    /// or [`Chain::with_acceleration_and_jerk_limits`](crate::Chain::with_acceleration_and_jerk_limits).
    Explicit,
    /// No limit known: the value is `f64::INFINITY`.
    Unknown,
}

impl fmt::Display for LimitSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Urdf => f.write_str("URDF"),
            Self::KnownRobot(robot) => write!(f, "published limits of the {robot}"),
            Self::Default => f.write_str("stated default"),
            Self::Explicit => f.write_str("explicit"),
            Self::Unknown => f.write_str("unknown"),
        }
    }
}

/// The [`LimitSource`] of every acceleration and jerk limit of a chain, one
/// entry per joint in chain order (base to tip), like
/// [`JointLimits`](crate::JointLimits). Displayed as one line per table,
/// e.g. `acceleration: URDF; jerk: joint 1 URDF, joint 2 unknown`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LimitSources {
    /// Source of `acceleration_max[i]`.
    pub acceleration: Vec<LimitSource>,
    /// Source of `jerk_max[i]`.
    pub jerk: Vec<LimitSource>,
}

impl LimitSources {
    /// The source shared by every acceleration limit, `None` if they differ.
    pub fn uniform_acceleration(&self) -> Option<LimitSource> {
        uniform(&self.acceleration)
    }

    /// The source shared by every jerk limit, `None` if they differ.
    pub fn uniform_jerk(&self) -> Option<LimitSource> {
        uniform(&self.jerk)
    }
}

impl fmt::Display for LimitSources {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (index, (name, sources)) in [("acceleration", &self.acceleration), ("jerk", &self.jerk)]
            .into_iter()
            .enumerate()
        {
            if index > 0 {
                f.write_str("; ")?;
            }
            write!(f, "{name}: ")?;
            match uniform(sources) {
                Some(source) => write!(f, "{source}")?,
                None => {
                    for (joint, source) in sources.iter().enumerate() {
                        if joint > 0 {
                            f.write_str(", ")?;
                        }
                        write!(f, "joint {} {source}", joint + 1)?;
                    }
                }
            }
        }
        Ok(())
    }
}

fn uniform(sources: &[LimitSource]) -> Option<LimitSource> {
    let first = *sources.first()?;
    sources
        .iter()
        .all(|source| *source == first)
        .then_some(first)
}

/// A robot whose published rate limits and ready pose the crate holds.
pub(crate) struct KnownRobot {
    /// The robot's name, as recorded in [`LimitSource::KnownRobot`].
    pub(crate) name: &'static str,
    /// Its movable joints' URDF names, base to tip.
    pub(crate) joint_names: &'static [&'static str],
    /// Acceleration limit per joint (rad/s² or m/s²).
    pub(crate) acceleration_max: &'static [f64],
    /// Jerk limit per joint (rad/s³ or m/s³).
    pub(crate) jerk_max: &'static [f64],
    /// The maker's ready (home) configuration (rad or m).
    pub(crate) ready_pose: &'static [f64],
}

/// The robots recognised by their joint names.
static KNOWN_ROBOTS: [KnownRobot; 1] = [KnownRobot {
    name: PANDA_ROBOT_NAME,
    joint_names: &[
        "panda_joint1",
        "panda_joint2",
        "panda_joint3",
        "panda_joint4",
        "panda_joint5",
        "panda_joint6",
        "panda_joint7",
    ],
    acceleration_max: &PANDA_ACCELERATION_MAX,
    jerk_max: &PANDA_JERK_MAX,
    ready_pose: &PANDA_READY,
}];

/// The known robot whose joint names are exactly `joint_names` (same names,
/// same order), if any.
pub(crate) fn known_robot(joint_names: &[String]) -> Option<&'static KnownRobot> {
    KNOWN_ROBOTS.iter().find(|robot| {
        robot.joint_names.len() == joint_names.len()
            && robot
                .joint_names
                .iter()
                .zip(joint_names)
                .all(|(known, name)| known == name)
    })
}
