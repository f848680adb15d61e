//! Per-joint position, velocity, acceleration and jerk limits.

use crate::error::{KinematicsError, LimitKind};
use crate::joint::JointKind;

/// Symmetric rate limits and position bounds of every joint, one entry per
/// joint in chain order (base to tip). Units are SI in the joint's coordinate:
/// rad, rad/s, rad/s², rad/s³ for rotational joints and m, m/s, m/s², m/s³
/// for prismatic joints.
///
/// Validity, checked by [`Chain::with_limits`](crate::Chain::with_limits):
/// - every table has one entry per joint;
/// - `position_min[i] ≤ position_max[i]`, both finite, except for continuous
///   joints, whose bounds may be infinite;
/// - `velocity_max[i]` is finite and positive;
/// - `acceleration_max[i]` and `jerk_max[i]` are positive, where
///   `f64::INFINITY` means "no limit known" (the value a chain read from a
///   URDF without such limits starts with).
#[derive(Debug, Clone, PartialEq)]
pub struct JointLimits {
    /// Lower position bound per joint (rad or m).
    pub position_min: Vec<f64>,
    /// Upper position bound per joint (rad or m).
    pub position_max: Vec<f64>,
    /// Largest speed per joint, `|q̇ᵢ| ≤ velocity_max[i]` (rad/s or m/s).
    pub velocity_max: Vec<f64>,
    /// Largest acceleration magnitude per joint (rad/s² or m/s²).
    pub acceleration_max: Vec<f64>,
    /// Largest jerk magnitude per joint (rad/s³ or m/s³).
    pub jerk_max: Vec<f64>,
}

impl JointLimits {
    /// Whether joint `index` has no position bound on either side (both infinite): a
    /// continuous joint, whose angle (rad) matters only modulo 2π, so that a robot may report
    /// it wrapped to any interval of 2π. False for an index out of range.
    pub fn is_unbounded(&self, index: usize) -> bool {
        matches!(
            (self.position_min.get(index), self.position_max.get(index)),
            (Some(lower), Some(upper)) if *lower == f64::NEG_INFINITY && *upper == f64::INFINITY
        )
    }

    /// Checks every table against the chain's joints.
    ///
    /// # Errors
    /// [`KinematicsError::LimitsLength`] for a table of the wrong length, and
    /// [`KinematicsError::InvalidLimit`] (naming joint index and name) for the
    /// first invalid entry.
    pub(crate) fn validate(
        &self,
        joint_names: &[String],
        joint_kinds: &[JointKind],
    ) -> Result<(), KinematicsError> {
        let expected = joint_names.len();
        for (table, values) in self.tables() {
            if values.len() != expected {
                return Err(KinematicsError::LimitsLength {
                    table,
                    expected,
                    actual: values.len(),
                });
            }
        }
        for (index, (name, kind)) in joint_names.iter().zip(joint_kinds).enumerate() {
            let invalid = |kind: LimitKind, detail: String| KinematicsError::InvalidLimit {
                index,
                joint: name.clone(),
                kind,
                detail,
            };
            let (lower, upper) = (self.position_min[index], self.position_max[index]);
            if lower.is_nan() || upper.is_nan() {
                return Err(invalid(
                    LimitKind::Position,
                    format!("bounds [{lower}, {upper}] are not numbers"),
                ));
            }
            if kind.has_position_limits() && !(lower.is_finite() && upper.is_finite()) {
                return Err(invalid(
                    LimitKind::Position,
                    format!("bounds [{lower}, {upper}] must be finite for a {kind:?} joint"),
                ));
            }
            if lower > upper {
                return Err(invalid(
                    LimitKind::Position,
                    format!("lower bound {lower} is greater than upper bound {upper}"),
                ));
            }
            let velocity = self.velocity_max[index];
            if !(velocity.is_finite() && velocity > 0.0) {
                return Err(invalid(
                    LimitKind::Velocity,
                    format!(
                        "{velocity} must be finite and > 0 (is the URDF <limit velocity> missing?)"
                    ),
                ));
            }
            for (limit_kind, value) in [
                (LimitKind::Acceleration, self.acceleration_max[index]),
                (LimitKind::Jerk, self.jerk_max[index]),
            ] {
                if value.is_nan() || value <= 0.0 {
                    return Err(invalid(
                        limit_kind,
                        format!("{value} must be > 0 (infinity means no limit)"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The tables with their field names, for error messages.
    fn tables(&self) -> [(&'static str, &[f64]); 5] {
        [
            ("position_min", &self.position_min),
            ("position_max", &self.position_max),
            ("velocity_max", &self.velocity_max),
            ("acceleration_max", &self.acceleration_max),
            ("jerk_max", &self.jerk_max),
        ]
    }
}
