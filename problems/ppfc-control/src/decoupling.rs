//! Blocks (c) and (d) of Fig. 4: removing the PPFC's tool translation along n, and mapping the
//! external controller's translation along n to joint velocities.

use mpc_kinematics::KinematicsWorkspace;
use nalgebra::{Matrix6, Vector3, Vector6};

/// Damping of the pseudo-inverse near singular configurations (m², rad²): J⁺ = Jᵀ(JJᵀ + δ²I)⁻¹.
const PSEUDO_INVERSE_DAMPING: f64 = 1e-10;

/// `out = J⁺ twist` for the 6 × n geometric Jacobian of the last kinematics update (twist = [v; ω]
/// in m/s, rad/s, base frame), with a small damping for robustness. No allocation.
///
/// Returns `false` (leaving `out` zero) when JJᵀ cannot be factorised.
pub fn pseudo_inverse_apply(
    kinematics: &KinematicsWorkspace,
    twist: &Vector6<f64>,
    out: &mut [f64],
) -> bool {
    let jp = kinematics.linear_jacobian_columns();
    let jr = kinematics.angular_jacobian_columns();
    let mut gram = Matrix6::identity() * PSEUDO_INVERSE_DAMPING;
    for (p, r) in jp.iter().zip(jr) {
        let column = Vector6::new(p.x, p.y, p.z, r.x, r.y, r.z);
        gram += column * column.transpose();
    }
    out.fill(0.0);
    let Some(cholesky) = gram.cholesky() else {
        return false;
    };
    let y = cholesky.solve(twist);
    for (o, (p, r)) in out.iter_mut().zip(jp.iter().zip(jr)) {
        *o = p.dot(&y.fixed_rows::<3>(0)) + r.dot(&y.fixed_rows::<3>(3));
    }
    true
}

/// The tool's linear velocity J_p q̇ (m/s, base frame) for the joint velocities `velocity`
/// (rad/s or m/s) at the configuration of the last kinematics update.
pub fn tool_linear_velocity(kinematics: &KinematicsWorkspace, velocity: &[f64]) -> Vector3<f64> {
    kinematics
        .linear_jacobian_columns()
        .iter()
        .zip(velocity)
        .map(|(column, rate)| column * *rate)
        .sum()
}

/// Block (c): q̇_f = q̇′_f − J⁺ [n nᵀ J_p q̇′_f; 0], which removes the tool translation along the
/// tool axis n and leaves every other tool velocity unchanged (the "selection matrix" form; the
/// errata's notes report that removing the component along Jₚᵀn in joint space also changes the
/// angular velocity and made the loop oscillate). In place. Returns `false` on a singular J.
pub fn remove_normal_translation(
    kinematics: &KinematicsWorkspace,
    axis: &Vector3<f64>,
    velocity: &mut [f64],
    scratch: &mut [f64],
) -> bool {
    let tool_velocity = tool_linear_velocity(kinematics, velocity);
    let along = axis * axis.dot(&tool_velocity);
    let twist = Vector6::new(along.x, along.y, along.z, 0.0, 0.0, 0.0);
    if !pseudo_inverse_apply(kinematics, &twist, scratch) {
        return false;
    }
    for (v, s) in velocity.iter_mut().zip(scratch.iter()) {
        *v -= s;
    }
    true
}

/// Block (d)'s redundancy resolution: the minimum-norm joint velocity q̇_ec = J⁺ [n s; 0] giving
/// a tool translation `speed` (m/s) along n and no angular velocity (J_r q̇_ec = 0). Returns
/// `false` on a singular J.
pub fn normal_translation(
    kinematics: &KinematicsWorkspace,
    axis: &Vector3<f64>,
    speed: f64,
    out: &mut [f64],
) -> bool {
    let v = axis * speed;
    pseudo_inverse_apply(kinematics, &Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0), out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mpc_kinematics::{Chain, PANDA_READY};

    fn tool_twist(ws: &KinematicsWorkspace, qdot: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        let v = ws
            .linear_jacobian_columns()
            .iter()
            .zip(qdot)
            .map(|(c, r)| c * *r)
            .sum();
        let w = ws
            .angular_jacobian_columns()
            .iter()
            .zip(qdot)
            .map(|(c, r)| c * *r)
            .sum();
        (v, w)
    }

    #[test]
    fn block_c_removes_only_the_normal_translation() {
        let chain = Chain::panda();
        let mut ws = chain.workspace();
        let q: Vec<f64> = PANDA_READY
            .iter()
            .enumerate()
            .map(|(i, q)| q + 0.05 * i as f64)
            .collect();
        chain.update(&q, &mut ws).unwrap();
        let n = ws.tool_axis();
        let original = [0.1, -0.2, 0.05, 0.3, -0.1, 0.2, 0.4];
        let mut projected = original;
        let mut scratch = [0.0; 7];
        assert!(remove_normal_translation(
            &ws,
            &n,
            &mut projected,
            &mut scratch
        ));
        let (v0, w0) = tool_twist(&ws, &original);
        let (v1, w1) = tool_twist(&ws, &projected);
        assert!(n.dot(&v1).abs() < 1e-9);
        assert!(((v0 - n * n.dot(&v0)) - v1).norm() < 1e-9);
        assert!((w0 - w1).norm() < 1e-9);
    }

    #[test]
    fn block_d_moves_along_n_only() {
        let chain = Chain::panda();
        let mut ws = chain.workspace();
        chain.update(&PANDA_READY, &mut ws).unwrap();
        let n = ws.tool_axis();
        let mut qdot = [0.0; 7];
        assert!(normal_translation(&ws, &n, 2e-3, &mut qdot));
        let (v, w) = tool_twist(&ws, &qdot);
        assert!((v - n * 2e-3).norm() < 1e-10);
        assert!(w.norm() < 1e-10);
    }
}
