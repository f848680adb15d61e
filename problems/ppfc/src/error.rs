//! Typed errors of the PPFC crate.

use std::path::PathBuf;

use thiserror::Error;

/// What is wrong with a desired path (positions P_d and normals N_d).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PathError {
    /// Fewer than two distinct points remain.
    #[error("a desired path needs at least two distinct points, got {found}")]
    TooFewPoints {
        /// Number of distinct points found.
        found: usize,
    },
    /// Positions and normals differ in count.
    #[error("{points} path points but {normals} normals")]
    LengthMismatch {
        /// Number of positions.
        points: usize,
        /// Number of normals.
        normals: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("path point {index}: {field} is not finite ({value})")]
    NonFinite {
        /// Index of the point (0-based, before merging duplicates).
        index: usize,
        /// Which coordinate (`x`, `y`, `z`, `nx`, `ny`, `nz`).
        field: &'static str,
        /// The bad value.
        value: f64,
    },
    /// A normal has (near) zero length, so it gives no direction.
    #[error("path point {index}: the normal has length {norm:e}, too short to give a direction")]
    ZeroNormal {
        /// Index of the point.
        index: usize,
        /// Its length.
        norm: f64,
    },
    /// Two consecutive normals are antiparallel: the rotation axis r_k of (6) is undefined.
    #[error("path points {index} and {next}: normals are antiparallel (angle {angle_deg:.3}°), the rotation axis of eq. (6) is undefined")]
    AntiparallelNormals {
        /// Index of the first point.
        index: usize,
        /// Index of the second point.
        next: usize,
        /// The angle between the two normals (degrees).
        angle_deg: f64,
    },
    /// The normal lies along the segment, so the plane Π_k of (9)–(10) is undefined.
    #[error("segment {index}: the normal is parallel to the segment direction, the plane of eq. (9) is undefined")]
    NormalAlongSegment {
        /// Index of the segment.
        index: usize,
    },
    /// A path file could not be read.
    #[error("cannot read path file {path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
    /// A line of a path CSV is malformed.
    #[error("{source_name}, line {line}: {message}")]
    Csv {
        /// The file name (or `"<string>"`).
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// A problem with the PPFC's parameters or set-up.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PpfcError {
    /// A parameter is out of range.
    #[error("invalid PPFC parameter `{field}`: {reason}")]
    InvalidParameter {
        /// The parameter's name (as in the config file).
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A scenario setting is outside its valid range: names the scenario file (when the setting
    /// was read from one), the TOML section and key, what would be valid and the value found,
    /// e.g. `scenario.toml: [plant] latency: must be in [0, 1] s, got 1e9`.
    #[error("{}[{section}] {key}: {reason}", .file.as_deref().map(|f| format!("{f}: ")).unwrap_or_default())]
    InvalidSetting {
        /// The scenario file the setting was read from; `None` for a setting made in code or
        /// given on the command line.
        file: Option<String>,
        /// The TOML section (`controller`, `plant`, …).
        section: &'static str,
        /// The key within the section (`horizon`, `latency`, …).
        key: &'static str,
        /// What is wrong: what would be valid, and the value found.
        reason: String,
    },
    /// The robot chain cannot drive the PPFC.
    #[error("the robot chain has {dof} joints; the decoupled PPFC needs at least 6")]
    TooFewJoints {
        /// Number of joints of the chain.
        dof: usize,
    },
    /// A state vector has the wrong length or a non-finite entry.
    #[error("invalid {what}: {reason}")]
    InvalidState {
        /// Which vector (`q0`, `qdot0`, `u0`).
        what: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The path is invalid.
    #[error(transparent)]
    Path(#[from] PathError),
    /// The simulated experiment's set-up or evaluation failed.
    #[error(transparent)]
    Experiment(#[from] crate::experiment::ExperimentError),
    /// A framework error (dimensions, constraints).
    #[error(transparent)]
    Core(#[from] mpc_core::CoreError),
}

impl PpfcError {
    /// The error with `file` named as the scenario file its setting was read from. Only
    /// [`PpfcError::InvalidSetting`] carries a file (one already named keeps its name); every
    /// other error comes back unchanged.
    pub fn in_file(self, file: &str) -> Self {
        match self {
            PpfcError::InvalidSetting {
                file: None,
                section,
                key,
                reason,
            } => PpfcError::InvalidSetting {
                file: Some(file.to_owned()),
                section,
                key,
                reason,
            },
            other => other,
        }
    }
}
