//! Placing the tool on the first path point: a 5-DoF inverse kinematics, from the robot's own
//! seeds.

use std::f64::consts::PI;

use mpc_kinematics::Chain;
use nalgebra::{Vector3, Vector6};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use ppfc_control::pseudo_inverse_apply;
use ppfc_ocp::PpfcError;

/// Start seeds drawn for a robot without a known ready pose, besides the middle of its ranges.
pub const DRAWN_SEEDS: usize = 31;

/// The seeds [`place_tool_from_seeds`] starts from for `chain` (rad or m, one entry per joint):
/// the maker's ready pose when the chain is a known robot's ([`Chain::known_ready_pose`]: the
/// Panda's), otherwise the middle of every joint's range (0 for a continuous joint, whose range
/// has no middle) and [`DRAWN_SEEDS`] deterministic draws (a fixed-seed ChaCha8 stream) uniform
/// within ±min(half the range, π) of it, so that ranges beyond one turn do not repeat the same
/// angles.
pub fn start_seeds(chain: &Chain) -> Vec<Vec<f64>> {
    if let Some(ready) = chain.known_ready_pose() {
        return vec![ready.to_vec()];
    }
    let limits = chain.limits();
    let (centre, width): (Vec<f64>, Vec<f64>) = limits
        .position_min
        .iter()
        .zip(&limits.position_max)
        .map(|(lo, hi)| {
            if lo.is_finite() && hi.is_finite() {
                (0.5 * (lo + hi), (0.5 * (hi - lo)).min(PI))
            } else {
                (0.0, PI)
            }
        })
        .unzip();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut seeds = vec![centre.clone()];
    for _ in 0..DRAWN_SEEDS {
        seeds.push(
            centre
                .iter()
                .zip(&width)
                .map(|(c, w)| c + w * rng.random_range(-1.0..=1.0))
                .collect(),
        );
    }
    seeds
}

/// The smallest distance of `q` to a position limit, as a fraction of that joint's range (0 at
/// a limit, 0.5 in the middle); joints without a finite range do not count (infinity if none
/// has one).
pub fn limit_margin(chain: &Chain, q: &[f64]) -> f64 {
    let limits = chain.limits();
    q.iter()
        .zip(limits.position_min.iter().zip(&limits.position_max))
        .filter(|(_, (lo, hi))| lo.is_finite() && hi.is_finite() && hi > lo)
        .map(|(q, (lo, hi))| (q - lo).min(hi - q) / (hi - lo))
        .fold(f64::INFINITY, f64::min)
}

/// [`place_tool`] from every seed; of the configurations reached, the one with the largest
/// [`limit_margin`] (the first of equals).
///
/// # Errors
/// [`PpfcError::InvalidState`] naming the target and the number of seeds when no seed reaches
/// it (the point is out of the robot's reach with the tool axis along `axis`).
pub fn place_tool_from_seeds(
    chain: &Chain,
    seeds: &[Vec<f64>],
    position: &Vector3<f64>,
    axis: &Vector3<f64>,
) -> Result<Vec<f64>, PpfcError> {
    let mut best: Option<(f64, Vec<f64>)> = None;
    for seed in seeds {
        if let Ok(q) = place_tool(chain, seed, position, axis) {
            let margin = limit_margin(chain, &q);
            if best.as_ref().is_none_or(|(m, _)| margin > *m) {
                best = Some((margin, q));
            }
        }
    }
    best.map(|(_, q)| q).ok_or_else(|| {
        let axis = axis.normalize();
        PpfcError::InvalidState {
            what: "initial configuration",
            reason: format!(
                "the tool cannot reach ({:.4}, {:.4}, {:.4}) m in the base frame with its axis \
                 along ({:.3}, {:.3}, {:.3}) from any of {} start seeds: the first path point is \
                 out of this robot's reach (or only reached beyond a joint limit); place the \
                 surface where the robot reaches it ([surface] axis_origin, or a --path in the \
                 robot's base frame)",
                position.x,
                position.y,
                position.z,
                axis.x,
                axis.y,
                axis.z,
                seeds.len()
            ),
        }
    })
}

