//! The crate's error type.

use std::fmt;
use std::path::PathBuf;

/// Where a URDF document came from, so that parse errors can name it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum UrdfSource {
    /// The URDF was given as a string (for example [`Chain::from_urdf_str`](crate::Chain::from_urdf_str)).
    Text,
    /// The URDF was read from this file.
    File(PathBuf),
}

impl fmt::Display for UrdfSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Text => f.write_str("URDF string"),
            Self::File(path) => write!(f, "URDF file `{}`", path.display()),
        }
    }
}

/// Which end of the chain a link name was requested for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkRole {
    /// The base link: the frame that positions, rotations and Jacobians are expressed in.
    Base,
    /// The tip link: the link the tool frame is attached to.
    Tip,
}

impl fmt::Display for LinkRole {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Base => "base",
            Self::Tip => "tip",
        })
    }
}

/// Which joint limit a validation error concerns; named after the fields of
/// [`JointLimits`](crate::JointLimits).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitKind {
    /// `position_min` / `position_max` (rad or m).
    Position,
    /// `velocity_max` (rad/s or m/s).
    Velocity,
    /// `acceleration_max` (rad/s² or m/s²).
    Acceleration,
    /// `jerk_max` (rad/s³ or m/s³).
    Jerk,
}

impl fmt::Display for LimitKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Position => "position",
            Self::Velocity => "velocity",
            Self::Acceleration => "acceleration",
            Self::Jerk => "jerk",
        })
    }
}

/// A leaf of a URDF tree that could be a chain's tip ([`KinematicsError::AmbiguousChain`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChainCandidate {
    /// The leaf link.
    pub leaf: String,
    /// The movable joints from the base down to it.
    pub movable_joints: usize,
}

