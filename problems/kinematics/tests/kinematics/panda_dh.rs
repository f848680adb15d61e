//! The embedded Panda against an independent modified-DH implementation, and
//! its metadata.

use std::f64::consts::FRAC_PI_2;

use mpc_kinematics::{
    Chain, JointKind, LimitSource, PANDA_ACCELERATION_MAX, PANDA_DOF, PANDA_JERK_MAX, PANDA_READY,
    PANDA_ROBOT_NAME,
};
use nalgebra::{Matrix3, Matrix4, Vector3};

use crate::support::{max_abs, nozzle, pose, random_q, rng};

const DH_A: [f64; 7] = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088];
const DH_D: [f64; 7] = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0];
const DH_ALPHA: [f64; 7] = [
    0.0, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2, -FRAC_PI_2, FRAC_PI_2, FRAC_PI_2,
];
const FLANGE_D: f64 = 0.107;

fn rot_x(angle: f64) -> Matrix4<f64> {
    let (s, c) = angle.sin_cos();
    Matrix4::new(
        1.0, 0.0, 0.0, 0.0, //
        0.0, c, -s, 0.0, //
        0.0, s, c, 0.0, //
        0.0, 0.0, 0.0, 1.0,
    )
}

fn rot_z(angle: f64) -> Matrix4<f64> {
    let (s, c) = angle.sin_cos();
    Matrix4::new(
        c, -s, 0.0, 0.0, //
        s, c, 0.0, 0.0, //
        0.0, 0.0, 1.0, 0.0, //
        0.0, 0.0, 0.0, 1.0,
    )
}

fn translation(x: f64, z: f64) -> Matrix4<f64> {
    let mut t = Matrix4::identity();
    t[(0, 3)] = x;
    t[(2, 3)] = z;
    t
}

/// Flange pose by T = Π RotX(αᵢ) TransX(aᵢ) RotZ(qᵢ) TransZ(dᵢ) · TransZ(0.107).
fn dh_flange(q: &[f64]) -> Matrix4<f64> {
    let mut t = Matrix4::<f64>::identity();
    for i in 0..PANDA_DOF {
        t = t
            * rot_x(DH_ALPHA[i])
            * translation(DH_A[i], 0.0)
            * rot_z(q[i])
            * translation(0.0, DH_D[i]);
    }
    t * translation(0.0, FLANGE_D)
}

fn split(t: &Matrix4<f64>) -> (Vector3<f64>, Matrix3<f64>) {
    (
        t.fixed_view::<3, 1>(0, 3).into_owned(),
        t.fixed_view::<3, 3>(0, 0).into_owned(),
    )
}

#[test]
fn panda_forward_kinematics_matches_modified_dh() {
    let chain = Chain::panda();
    let mut ws = chain.workspace();
    let mut rng = rng(1);
    for _ in 0..1000 {
        let q = random_q(&chain, &mut rng);
        let (p, r) = pose(&chain, &mut ws, &q);
        let (p_dh, r_dh) = split(&dh_flange(&q));
        let error = max_abs((p - p_dh).iter().chain((r - r_dh).iter()).copied());
        assert!(error < 1e-12, "q = {q:?}: error {error:e}");
        assert_eq!(ws.tool_axis(), r.column(2).into_owned());
    }
}

#[test]
fn panda_tool_frame_is_applied_after_the_flange() {
    let tool = nozzle();
    let chain = Chain::panda().with_tool(tool);
    let mut ws = chain.workspace();
    let mut rng = rng(2);
    for _ in 0..100 {
        let q = random_q(&chain, &mut rng);
        let (p, r) = pose(&chain, &mut ws, &q);
        let (p_dh, r_dh) = split(&(dh_flange(&q) * tool.to_homogeneous()));
        let error = max_abs((p - p_dh).iter().chain((r - r_dh).iter()).copied());
        assert!(error < 1e-12, "q = {q:?}: error {error:e}");
    }
    assert_eq!(chain.tool(), &tool);
}

#[test]
fn panda_ready_pose_points_the_flange_down() {
    let chain = Chain::panda();
    let mut ws = chain.workspace();
    let (p, _) = pose(&chain, &mut ws, &PANDA_READY);
    let (p_dh, _) = split(&dh_flange(&PANDA_READY));
    assert!((p - p_dh).norm() < 1e-12);
    assert!((ws.tool_axis() - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-12);
    assert!(p.y.abs() < 1e-12 && p.x > 0.3 && p.z > 0.5);
}

#[test]
fn panda_metadata_and_limits() {
    let chain = Chain::panda();
    assert_eq!(chain.dof(), PANDA_DOF);
    assert_eq!(chain.base_link(), "panda_link0");
    assert_eq!(chain.tip_link(), "panda_link8");
    let expected_names: Vec<String> = (1..=7).map(|i| format!("panda_joint{i}")).collect();
    assert_eq!(chain.joint_names(), expected_names.as_slice());
    assert_eq!(chain.joint_kinds(), &[JointKind::Revolute; PANDA_DOF]);
    let limits = chain.limits();
    assert_eq!(
        limits.position_min,
        [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
    );
    assert_eq!(
        limits.position_max,
        [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
    );
    assert_eq!(
        limits.velocity_max,
        [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
    );
    assert_eq!(limits.acceleration_max, PANDA_ACCELERATION_MAX);
    assert_eq!(limits.jerk_max, PANDA_JERK_MAX);
    for (i, &q) in PANDA_READY.iter().enumerate() {
        assert!(limits.position_min[i] <= q && q <= limits.position_max[i]);
    }
}

#[test]
fn panda_loads_from_file_like_the_embedded_copy() {
    let from_file = Chain::from_urdf_file(
        crate::support::PANDA_URDF_PATH,
        "panda_link0",
        "panda_link8",
    )
    .expect("panda.urdf loads");
    let embedded = Chain::panda();
    let (mut ws_file, mut ws_embedded) = (from_file.workspace(), embedded.workspace());
    let mut rng = rng(3);
    for _ in 0..20 {
        let q = random_q(&embedded, &mut rng);
        assert_eq!(
            pose(&from_file, &mut ws_file, &q),
            pose(&embedded, &mut ws_embedded, &q)
        );
    }
    // The URDF (1.0) has no acceleration or jerk limits, but its joints are
    // the Panda's: the published tables apply, and say so.
    assert_eq!(from_file.limits(), embedded.limits());
    let known = Some(LimitSource::KnownRobot(PANDA_ROBOT_NAME));
    assert_eq!(from_file.limit_sources().uniform_acceleration(), known);
    assert_eq!(from_file.limit_sources().uniform_jerk(), known);
    assert_eq!(from_file.limit_sources(), embedded.limit_sources());
    assert!(!from_file.has_unknown_rate_limits());
}
