//! One test per error class: the variant, and that the message names the
//! offending element.

use std::path::PathBuf;

use mpc_kinematics::{
    Chain, JointLimits, KinematicsError, LimitKind, LinkRole, UrdfSource, PANDA_READY,
};

use crate::support::mixed_chain;

/// A URDF with the given links and joint elements.
fn urdf(links: &[&str], joints: &str) -> String {
    let links: String = links
        .iter()
        .map(|name| format!("<link name=\"{name}\"/>"))
        .collect();
    format!("<robot name=\"test\">{links}{joints}</robot>")
}

/// A joint element; `body` holds its axis, limit and other children.
fn joint(name: &str, joint_type: &str, parent: &str, child: &str, body: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"{joint_type}\"><parent link=\"{parent}\"/>\
         <child link=\"{child}\"/>{body}</joint>"
    )
}

const LIMIT: &str =
    "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";

/// a → b → c, with the given first joint and a valid revolute second joint.
fn chain_with_first_joint(first: &str) -> Result<Chain, KinematicsError> {
    let joints = format!("{first}{}", joint("j2", "revolute", "b", "c", LIMIT));
    Chain::from_urdf_str(&urdf(&["a", "b", "c"], &joints), "a", "c")
}

fn temporary_file(name: &str, contents: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("mpc-kinematics-{}-{name}", std::process::id()));
    std::fs::write(&path, contents).expect("temporary directory is writable");
    path
}

#[test]
fn malformed_urdf_string_carries_the_parser_message() {
    let error = Chain::from_urdf_str("<robot name=\"x\"><link name=", "a", "b").unwrap_err();
    let KinematicsError::MalformedUrdf { origin, source } = &error else {
        panic!("unexpected error {error:?}");
    };
    assert_eq!(origin, &UrdfSource::Text);
    let message = error.to_string();
    assert!(message.contains("URDF string"), "{message}");
    assert!(message.contains(&source.to_string()), "{message}");
}

#[test]
fn malformed_urdf_file_names_the_file() {
    let path = temporary_file(
        "malformed.urdf",
        "<robot><joint name=\"j\" type=\"revolute\">",
    );
    let error = Chain::from_urdf_file(&path, "a", "b").unwrap_err();
    std::fs::remove_file(&path).expect("temporary file can be removed");
    let KinematicsError::MalformedUrdf { origin, source } = &error else {
        panic!("unexpected error {error:?}");
    };
    assert_eq!(origin, &UrdfSource::File(path.clone()));
    let message = error.to_string();
    assert!(message.contains(&path.display().to_string()), "{message}");
    assert!(message.contains(&source.to_string()), "{message}");
}

#[test]
fn unreadable_urdf_file_names_the_file() {
    let path = std::env::temp_dir().join("mpc-kinematics-this-file-does-not-exist.urdf");
    let error = Chain::from_urdf_file(&path, "a", "b").unwrap_err();
    assert!(matches!(&error, KinematicsError::UrdfRead { path: p, .. } if *p == path));
    assert!(error.to_string().contains(&path.display().to_string()));
}

#[test]
fn missing_base_or_tip_link_is_named() {
    let error =
        Chain::from_urdf_str(mpc_kinematics::PANDA_URDF, "world", "panda_link8").unwrap_err();
    assert!(matches!(
        &error,
        KinematicsError::LinkNotFound { link, role: LinkRole::Base } if link == "world"
    ));
    assert!(error.to_string().contains("base link `world`"), "{error}");

    let error =
        Chain::from_urdf_str(mpc_kinematics::PANDA_URDF, "panda_link0", "panda_hand").unwrap_err();
    assert!(matches!(
        &error,
        KinematicsError::LinkNotFound { link, role: LinkRole::Tip } if link == "panda_hand"
    ));
    assert!(
        error.to_string().contains("tip link `panda_hand`"),
        "{error}"
    );
}

#[test]
fn tip_that_is_not_a_descendant_of_the_base_has_no_path() {
    for (base, tip) in [
        ("link5", "link2"),
        ("sensor", "flange"),
        ("flange", "world"),
    ] {
        let error = Chain::from_urdf_str(crate::support::MIXED_URDF, base, tip).unwrap_err();
        assert!(
            matches!(&error, KinematicsError::NoPath { base: b, tip: t } if b == base && t == tip),
            "{error:?}"
        );
        let message = error.to_string();
        assert!(message.contains(base) && message.contains(tip), "{message}");
    }
}

