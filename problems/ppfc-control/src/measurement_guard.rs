//! Plausibility of the measured joint positions: a reading no robot can produce is an event that
//! leads to braking, never a solve on garbage.

use std::f64::consts::{PI, TAU};

use mpc_kinematics::JointLimits;
use serde::{Deserialize, Serialize};

use ppfc_ocp::validation::{setting, within};
use ppfc_ocp::PpfcError;

/// Largest reading (rad) accepted from a joint with no position limit: 159,155 turns. Beyond it
/// the reading has lost the precision a command needs (its ulp grows with its size), so it is
/// taken as a fault, not as an angle.
pub const MAX_CONTINUOUS_ANGLE: f64 = 1e6;

/// Settings of the [`MeasurementGuard`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MeasurementGuardSettings {
    /// How far (rad or m) a reading may lie beyond a joint's position range and still be taken as
    /// a measurement. Default 0.1 rad: a joint that really is there has broken through its
    /// limits (the Panda stops itself well before), so the reading or the robot is broken.
    /// Valid: [0, 1] rad.
    pub position_tolerance: f64,
    /// Factor on q̇_max·∆t for the largest change of a reading from the previous accepted one:
    /// no joint moves faster than its velocity limit. Default 1.5. Valid: [1, 100].
    pub jump_factor: f64,
    /// Allowance (rad or m) added to the largest change, for measurement noise. Default 0.01 rad
    /// (5000 times the default scenario's 2 µrad encoder noise). Valid: [0, 1] rad.
    pub jump_allowance: f64,
}

impl Default for MeasurementGuardSettings {
    fn default() -> Self {
        Self {
            position_tolerance: 0.1,
            jump_factor: 1.5,
            jump_allowance: 0.01,
        }
    }
}

