//! Typed errors of the PPFC crate.

use std::path::PathBuf;

use thiserror::Error;

/// What is wrong with a desired path (positions P_d and normals N_d). Point indices are 0-based
/// in the order given, before duplicates are merged; errors of a path read from CSV come wrapped
/// in [`PathError::CsvValue`], which adds the file and line.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PathError {
    /// Fewer than two distinct points remain.
    #[error("a desired path needs at least two distinct points, got {found}")]
    TooFewPoints {
        /// Number of distinct points found.
        found: usize,
    },
    /// More points than the validation allows.
    #[error(
        "the path has {found} points, more than the {limit} allowed (PathValidation::max_points)"
    )]
    TooManyPoints {
        /// Number of points given.
        found: usize,
        /// The limit.
        limit: usize,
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
    #[error("path point {index}: {field} is not finite ({value}); expected a finite number")]
    NonFinite {
        /// Index of the point.
        index: usize,
        /// Which coordinate (`x`, `y`, `z`, `nx`, `ny`, `nz`).
        field: &'static str,
        /// The bad value.
        value: f64,
    },
    /// A position coordinate is beyond the validation's bound.
    #[error("path point {index}: {field} = {value:e} m is beyond ±{limit} m (PathValidation::max_coordinate)")]
    CoordinateOutOfRange {
        /// Index of the point.
        index: usize,
        /// Which coordinate (`x`, `y`, `z`).
        field: &'static str,
        /// The bad value (m).
        value: f64,
        /// The bound (m).
        limit: f64,
    },
    /// A normal has (near) zero length, so it gives no direction.
    #[error("path point {index}: the normal has length {norm:e}, too short to give a direction (nx,ny,nz must have a length of at least 1e-9)")]
    ZeroNormal {
        /// Index of the point.
        index: usize,
        /// Its length.
        norm: f64,
    },
    /// A normal is implausibly long: a corrupted or mis-scaled value.
    #[error("path point {index}: the normal has length {norm:e}, longer than the {limit:e} accepted for (nx,ny,nz)")]
    NormalTooLong {
        /// Index of the point.
        index: usize,
        /// Its length (computed without overflow; infinite only beyond the range of `f64`).
        norm: f64,
        /// The largest length accepted.
        limit: f64,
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
    /// A point's normal is too close to the line of an adjacent segment: a surface normal is
    /// perpendicular to a path on the surface.
    #[error("path point {index}: the normal is {angle_deg:.3}° from the line of segment {segment}; it must be at least {limit_deg}° from the adjacent segments (within {}° of perpendicular to the path)", 90.0 - limit_deg)]
    NormalNearSegment {
        /// Index of the point.
        index: usize,
        /// Index of the segment (from distinct point `segment` to the next).
        segment: usize,
        /// The angle between the normal and the segment's line (degrees, in [0, 90]).
        angle_deg: f64,
        /// The smallest angle allowed (degrees).
        limit_deg: f64,
    },
    /// The normal interpolated by eq. (7) between two acceptable end normals passes too close to
    /// the segment's line (the end normals lie on either side of it).
    #[error("segment {segment} (path points {index} to {next}): the normal interpolated by eq. (7) comes within {angle_deg:.3}° of the segment's line; it must stay at least {limit_deg}° from it")]
    InterpolatedNormalNearSegment {
        /// Index of the segment.
        segment: usize,
        /// Index of its first point.
        index: usize,
        /// Index of its last point.
        next: usize,
        /// The smallest angle found between the interpolated normal and the line (degrees).
        angle_deg: f64,
        /// The smallest angle allowed (degrees).
        limit_deg: f64,
    },
    /// A limit of the path validation is out of range.
    #[error("invalid path validation `{field}`: {reason}")]
    InvalidValidation {
        /// The field of the validation.
        field: &'static str,
        /// What is wrong.
        reason: String,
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
    /// A value read from a path CSV is invalid: `error` names the point, this names the line.
    #[error("{source_name}, line {line}: {error}")]
    CsvValue {
        /// The file name.
        source_name: String,
        /// 1-based line number of the (first) offending point.
        line: usize,
        /// The validation error, with 0-based point indices.
        error: Box<PathError>,
    },
    /// A path CSV holds fewer than two distinct points.
    #[error("{source_name}: a desired path needs at least two distinct points, got {distinct} from {data_lines} data line(s) (one point `x,y,z,nx,ny,nz` per line, m)")]
    CsvTooFewPoints {
        /// The file name.
        source_name: String,
        /// Number of data lines (not blank, comment or header).
        data_lines: usize,
        /// Number of distinct points among them.
        distinct: usize,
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
    #[error("the robot chain has {dof} joints; the decoupled PPFC needs at least 6: five task DoFs under MPC (position across and along the path, the tool axis' two angles) plus the translation along the tool axis owned by the external controller (choose a base and tip link with six or more movable joints between them)")]
    TooFewJoints {
        /// Number of joints of the chain.
        dof: usize,
    },
    /// The robot chain has more joints than the PPFC can solve for in real time.
    #[error("the robot chain has {dof} joints; the PPFC takes at most {max} (its OCP grows with h_p·n and would not be solved within a control cycle)")]
    TooManyJoints {
        /// Number of joints of the chain.
        dof: usize,
        /// The largest number allowed.
        max: usize,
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
    Experiment(#[from] crate::experiment_error::ExperimentError),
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
