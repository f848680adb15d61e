//! Placing the tool on the first path point: a 5-DoF inverse kinematics.

use mpc_kinematics::Chain;
use nalgebra::{Vector3, Vector6};

use crate::decoupling::pseudo_inverse_apply;
use crate::error::PpfcError;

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

    #[test]
    fn an_unreachable_point_is_an_error() {
        let chain = Chain::panda();
        let far = Vector3::new(3.0, 0.0, 0.0);
        assert!(place_tool(&chain, &PANDA_READY, &far, &Vector3::z()).is_err());
    }
}
