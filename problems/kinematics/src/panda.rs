//! The embedded Franka Emika Panda: URDF, limit side table and a ready pose.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

use crate::chain::Chain;

/// The Franka Emika Panda arm (without hand) as URDF, written from Franka's
/// published modified (Craig) Denavit–Hartenberg parameters: links
/// `panda_link0` … `panda_link8`, revolute joints `panda_joint1` …
/// `panda_joint7` about their z axes and the fixed flange joint
/// `panda_joint8` (0.107 m along the last z axis), with Franka's position
/// (rad) and velocity (rad/s) limits.
pub const PANDA_URDF: &str = include_str!("../urdf/panda.urdf");

/// Base link of the Panda chain (the robot's mounting flange frame).
pub const PANDA_BASE_LINK: &str = "panda_link0";

/// Tip link of the Panda chain (the flange the tool is mounted on).
pub const PANDA_TIP_LINK: &str = "panda_link8";

/// The name recorded as [`LimitSource::KnownRobot`](crate::LimitSource::KnownRobot)
/// for limits taken from [`PANDA_ACCELERATION_MAX`] and [`PANDA_JERK_MAX`].
pub const PANDA_ROBOT_NAME: &str = "Franka Emika Panda";

/// Number of Panda joints.
pub const PANDA_DOF: usize = 7;

/// Panda acceleration limits per joint (rad/s²), Franka's published values;
/// not representable in URDF 1.0, so kept here as a side table. A URDF chain
/// whose joints are `panda_joint1` … `panda_joint7` gets them where its URDF
/// gives none (see [`Chain::from_urdf_str`]).
pub const PANDA_ACCELERATION_MAX: [f64; PANDA_DOF] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];

/// Panda jerk limits per joint (rad/s³), Franka's published values; a side
/// table like [`PANDA_ACCELERATION_MAX`].
pub const PANDA_JERK_MAX: [f64; PANDA_DOF] =
    [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0];

/// The Panda "ready" configuration q = [0, −π/4, 0, −3π/4, 0, π/2, π/4] (rad):
/// elbow up, flange pointing straight down, within all position limits.
pub const PANDA_READY: [f64; PANDA_DOF] = [
    0.0,
    -FRAC_PI_4,
    0.0,
    -3.0 * FRAC_PI_4,
    0.0,
    FRAC_PI_2,
    FRAC_PI_4,
];

impl Chain {
    /// The embedded Panda from [`PANDA_BASE_LINK`] to [`PANDA_TIP_LINK`]
    /// (identity tool, so the tool frame is the flange), with Franka's
    /// position and velocity limits from [`PANDA_URDF`] and the acceleration
    /// and jerk side tables [`PANDA_ACCELERATION_MAX`], [`PANDA_JERK_MAX`]
    /// (recorded as [`LimitSource::KnownRobot`](crate::LimitSource::KnownRobot)
    /// of [`PANDA_ROBOT_NAME`]). Needs no file on disk.
    ///
    /// # Panics
    /// Never: the embedded URDF and tables are constants, checked by the
    /// crate's tests.
    pub fn panda() -> Chain {
        Chain::from_urdf_str(PANDA_URDF, PANDA_BASE_LINK, PANDA_TIP_LINK)
            .expect("the embedded Panda URDF and limit tables are valid")
    }
}