/// Joint positions (rad) that put the tool point at `position` (m) with its axis along `axis`
/// (unit), found by damped least squares from `seed`, staying within the joint limits. The
/// rotation about the axis is left free (the redundant sixth DoF of Section II).
///
/// # Errors
/// [`PpfcError::InvalidState`] when the target is not reached to 1e-9 m and 1e-9 rad within 200
/// iterations (out of reach, or at a joint limit).
pub fn place_tool(
    chain: &Chain,
    seed: &[f64],
    position: &Vector3<f64>,
    axis: &Vector3<f64>,
) -> Result<Vec<f64>, PpfcError> {
    let limits = chain.limits();
    let mut q = seed.to_vec();
    let mut step = vec![0.0; q.len()];
    let mut ws = chain.workspace();
    let target_axis = axis.normalize();
    for _ in 0..200 {
        chain
            .update(&q, &mut ws)
            .map_err(|e| PpfcError::InvalidState {
                what: "initial configuration",
                reason: e.to_string(),
            })?;
        let position_error = position - ws.position();
        let axis_error = ws.tool_axis().cross(&target_axis);
        let aligned = ws.tool_axis().dot(&target_axis) > 0.0;
        if position_error.norm() < 1e-9 && axis_error.norm() < 1e-9 && aligned {
            return Ok(q);
        }
        let axis_error = if aligned {
            axis_error
        } else {
            // Turn away from the antiparallel solution.
            axis_error + ws.rotation().column(0).into_owned()
        };
        let twist = Vector6::new(
            position_error.x,
            position_error.y,
            position_error.z,
            axis_error.x,
            axis_error.y,
            axis_error.z,
        );
        pseudo_inverse_apply(&ws, &twist, &mut step);
        let norm = step.iter().map(|s| s * s).sum::<f64>().sqrt();
        let scale = if norm > 0.2 { 0.2 / norm } else { 1.0 };
        for (l, (q, s)) in q.iter_mut().zip(&step).enumerate() {
            *q = (*q + scale * s).clamp(limits.position_min[l], limits.position_max[l]);
        }
    }
    Err(PpfcError::InvalidState {
        what: "initial configuration",
        reason: format!(
            "the tool cannot reach ({:.4}, {:.4}, {:.4}) m with axis ({:.3}, {:.3}, {:.3})",
            position.x, position.y, position.z, target_axis.x, target_axis.y, target_axis.z
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_kinematics::PANDA_READY;

    #[test]
    fn reaches_a_point_with_a_tilted_axis() {
        let chain = Chain::panda();
        let target = Vector3::new(0.45, 0.05, 0.35);
        let axis = Vector3::new(0.2, -0.1, -1.0).normalize();
        let q = place_tool(&chain, &PANDA_READY, &target, &axis).unwrap();
        let mut ws = chain.workspace();
        chain.update(&q, &mut ws).unwrap();
        assert!((ws.position() - target).norm() < 1e-9);
        assert!((ws.tool_axis() - axis).norm() < 1e-8);
    }

    /// The Panda under other joint names: no known robot, so no known ready pose.
    fn renamed_panda() -> Chain {
        let urdf = mpc_kinematics::PANDA_URDF.replace("panda_joint", "arm_joint");
        Chain::from_urdf_str(&urdf, "panda_link0", "panda_link8").unwrap()
    }

    #[test]
    fn a_known_robot_starts_from_its_ready_pose_and_others_from_their_ranges() {
        assert_eq!(start_seeds(&Chain::panda()), [PANDA_READY.to_vec()]);
        let chain = renamed_panda();
        let seeds = start_seeds(&chain);
        assert_eq!(seeds.len(), DRAWN_SEEDS + 1);
        let limits = chain.limits();
        for (j, q) in seeds[0].iter().enumerate() {
            assert_eq!(*q, 0.5 * (limits.position_min[j] + limits.position_max[j]));
        }
        for seed in &seeds {
            for (j, q) in seed.iter().enumerate() {
                assert!(*q >= limits.position_min[j] && *q <= limits.position_max[j]);
            }
        }
        assert_eq!(seeds, start_seeds(&chain), "the seeds are deterministic");
    }

    #[test]
    fn the_configuration_farthest_from_the_limits_is_kept() {
        let chain = renamed_panda();
        let target = Vector3::new(0.45, 0.05, 0.35);
        let axis = Vector3::new(0.2, -0.1, -1.0).normalize();
        let seeds = start_seeds(&chain);
        let q = place_tool_from_seeds(&chain, &seeds, &target, &axis).unwrap();
        let mut ws = chain.workspace();
        chain.update(&q, &mut ws).unwrap();
        assert!((ws.position() - target).norm() < 1e-9);
        let margin = limit_margin(&chain, &q);
        for seed in &seeds {
            if let Ok(other) = place_tool(&chain, seed, &target, &axis) {
                assert!(limit_margin(&chain, &other) <= margin);
            }
        }
        assert!(margin > 0.0);
        let far = Vector3::new(3.0, 0.0, 0.0);
        let error = place_tool_from_seeds(&chain, &seeds, &far, &Vector3::z()).unwrap_err();
        assert!(
            error.to_string().contains("from any of 32 start seeds"),
            "{error}"
        );
    }

    #[test]
    fn continuous_joints_count_for_no_margin() {
        let urdf = mpc_kinematics::PANDA_URDF.replace(
            "name=\"panda_joint1\" type=\"revolute\"",
            "name=\"panda_joint1\" type=\"continuous\"",
        );
        let chain = Chain::from_urdf_str(&urdf, "panda_link0", "panda_link8").unwrap();
        let mut q = PANDA_READY.to_vec();
        q[0] = 1e3;
        assert_eq!(limit_margin(&chain, &q), limit_margin(&chain, &PANDA_READY));
        let none = Chain::from_urdf_str(
            r#"<robot name="r"><link name="a"/><link name="b"/>
               <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
               <limit effort="1" velocity="1"/></joint></robot>"#,
            "a",
            "b",
        )
        .unwrap();
        assert_eq!(limit_margin(&none, &[5.0]), f64::INFINITY);
        assert_eq!(start_seeds(&none)[0], [0.0]);
    }

    #[test]
    fn an_unreachable_point_is_an_error() {
        let chain = Chain::panda();
        let far = Vector3::new(3.0, 0.0, 0.0);
        assert!(place_tool(&chain, &PANDA_READY, &far, &Vector3::z()).is_err());
    }
}