#[test]
fn link_with_two_parents_or_a_cycle_is_not_a_tree() {
    let joints = format!(
        "{}{}",
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "c", "b", LIMIT)
    );
    let error = Chain::from_urdf_str(&urdf(&["a", "b", "c"], &joints), "a", "b").unwrap_err();
    assert!(
        matches!(&error, KinematicsError::NotATree { link, .. } if link == "b"),
        "{error:?}"
    );
    assert!(error.to_string().contains("`b`"));

    let joints = format!(
        "{}{}",
        joint("j1", "revolute", "c", "b", LIMIT),
        joint("j2", "revolute", "b", "c", LIMIT)
    );
    let error = Chain::from_urdf_str(&urdf(&["a", "b", "c"], &joints), "a", "c").unwrap_err();
    assert!(
        matches!(&error, KinematicsError::NotATree { .. }),
        "{error:?}"
    );
    assert!(error.to_string().contains("cycle"), "{error}");
}

#[test]
fn path_without_movable_joints_is_rejected() {
    for (base, tip) in [
        ("panda_link7", "panda_link8"),
        ("panda_link3", "panda_link3"),
    ] {
        let error = Chain::from_urdf_str(mpc_kinematics::PANDA_URDF, base, tip).unwrap_err();
        assert!(
            matches!(&error, KinematicsError::NoMovableJoint { base: b, tip: t } if b == base && t == tip),
            "{error:?}"
        );
        assert!(error.to_string().contains(base));
    }
}

#[test]
fn floating_and_planar_joints_on_the_path_are_unsupported() {
    for joint_type in ["floating", "planar"] {
        let error = chain_with_first_joint(&joint("free", joint_type, "a", "b", "")).unwrap_err();
        assert!(
            matches!(
                &error,
                KinematicsError::UnsupportedJointType { joint, joint_type: t }
                    if joint == "free" && *t == joint_type
            ),
            "{error:?}"
        );
        assert!(error.to_string().contains("`free`"), "{error}");
    }
    // Off the path they do not matter.
    let joints = format!(
        "{}{}{}",
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "b", "c", LIMIT),
        joint("free", "floating", "a", "d", "")
    );
    assert!(Chain::from_urdf_str(&urdf(&["a", "b", "c", "d"], &joints), "a", "c").is_ok());
}

#[test]
fn mimic_joint_on_the_path_is_rejected() {
    let body = format!("{LIMIT}<mimic joint=\"j2\" multiplier=\"2\"/>");
    let error =
        chain_with_first_joint(&joint("follower", "revolute", "a", "b", &body)).unwrap_err();
    assert!(
        matches!(&error, KinematicsError::MimicJoint { joint, leader } if joint == "follower" && leader == "j2"),
        "{error:?}"
    );
    assert!(error.to_string().contains("`follower`"));
}

#[test]
fn zero_joint_axis_is_rejected() {
    let body = "<axis xyz=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";
    let error = chain_with_first_joint(&joint("flat", "prismatic", "a", "b", body)).unwrap_err();
    assert!(
        matches!(&error, KinematicsError::ZeroJointAxis { joint, axis } if joint == "flat" && *axis == [0.0; 3]),
        "{error:?}"
    );
    assert!(error.to_string().contains("`flat`"));
}

#[test]
fn non_finite_joint_origin_is_rejected() {
    let body = format!("<origin xyz=\"0 inf 0\" rpy=\"0 0 0\"/>{LIMIT}");
    let error = chain_with_first_joint(&joint("far", "revolute", "a", "b", &body)).unwrap_err();
    assert!(
        matches!(&error, KinematicsError::NonFiniteOrigin { joint, .. } if joint == "far"),
        "{error:?}"
    );
    assert!(error.to_string().contains("`far`"));
}

#[test]
fn invalid_urdf_limits_name_joint_and_index() {
    let cases = [
        (
            "<axis xyz=\"0 0 1\"/><limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>",
            LimitKind::Position,
            "greater than",
        ),
        (
            "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"inf\" effort=\"1\" velocity=\"1\"/>",
            LimitKind::Position,
            "finite",
        ),
        (
            "<axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"0\"/>",
            LimitKind::Velocity,
            "> 0",
        ),
        ("<axis xyz=\"0 0 1\"/>", LimitKind::Velocity, "missing"),
    ];
    for (body, expected_kind, expected_text) in cases {
        let joints = format!(
            "{}{}",
            joint("j1", "revolute", "a", "b", LIMIT),
            joint("bad", "revolute", "b", "c", body)
        );
        let error = Chain::from_urdf_str(&urdf(&["a", "b", "c"], &joints), "a", "c").unwrap_err();
        assert!(
            matches!(
                &error,
                KinematicsError::InvalidLimit { index: 1, joint, kind, .. }
                    if joint == "bad" && *kind == expected_kind
            ),
            "{body}: {error:?}"
        );
        let message = error.to_string();
        assert!(
            message.contains("joint 1 (`bad`)") && message.contains(expected_text),
            "{message}"
        );
    }
}

