//! The Jacobian against central finite differences of the pose, and
//! ∂(J q̇)/∂q against central finite differences of J(q) q̇.

use mpc_kinematics::Chain;
use nalgebra::{DVector, Matrix3xX, Matrix6xX, Vector3, Vector6};

use crate::support::{max_abs, mixed_chain, nozzle, pose, random_q, random_qdot, rng};

/// Central-difference step (rad or m).
const STEP: f64 = 1e-6;
/// Allowed difference between analytic and finite-difference derivatives.
const TOLERANCE: f64 = 1e-7;
/// Random (q, q̇) samples per chain.
const SAMPLES: usize = 100;

/// The chains under test: the Panda bare and with a nozzle, and the mixed
/// chain from its root and from a link below a fixed joint, with a nozzle.
fn chains() -> Vec<(&'static str, Chain)> {
    vec![
        ("panda", Chain::panda()),
        ("panda + nozzle", Chain::panda().with_tool(nozzle())),
        ("mixed world→flange", mixed_chain("world", "flange")),
        (
            "mixed world→flange + nozzle",
            mixed_chain("world", "flange").with_tool(nozzle()),
        ),
        (
            "mixed base→flange + nozzle",
            mixed_chain("base", "flange").with_tool(nozzle()),
        ),
        ("mixed link1→link5", mixed_chain("link1", "link5")),
    ]
}

fn shifted(q: &[f64], joint: usize, delta: f64) -> Vec<f64> {
    let mut shifted = q.to_vec();
    shifted[joint] += delta;
    shifted
}

/// [v; ω] per unit q_l by central differences of the pose; ω from
/// the skew part of R(q + h e_l) R(q − h e_l)ᵀ over 2h.
fn finite_difference_jacobian(chain: &Chain, q: &[f64]) -> Matrix6xX<f64> {
    let mut ws = chain.workspace();
    let mut jacobian = Matrix6xX::zeros(chain.dof());
    for joint in 0..chain.dof() {
        let (p_plus, r_plus) = pose(chain, &mut ws, &shifted(q, joint, STEP));
        let (p_minus, r_minus) = pose(chain, &mut ws, &shifted(q, joint, -STEP));
        let linear = (p_plus - p_minus) / (2.0 * STEP);
        // R(q + h e_l) R(q − h e_l)ᵀ ≈ exp(2h [ω]×); its skew part is sin θ ≈ θ,
        // well conditioned (acos of the trace is not, at θ ~ 1e-6).
        let rotation = r_plus * r_minus.transpose();
        let skew = (rotation - rotation.transpose()) / 2.0;
        let angular = Vector3::new(skew[(2, 1)], skew[(0, 2)], skew[(1, 0)]) / (2.0 * STEP);
        jacobian.column_mut(joint).copy_from(&Vector6::new(
            linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
        ));
    }
    jacobian
}

/// ∂(Jp q̇)/∂q and ∂(Jr q̇)/∂q by central differences of J(q) q̇.
fn finite_difference_rate_derivative(
    chain: &Chain,
    q: &[f64],
    qdot: &[f64],
) -> (Matrix3xX<f64>, Matrix3xX<f64>) {
    let mut ws = chain.workspace();
    let qdot = DVector::from_column_slice(qdot);
    let mut linear = Matrix3xX::zeros(chain.dof());
    let mut angular = Matrix3xX::zeros(chain.dof());
    for joint in 0..chain.dof() {
        chain.update(&shifted(q, joint, STEP), &mut ws).unwrap();
        let plus = ws.jacobian() * &qdot;
        chain.update(&shifted(q, joint, -STEP), &mut ws).unwrap();
        let minus = ws.jacobian() * &qdot;
        let difference = (plus - minus) / (2.0 * STEP);
        linear
            .column_mut(joint)
            .copy_from(&difference.fixed_rows::<3>(0));
        angular
            .column_mut(joint)
            .copy_from(&difference.fixed_rows::<3>(3));
    }
    (linear, angular)
}

#[test]
fn jacobian_matches_finite_differences_of_the_pose() {
    let mut rng = rng(10);
    for (name, chain) in chains() {
        let mut ws = chain.workspace();
        for _ in 0..SAMPLES {
            let q = random_q(&chain, &mut rng);
            chain.update(&q, &mut ws).unwrap();
            let numeric = finite_difference_jacobian(&chain, &q);
            let error = max_abs((ws.jacobian() - &numeric).iter().copied());
            assert!(error < TOLERANCE, "{name}, q = {q:?}: error {error:e}");
        }
    }
}

