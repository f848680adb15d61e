//! Shared fixtures: the mixed test chain, seeded random configurations and
//! pose evaluation.

use std::f64::consts::PI;

use mpc_kinematics::{Chain, KinematicsWorkspace};
use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The second test robot: prismatic joints, non-z and non-unit axes, fixed
/// joints in between, a fixed joint above `base` and a side branch.
pub const MIXED_URDF: &str = include_str!("../data/mixed_chain.urdf");

/// Path of [`MIXED_URDF`] on disk, for loaders that need a file.
pub const MIXED_URDF_PATH: &str =
    concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mixed_chain.urdf");

/// Path of the embedded Panda URDF on disk.
pub const PANDA_URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/panda.urdf");

/// A tool transform with translation and rotation, like an offset nozzle.
pub fn nozzle() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.02, -0.01, 0.12),
        UnitQuaternion::from_euler_angles(0.3, -0.4, 0.2),
    )
}

/// The mixed chain from `base` to `tip`, without tool.
pub fn mixed_chain(base: &str, tip: &str) -> Chain {
    Chain::from_urdf_str(MIXED_URDF, base, tip).expect("mixed test URDF is valid")
}

/// A reproducible random source.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A configuration strictly inside the position limits (continuous joints in
/// [−π, π)).
pub fn random_q(chain: &Chain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let limits = chain.limits();
    limits
        .position_min
        .iter()
        .zip(&limits.position_max)
        .map(|(&lower, &upper)| {
            if lower.is_finite() && upper.is_finite() {
                rng.random_range(lower..upper)
            } else {
                rng.random_range(-PI..PI)
            }
        })
        .collect()
}

/// Joint velocities within the velocity limits.
pub fn random_qdot(chain: &Chain, rng: &mut ChaCha8Rng) -> Vec<f64> {
    chain
        .limits()
        .velocity_max
        .iter()
        .map(|&limit| rng.random_range(-limit..limit))
        .collect()
}

/// Tool position and rotation at `q`.
pub fn pose(
    chain: &Chain,
    ws: &mut KinematicsWorkspace,
    q: &[f64],
) -> (Vector3<f64>, Matrix3<f64>) {
    chain.update(q, ws).expect("q has the chain's length");
    (*ws.position(), *ws.rotation())
}

/// Largest absolute entry of a difference, for error messages.
pub fn max_abs<I: IntoIterator<Item = f64>>(values: I) -> f64 {
    values
        .into_iter()
        .fold(0.0, |acc, value| acc.max(value.abs()))
}