impl MeasurementGuardSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[measurement]`, the bad key and its valid range.
    pub fn validate(&self) -> Result<(), PpfcError> {
        const SECTION: &str = "measurement";
        within(
            self.position_tolerance,
            (0.0, 1.0),
            "rad",
            setting(SECTION, "position_tolerance"),
        )?;
        within(
            self.jump_factor,
            (1.0, 100.0),
            "",
            setting(SECTION, "jump_factor"),
        )?;
        within(
            self.jump_allowance,
            (0.0, 1.0),
            "rad",
            setting(SECTION, "jump_allowance"),
        )?;
        Ok(())
    }
}

/// Why a reading was not taken as a measurement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Implausible {
    /// The reading has the wrong number of entries.
    WrongLength,
    /// Joint `joint`'s reading is NaN or infinite.
    NonFinite {
        /// The joint's index.
        joint: usize,
    },
    /// Joint `joint`'s reading lies beyond its position range by more than the tolerance.
    BeyondRange {
        /// The joint's index.
        joint: usize,
    },
    /// Joint `joint`'s reading moved more since the previous accepted one than the joint can
    /// move in one period.
    Jump {
        /// The joint's index.
        joint: usize,
    },
}

impl Implausible {
    /// The reason's name (snake case, as in `events.csv`).
    pub fn name(&self) -> &'static str {
        match self {
            Implausible::WrongLength => "wrong_length",
            Implausible::NonFinite { .. } => "non_finite",
            Implausible::BeyondRange { .. } => "beyond_range",
            Implausible::Jump { .. } => "jump",
        }
    }
}

/// Checks each reading of the joint positions against the joint ranges and against the previous
/// accepted reading; keeps the last accepted one, which a controlled stop uses in place of an
/// implausible reading.
///
/// # Continuous joints
/// A joint without a position bound on either side ([`JointLimits::is_unbounded`]: a continuous
/// joint) may be reported wrapped to any interval of 2π, as robot drivers do (e.g. (−π, π] or
/// a multi-turn counter that resets): its change since the last accepted reading is taken
/// modulo 2π, so a wrap is neither a jump nor a velocity. The readings are passed on as they
/// are: everything downstream depends on such a joint's angle only modulo 2π (the forward
/// kinematics; the OCP and the limit stage, which bound no position of it).
///
/// # Allocation
/// n entries at construction; [`MeasurementGuard::check`] does not allocate.
#[derive(Debug, Clone)]
pub struct MeasurementGuard {
    settings: MeasurementGuardSettings,
    limits: JointLimits,
    last: Vec<f64>,
    has_last: bool,
    /// Periods since the last accepted reading (1 right after one).
    periods: usize,
}

impl MeasurementGuard {
    /// A guard for a robot with `limits`, with no reading accepted yet.
    pub fn new(limits: JointLimits, settings: MeasurementGuardSettings) -> Self {
        let n = limits.velocity_max.len();
        Self {
            settings,
            limits,
            last: vec![0.0; n],
            has_last: false,
            periods: 1,
        }
    }

    /// Replaces the joint limits the readings are checked against, keeping the last accepted
    /// reading (a table of another length restarts the history).
    pub fn set_limits(&mut self, limits: JointLimits) {
        if limits.velocity_max.len() != self.last.len() {
            self.last = vec![0.0; limits.velocity_max.len()];
            self.has_last = false;
            self.periods = 1;
        }
        self.limits = limits;
    }

    /// The last accepted reading (rad), if any.
    pub fn last_accepted(&self) -> Option<&[f64]> {
        self.has_last.then_some(self.last.as_slice())
    }

    /// Checks the reading `q` (rad) taken `dt` (s) after the previous one; an accepted reading
    /// becomes the reference for the next. The largest change allowed grows with the periods
    /// since the last accepted reading, so a run of refused readings does not lock the guard.
    ///
    /// # Errors
    /// What makes the reading implausible (the first joint found).
    pub fn check(&mut self, q: &[f64], dt: f64) -> Result<(), Implausible> {
        if q.len() != self.last.len() {
            return Err(Implausible::WrongLength);
        }
        let periods = self.periods as f64;
        self.periods = self.periods.saturating_add(1);
        let l = &self.limits;
        let s = &self.settings;
        for (joint, value) in q.iter().enumerate() {
            if !value.is_finite() {
                return Err(Implausible::NonFinite { joint });
            }
            let beyond = (l.position_min[joint] - value).max(value - l.position_max[joint]);
            let unbounded = l.is_unbounded(joint);
            if beyond > s.position_tolerance || (unbounded && value.abs() > MAX_CONTINUOUS_ANGLE) {
                return Err(Implausible::BeyondRange { joint });
            }
            if self.has_last {
                let largest =
                    s.jump_factor * l.velocity_max[joint] * dt * periods + s.jump_allowance;
                let change = value - self.last[joint];
                let change = if unbounded {
                    // A continuous joint's reading may wrap (by a multiple of 2π): its change
                    // is taken in (−π, π].
                    let wrapped = change.rem_euclid(TAU);
                    if wrapped > PI {
                        wrapped - TAU
                    } else {
                        wrapped
                    }
                } else {
                    change
                };
                if change.is_nan() || change.abs() > largest {
                    return Err(Implausible::Jump { joint });
                }
            }
        }
        self.last.copy_from_slice(q);
        self.has_last = true;
        self.periods = 1;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn readings_no_robot_can_produce_are_refused() {
        let limits = mpc_kinematics::Chain::panda().limits().clone();
        let mut guard = MeasurementGuard::new(limits.clone(), MeasurementGuardSettings::default());
        let mut q = mpc_kinematics::PANDA_READY.to_vec();
        assert_eq!(guard.check(&q, 0.01), Ok(()));
        // 0.05 rad in 10 ms is 5 rad/s: beyond the Panda's 2.61 rad/s for joint 5.
        q[4] = mpc_kinematics::PANDA_READY[4] + 0.05;
        assert_eq!(guard.check(&q, 0.01), Err(Implausible::Jump { joint: 4 }));
        q[4] = 1e10;
        assert_eq!(
            guard.check(&q, 0.01),
            Err(Implausible::BeyondRange { joint: 4 })
        );
        q[4] = f64::NAN;
        assert_eq!(
            guard.check(&q, 0.01),
            Err(Implausible::NonFinite { joint: 4 })
        );
        // The last accepted reading is kept; a move at the joint's speed limit over the four
        // periods since it is accepted.
        assert_eq!(
            guard.last_accepted().unwrap()[4],
            mpc_kinematics::PANDA_READY[4]
        );
        q[4] = mpc_kinematics::PANDA_READY[4] + limits.velocity_max[4] * 0.04;
        assert_eq!(guard.check(&q, 0.01), Ok(()));
        assert_eq!(guard.check(&q[..3], 0.01), Err(Implausible::WrongLength));
        // Four refused readings, then one where joint 5 moved at its limit for five periods:
        // accepted (the allowance grows with the periods since the last accepted reading).
        let accepted = q[4];
        for _ in 0..4 {
            q[4] = f64::NAN;
            assert!(guard.check(&q, 0.01).is_err());
        }
        q[4] = accepted + limits.velocity_max[4] * 0.05;
        assert_eq!(guard.check(&q, 0.01), Ok(()));
    }

    #[test]
    fn bad_settings_are_named() {
        let bad = MeasurementGuardSettings {
            jump_factor: 0.5,
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("jump_factor"));
    }

    #[test]
    fn a_continuous_joint_may_wrap_but_not_run_off_to_any_size() {
        let mut limits = mpc_kinematics::Chain::panda().limits().clone();
        limits.position_min[0] = f64::NEG_INFINITY;
        limits.position_max[0] = f64::INFINITY;
        let mut guard = MeasurementGuard::new(limits.clone(), MeasurementGuardSettings::default());
        let mut q = mpc_kinematics::PANDA_READY.to_vec();
        assert_eq!(guard.check(&q, 0.01), Ok(()));
        q[0] += 3.0 * TAU + 1e-3;
        assert_eq!(guard.check(&q, 0.01), Ok(()), "a wrap by three turns");
        q[0] = -3.0 * TAU + 1e-3;
        assert_eq!(guard.check(&q, 0.01), Ok(()), "and back");
        for huge in [1e300, -1.7e308, 2.0 * MAX_CONTINUOUS_ANGLE] {
            let mut fresh =
                MeasurementGuard::new(limits.clone(), MeasurementGuardSettings::default());
            q[0] = huge;
            assert_eq!(
                fresh.check(&q, 0.01),
                Err(Implausible::BeyondRange { joint: 0 }),
                "{huge}"
            );
        }
        q[0] = MAX_CONTINUOUS_ANGLE;
        let mut fresh = MeasurementGuard::new(limits, MeasurementGuardSettings::default());
        assert_eq!(fresh.check(&q, 0.01), Ok(()));
        q[0] = MAX_CONTINUOUS_ANGLE - 1.0;
        assert_eq!(fresh.check(&q, 0.01), Err(Implausible::Jump { joint: 0 }));
    }
}