/// `a` (1 movable joint), `b` (7 movable joints), …
fn candidate_list(candidates: &[ChainCandidate]) -> String {
    candidates
        .iter()
        .map(|c| {
            let plural = if c.movable_joints == 1 { "" } else { "s" };
            format!("`{}` ({} movable joint{plural})", c.leaf, c.movable_joints)
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// Everything that can go wrong when building a [`Chain`](crate::Chain) or
/// evaluating it. Every variant names the offending element (file, link,
/// joint, joint index or argument).
#[derive(Debug, thiserror::Error)]
pub enum KinematicsError {
    /// The URDF file could not be read.
    #[error("cannot read URDF file `{}`: {source}", path.display())]
    UrdfRead {
        /// The file that was asked for.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// The URDF text is not well-formed or does not follow the URDF schema.
    #[error("malformed {origin}: {source}")]
    MalformedUrdf {
        /// Where the text came from.
        origin: UrdfSource,
        /// The parser's error (its message is part of this error's message).
        #[source]
        source: urdf_rs::UrdfError,
    },

    /// The URDF text is longer than [`URDF_MAX_BYTES`](crate::URDF_MAX_BYTES);
    /// refused before it is read (a file) or parsed.
    #[error("{origin} has at least {bytes} bytes, more than the limit of {limit} bytes")]
    UrdfTooLarge {
        /// Where the text came from.
        origin: UrdfSource,
        /// Its size as far as it was measured (bytes): the file's size, the
        /// string's length, or the limit + 1 for a stream that kept growing.
        bytes: u64,
        /// The limit, [`URDF_MAX_BYTES`](crate::URDF_MAX_BYTES) (bytes).
        limit: u64,
    },

    /// An element of the URDF is nested deeper than
    /// [`URDF_MAX_DEPTH`](crate::URDF_MAX_DEPTH); refused before parsing.
    #[error(
        "element `<{element}>` at line {line} of {origin} is nested deeper than {limit} elements"
    )]
    UrdfTooDeep {
        /// Where the text came from.
        origin: UrdfSource,
        /// The first element that is too deep.
        element: String,
        /// Its line (1-based).
        line: usize,
        /// The limit, [`URDF_MAX_DEPTH`](crate::URDF_MAX_DEPTH).
        limit: usize,
    },

    /// The URDF's XML structure is broken in a way the pre-scan cannot follow
    /// (an end tag that does not match, an unterminated comment, tag or
    /// attribute, …); refused before parsing.
    #[error("malformed {origin} at line {line}: {detail}")]
    UrdfSyntax {
        /// Where the text came from.
        origin: UrdfSource,
        /// The line (1-based) where the problem was found.
        line: usize,
        /// What is wrong.
        detail: &'static str,
    },

    /// A rate-limit attribute (`acceleration`, `deceleration` or `jerk`) of a
    /// joint's `<limit>` is not a number.
    #[error("joint `{joint}` at line {line} of {origin}: <limit {attribute}=\"{value}\"> is not a number")]
    InvalidLimitAttribute {
        /// Where the text came from.
        origin: UrdfSource,
        /// The joint's name.
        joint: String,
        /// The attribute's name.
        attribute: &'static str,
        /// The attribute's value as written.
        value: String,
        /// The line (1-based) of the attribute.
        line: usize,
    },

    /// The joints the pre-scan found in the text are not the ones urdf-rs
    /// parsed (count or names differ), so the rate limits read from the text
    /// cannot be assigned to joints.
    #[error("{origin}: the <joint> elements read for their rate limits ({scanned}) do not match the {parsed} parsed joints (first difference at joint index {index})")]
    UrdfJointMismatch {
        /// Where the text came from.
        origin: UrdfSource,
        /// Number of `<joint>` children of the root element in the text.
        scanned: usize,
        /// Number of joints urdf-rs parsed.
        parsed: usize,
        /// Index (document order) of the first joint that differs.
        index: usize,
    },

    /// The URDF describes no tree: a link is the child of several joints, or
    /// the joints form a cycle.
    #[error("URDF is not a tree at link `{link}`: {detail}")]
    NotATree {
        /// The link where the problem was found.
        link: String,
        /// What is wrong with it.
        detail: &'static str,
    },

    /// Two `<link>` or two `<joint>` elements have the same name.
    #[error("the URDF has two <{element}> elements named `{name}`: names must be unique")]
    DuplicateName {
        /// `link` or `joint`.
        element: &'static str,
        /// The repeated name.
        name: String,
    },

    /// The requested base or tip link is not in the URDF.
    #[error("{role} link `{link}` does not exist in the URDF")]
    LinkNotFound {
        /// The name that was asked for.
        link: String,
        /// Whether it was asked for as base or tip.
        role: LinkRole,
    },

    /// The tip link is not a descendant of the base link.
    #[error("no kinematic path from base link `{base}` to tip link `{tip}`: the tip is not a descendant of the base")]
    NoPath {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },

    /// Several links of the URDF have no parent joint, so the base link must be named.
    #[error("the URDF has {} root links (links that are no joint's child): {}; name the base link", roots.len(), roots.join(", "))]
    SeveralRoots {
        /// The root links, in document order.
        roots: Vec<String>,
    },

    /// No tip link was named and no movable joint lies below the base link.
    #[error("no movable joint below base link `{base}`: no chain to find")]
    NoChainBelow {
        /// The base link.
        base: String,
    },

    /// No tip link was named and several leaves below the base end a chain of movable joints
    /// (a tree with several branches, or several frames after the last movable joint).
    #[error("the chain from base link `{base}` is ambiguous: {} leaves end a chain of movable joints ({}); name the tip link", candidates.len(), candidate_list(candidates))]
    AmbiguousChain {
        /// The base link.
        base: String,
        /// The leaves that could be the tip, sorted by name.
        candidates: Vec<ChainCandidate>,
    },

    /// The path from base to tip contains no revolute, continuous or prismatic joint.
    #[error("the path from base link `{base}` to tip link `{tip}` has no movable joint")]
    NoMovableJoint {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
    },

    /// A joint on the path has a type this crate does not model (floating,
    /// planar, spherical).
    #[error("joint `{joint}` has unsupported type `{joint_type}` (only revolute, continuous, prismatic and fixed joints are supported)")]
    UnsupportedJointType {
        /// The joint's name.
        joint: String,
        /// The URDF type name.
        joint_type: &'static str,
    },

    /// A joint on the path mimics another joint, which a chain with
    /// independent coordinates cannot represent.
    #[error("joint `{joint}` mimics joint `{leader}`; mimic joints are not supported")]
    MimicJoint {
        /// The mimicking joint.
        joint: String,
        /// The joint it follows.
        leader: String,
    },

    /// A movable joint's axis is zero (or not finite), so it has no direction.
    #[error("joint `{joint}` has axis {axis:?}, which is zero or not finite")]
    ZeroJointAxis {
        /// The joint's name.
        joint: String,
        /// The axis as written in the URDF.
        axis: [f64; 3],
    },

    /// A joint's origin (xyz or rpy) on the path contains a non-finite number.
    #[error("joint `{joint}` has a non-finite origin (xyz {xyz:?}, rpy {rpy:?})")]
    NonFiniteOrigin {
        /// The joint's name.
        joint: String,
        /// The origin translation as written in the URDF (m).
        xyz: [f64; 3],
        /// The origin roll, pitch, yaw as written in the URDF (rad).
        rpy: [f64; 3],
    },

    /// A joint limit is missing or invalid (lower > upper, not finite where a
    /// finite value is needed, or a rate limit ≤ 0).
    #[error("invalid {kind} limit of joint {index} (`{joint}`): {detail}")]
    InvalidLimit {
        /// Index of the joint in the chain (0-based, base to tip).
        index: usize,
        /// The joint's name.
        joint: String,
        /// Which limit.
        kind: LimitKind,
        /// What is wrong, with the offending value(s).
        detail: String,
    },

    /// A default rate limit given to
    /// [`Chain::with_default_rate_limits`](crate::Chain::with_default_rate_limits)
    /// is not finite and positive.
    #[error("default {kind} limit {value} must be finite and > 0")]
    InvalidDefaultLimit {
        /// Which limit ([`LimitKind::Acceleration`] or [`LimitKind::Jerk`]).
        kind: LimitKind,
        /// The value that was given.
        value: f64,
    },

    /// The chain could reach farther than
    /// [`MAX_CHAIN_REACH`](crate::MAX_CHAIN_REACH) from its base (or the sum
    /// overflows): its joint origins or prismatic travel are not those of a
    /// robot, and its kinematics could overflow to infinity.
    #[error("the chain from `{base}` to `{tip}` reaches up to {reach} m (joint offsets plus prismatic travel), more than the limit of {limit} m")]
    ChainReachTooLarge {
        /// The base link.
        base: String,
        /// The tip link.
        tip: String,
        /// The sum of the joint offsets and prismatic travel (m), possibly
        /// infinite.
        reach: f64,
        /// The limit, [`MAX_CHAIN_REACH`](crate::MAX_CHAIN_REACH) (m).
        limit: f64,
    },

    /// A limits table does not have one entry per joint.
    #[error("limits table `{table}` has {actual} entries but the chain has {expected} joints")]
    LimitsLength {
        /// The table's name (a field of [`JointLimits`](crate::JointLimits)).
        table: &'static str,
        /// The chain's number of joints.
        expected: usize,
        /// The table's length.
        actual: usize,
    },

    /// A slice passed to an evaluation has the wrong length.
    #[error("argument `{argument}` has length {actual} but the chain has {expected} joints")]
    WrongLength {
        /// The argument's name (`q`, `qdot`, `workspace`).
        argument: &'static str,
        /// The chain's number of joints.
        expected: usize,
        /// The length that was passed.
        actual: usize,
    },
}