#[test]
fn invalid_caller_limits_name_joint_and_index() {
    let mut limits = Chain::panda().limits().clone();
    limits.acceleration_max[3] = -1.0;
    let error = Chain::panda().with_limits(limits).unwrap_err();
    assert!(
        matches!(
            &error,
            KinematicsError::InvalidLimit { index: 3, joint, kind: LimitKind::Acceleration, .. }
                if joint == "panda_joint4"
        ),
        "{error:?}"
    );
    assert!(error.to_string().contains("panda_joint4"));

    let mut limits = Chain::panda().limits().clone();
    limits.jerk_max[6] = f64::NAN;
    let error = Chain::panda().with_limits(limits).unwrap_err();
    assert!(matches!(
        &error,
        KinematicsError::InvalidLimit {
            index: 6,
            kind: LimitKind::Jerk,
            ..
        }
    ));

    let mut limits = Chain::panda().limits().clone();
    limits.velocity_max[0] = f64::INFINITY;
    let error = Chain::panda().with_limits(limits).unwrap_err();
    assert!(matches!(
        &error,
        KinematicsError::InvalidLimit {
            index: 0,
            kind: LimitKind::Velocity,
            ..
        }
    ));

    // A continuous joint may have unbounded positions; a revolute one may not.
    let chain = mixed_chain("world", "flange");
    let mut limits = chain.limits().clone();
    assert_eq!(limits.position_min[3], f64::NEG_INFINITY);
    limits.position_max[0] = f64::INFINITY;
    let error = chain.with_limits(limits).unwrap_err();
    assert!(matches!(
        &error,
        KinematicsError::InvalidLimit {
            index: 0,
            kind: LimitKind::Position,
            ..
        }
    ));
}

#[test]
fn wrong_length_limit_tables_are_named() {
    let error = Chain::panda()
        .with_acceleration_and_jerk_limits(&[1.0; 6], &[1.0; 7])
        .unwrap_err();
    assert!(
        matches!(
            &error,
            KinematicsError::LimitsLength {
                table: "acceleration_max",
                expected: 7,
                actual: 6
            }
        ),
        "{error:?}"
    );
    assert!(error.to_string().contains("acceleration_max"));

    let limits = JointLimits {
        position_min: vec![-1.0; 7],
        position_max: vec![1.0; 8],
        ..Chain::panda().limits().clone()
    };
    let error = Chain::panda().with_limits(limits).unwrap_err();
    assert!(matches!(
        &error,
        KinematicsError::LimitsLength {
            table: "position_max",
            expected: 7,
            actual: 8
        }
    ));
}

#[test]
fn wrong_length_evaluation_arguments_are_named_and_leave_the_workspace_untouched() {
    let chain = Chain::panda();
    let mut ws = chain.workspace();
    chain.update(&PANDA_READY, &mut ws).unwrap();
    let position = *ws.position();

    let error = chain.update(&[0.0; 6], &mut ws).unwrap_err();
    assert!(matches!(
        &error,
        KinematicsError::WrongLength {
            argument: "q",
            expected: 7,
            actual: 6
        }
    ));
    assert!(error.to_string().contains("`q`"));
    assert_eq!(ws.position(), &position);

    let error = chain
        .jacobian_rate_derivative(&[0.0; 8], &mut ws)
        .unwrap_err();
    assert!(matches!(
        &error,
        KinematicsError::WrongLength {
            argument: "qdot",
            expected: 7,
            actual: 8
        }
    ));
    assert!(error.to_string().contains("`qdot`"));

    let other = mixed_chain("world", "flange");
    let mut other_ws = other.workspace();
    let error = chain.update(&PANDA_READY, &mut other_ws).unwrap_err();
    assert!(matches!(
        &error,
        KinematicsError::WrongLength {
            argument: "workspace",
            expected: 7,
            actual: 6
        }
    ));
}
