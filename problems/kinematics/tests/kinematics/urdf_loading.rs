//! What a chain takes from a URDF: joint order and kinds, limits (including
//! URDF 1.2 acceleration and jerk), the base frame and fixed joints.

use mpc_kinematics::{Chain, JointKind};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};

use crate::support::{max_abs, mixed_chain, nozzle, pose, random_q, rng};

#[test]
fn mixed_chain_joints_kinds_and_limits_come_from_the_urdf() {
    let chain = mixed_chain("world", "flange");
    assert_eq!(
        chain.joint_names(),
        ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"]
    );
    use JointKind::{Continuous, Prismatic, Revolute};
    assert_eq!(
        chain.joint_kinds(),
        [Revolute, Prismatic, Revolute, Continuous, Prismatic, Revolute]
    );
    let limits = chain.limits();
    assert_eq!(
        limits.position_min,
        [-2.5, -0.2, -1.5, f64::NEG_INFINITY, 0.0, -2.0]
    );
    assert_eq!(
        limits.position_max,
        [2.5, 0.3, 1.5, f64::INFINITY, 0.15, 2.0]
    );
    assert_eq!(limits.velocity_max, [2.0, 0.5, 1.5, 3.0, 0.25, 2.5]);
    assert!(limits.acceleration_max.iter().all(|a| *a == f64::INFINITY));
    let chain = chain
        .with_acceleration_and_jerk_limits(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], &[10.0; 6])
        .unwrap();
    assert_eq!(
        chain.limits().acceleration_max,
        [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    );
    assert_eq!(chain.limits().jerk_max, [10.0; 6]);
    assert_eq!(chain.limits().velocity_max, [2.0, 0.5, 1.5, 3.0, 0.25, 2.5]);
}

#[test]
fn urdf_1_2_acceleration_and_jerk_limits_are_read() {
    let urdf = r#"<robot name="r" version="1.2">
        <link name="a"/><link name="b"/>
        <joint name="j" type="revolute">
          <parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
          <limit lower="-1" upper="1" effort="5" velocity="2" acceleration="7" jerk="70"/>
        </joint></robot>"#;
    let chain = Chain::from_urdf_str(urdf, "a", "b").unwrap();
    assert_eq!(chain.limits().acceleration_max, [7.0]);
    assert_eq!(chain.limits().jerk_max, [70.0]);
}

#[test]
fn base_below_a_fixed_joint_gives_results_in_that_link_frame() {
    let tool = nozzle();
    let from_world = mixed_chain("world", "flange").with_tool(tool);
    let from_base = mixed_chain("base", "flange").with_tool(tool);
    let world_to_base = Isometry3::from_parts(
        Translation3::new(0.1, -0.2, 0.3),
        UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
    );
    let rotation = world_to_base.rotation.to_rotation_matrix().into_inner();
    let (mut ws_world, mut ws_base) = (from_world.workspace(), from_base.workspace());
    let mut rng = rng(30);
    for _ in 0..50 {
        let q = random_q(&from_world, &mut rng);
        let (p_world, r_world) = pose(&from_world, &mut ws_world, &q);
        let (p_base, r_base) = pose(&from_base, &mut ws_base, &q);
        let p_expected = world_to_base * Point3::from(p_base);
        let mut errors: Vec<f64> = (p_world - p_expected.coords).iter().copied().collect();
        errors.extend((r_world - rotation * r_base).iter());
        let jacobian_base = ws_base.jacobian();
        let linear = rotation * jacobian_base.fixed_rows::<3>(0);
        let angular = rotation * jacobian_base.fixed_rows::<3>(3);
        errors.extend((ws_world.jacobian().fixed_rows::<3>(0) - linear).iter());
        errors.extend((ws_world.jacobian().fixed_rows::<3>(3) - angular).iter());
        let error = max_abs(errors);
        assert!(error < 1e-12, "q = {q:?}: error {error:e}");
    }
}

#[test]
fn joint_axes_are_normalised_in_the_base_frame() {
    let chain = mixed_chain("world", "flange");
    let mut ws = chain.workspace();
    chain.update(&[0.0; 6], &mut ws).unwrap();
    for axis in ws.joint_axes() {
        assert!((axis.norm() - 1.0).abs() < 1e-15);
    }
    // joint2 is along (1, 1, 0)/√2 of its parent frame: its Jacobian column is
    // that unit vector, whatever q.
    assert!((ws.linear_jacobian_columns()[1].norm() - 1.0).abs() < 1e-15);
}