#[test]
fn rate_derivative_matches_finite_differences_of_jacobian_times_qdot() {
    let mut rng = rng(11);
    for (name, chain) in chains() {
        let mut ws = chain.workspace();
        for _ in 0..SAMPLES {
            let q = random_q(&chain, &mut rng);
            let qdot = random_qdot(&chain, &mut rng);
            chain.update(&q, &mut ws).unwrap();
            chain.jacobian_rate_derivative(&qdot, &mut ws).unwrap();
            let (linear, angular) = finite_difference_rate_derivative(&chain, &q, &qdot);
            let error_linear = max_abs((ws.linear_rate_derivative() - &linear).iter().copied());
            let error_angular = max_abs((ws.angular_rate_derivative() - &angular).iter().copied());
            assert!(
                error_linear < TOLERANCE && error_angular < TOLERANCE,
                "{name}, q = {q:?}, qdot = {qdot:?}: errors {error_linear:e}, {error_angular:e}"
            );
        }
    }
}

/// The column rules of the issue, written out per (j, l) pair, give the same
/// matrices as the O(n) running-sum evaluation.
#[test]
fn rate_derivative_equals_the_explicit_column_rules() {
    let mut rng = rng(12);
    for (name, chain) in chains() {
        let mut ws = chain.workspace();
        for _ in 0..20 {
            let q = random_q(&chain, &mut rng);
            let qdot = random_qdot(&chain, &mut rng);
            chain.update(&q, &mut ws).unwrap();
            chain.jacobian_rate_derivative(&qdot, &mut ws).unwrap();
            let jp = ws.linear_jacobian_columns();
            let jr = ws.angular_jacobian_columns();
            let n = chain.dof();
            let mut linear = Matrix3xX::zeros(n);
            let mut angular = Matrix3xX::zeros(n);
            for l in 0..n {
                let mut column_linear = Vector3::zeros();
                let mut column_angular = Vector3::zeros();
                for j in 0..n {
                    let d_jp = if j >= l {
                        jr[l].cross(&jp[j])
                    } else {
                        jr[j].cross(&jp[l])
                    };
                    let d_jr = if l < j {
                        jr[l].cross(&jr[j])
                    } else {
                        Vector3::zeros()
                    };
                    column_linear += d_jp * qdot[j];
                    column_angular += d_jr * qdot[j];
                }
                linear.set_column(l, &column_linear);
                angular.set_column(l, &column_angular);
            }
            let error = max_abs(
                (ws.linear_rate_derivative() - linear)
                    .iter()
                    .chain((ws.angular_rate_derivative() - angular).iter())
                    .copied(),
            );
            assert!(error < 1e-13, "{name}: error {error:e}");
        }
    }
}

#[test]
fn jacobian_views_and_tool_velocity_are_consistent() {
    let mut rng = rng(13);
    for (name, chain) in chains() {
        let mut ws = chain.workspace();
        let q = random_q(&chain, &mut rng);
        let qdot = random_qdot(&chain, &mut rng);
        chain.update(&q, &mut ws).unwrap();
        chain.jacobian_rate_derivative(&qdot, &mut ws).unwrap();
        let jacobian = ws.jacobian().clone();
        for (j, kind) in chain.joint_kinds().iter().enumerate() {
            let column = jacobian.column(j);
            assert_eq!(column.fixed_rows::<3>(0), ws.linear_jacobian_columns()[j]);
            assert_eq!(column.fixed_rows::<3>(3), ws.angular_jacobian_columns()[j]);
            assert!((ws.joint_axes()[j].norm() - 1.0).abs() < 1e-12, "{name}");
            if !kind.is_rotational() {
                assert_eq!(ws.angular_jacobian_columns()[j], Vector3::zeros());
            }
        }
        let twist = &jacobian * DVector::from_column_slice(&qdot);
        let error = max_abs(
            (twist.fixed_rows::<3>(0) - ws.linear_velocity())
                .iter()
                .chain((twist.fixed_rows::<3>(3) - ws.angular_velocity()).iter())
                .copied(),
        );
        assert!(error < 1e-13, "{name}: error {error:e}");
    }
}
