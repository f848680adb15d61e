//! Finding a URDF's serial chain when its base or tip link is not given
//! (`find_chain_ends`, `Chain::from_urdf_str_auto`).

use mpc_kinematics::{
    find_chain_ends, Chain, ChainCandidate, EndChoice, KinematicsError, PANDA_BASE_LINK,
    PANDA_READY, PANDA_TIP_LINK, PANDA_URDF,
};

/// A URDF of `links` and `joints` (parent, child, type), every movable joint about z.
fn urdf(links: &[&str], joints: &[(&str, &str, &str)]) -> String {
    let mut text = String::from("<robot name=\"tree\">\n");
    for link in links {
        text += &format!("  <link name=\"{link}\"/>\n");
    }
    for (parent, child, kind) in joints {
        text += &format!(
            "  <joint name=\"{parent}_to_{child}\" type=\"{kind}\">\n    \
             <origin xyz=\"0 0 0.1\"/><parent link=\"{parent}\"/><child link=\"{child}\"/>\n    \
             <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>\n  \
             </joint>\n"
        );
    }
    text + "</robot>\n"
}

fn ends(text: &str, base: Option<&str>, tip: Option<&str>) -> Result<(String, String), String> {
    let robot = urdf_rs::read_from_string(text).unwrap();
    find_chain_ends(&robot, base, tip)
        .map(|ends| (ends.base, ends.tip))
        .map_err(|e| e.to_string())
}

/// An arm of three joints with fixed frames: a marker on the base (`base_marker`), a camera on
/// link 2 (`camera`) and `flange` → `tool0` after the last joint.
fn arm_with_fixed_frames() -> String {
    urdf(
        &[
            "world",
            "base",
            "base_marker",
            "link1",
            "link2",
            "camera",
            "link3",
            "flange",
            "tool0",
        ],
        &[
            ("world", "base", "fixed"),
            ("base", "base_marker", "fixed"),
            ("base", "link1", "revolute"),
            ("link1", "link2", "continuous"),
            ("link2", "camera", "fixed"),
            ("link2", "link3", "prismatic"),
            ("link3", "flange", "fixed"),
            ("flange", "tool0", "fixed"),
        ],
    )
}

#[test]
fn a_single_chain_ends_at_the_leaf_after_its_fixed_joints() {
    let text = arm_with_fixed_frames();
    let robot = urdf_rs::read_from_string(&text).unwrap();
    let found = find_chain_ends(&robot, None, None).unwrap();
    assert_eq!(
        (found.base.as_str(), found.tip.as_str()),
        ("world", "tool0")
    );
    assert_eq!(
        (found.base_choice, found.tip_choice),
        (EndChoice::Root, EndChoice::UniqueLeaf)
    );
    let (chain, found) = Chain::from_urdf_str_auto(&text, None, None).unwrap();
    assert_eq!(found.tip, "tool0");
    assert_eq!((chain.base_link(), chain.tip_link()), ("world", "tool0"));
    assert_eq!(chain.dof(), 3);
}

#[test]
fn a_given_end_is_kept_and_the_other_found() {
    let text = arm_with_fixed_frames();
    assert_eq!(
        ends(&text, Some("link1"), None),
        Ok(("link1".into(), "tool0".into()))
    );
    // The root above a given tip; a given tip need not be a leaf.
    assert_eq!(
        ends(&text, None, Some("link3")),
        Ok(("world".into(), "link3".into()))
    );
    let robot = urdf_rs::read_from_string(&text).unwrap();
    let found = find_chain_ends(&robot, Some("base"), Some("flange")).unwrap();
    assert_eq!(
        (found.base_choice, found.tip_choice),
        (EndChoice::Given, EndChoice::Given)
    );
    let error = ends(&text, Some("nowhere"), None).unwrap_err();
    assert!(
        error.contains("base link `nowhere` does not exist"),
        "{error}"
    );
}

#[test]
fn a_tree_with_two_chains_is_ambiguous_and_lists_the_leaves() {
    // A hand with two fingers after the arm's two joints.
    let text = urdf(
        &["base", "link1", "hand", "left_finger", "right_finger"],
        &[
            ("base", "link1", "revolute"),
            ("link1", "hand", "revolute"),
            ("hand", "left_finger", "prismatic"),
            ("hand", "right_finger", "prismatic"),
        ],
    );
    let robot = urdf_rs::read_from_string(&text).unwrap();
    match find_chain_ends(&robot, None, None) {
        Err(KinematicsError::AmbiguousChain { base, candidates }) => {
            assert_eq!(base, "base");
            assert_eq!(
                candidates,
                [
                    ChainCandidate {
                        leaf: "left_finger".into(),
                        movable_joints: 3
                    },
                    ChainCandidate {
                        leaf: "right_finger".into(),
                        movable_joints: 3
                    },
                ]
            );
        }
        other => panic!("{other:?}"),
    }
    let error = ends(&text, None, None).unwrap_err();
    for part in [
        "`left_finger` (3 movable joints)",
        "`right_finger`",
        "name the tip link",
    ] {
        assert!(error.contains(part), "{part} not in {error}");
    }
    // Naming the tip resolves it.
    assert_eq!(
        ends(&text, None, Some("left_finger")),
        Ok(("base".into(), "left_finger".into()))
    );
}

#[test]
fn two_frames_after_the_last_joint_are_ambiguous() {
    let text = urdf(
        &["base", "link1", "tool0", "camera"],
        &[
            ("base", "link1", "revolute"),
            ("link1", "tool0", "fixed"),
            ("link1", "camera", "fixed"),
        ],
    );
    let error = ends(&text, None, None).unwrap_err();
    assert!(error.contains("`camera` (1 movable joint)"), "{error}");
    assert!(error.contains("`tool0` (1 movable joint)"), "{error}");
}

#[test]
fn several_roots_a_cycle_and_no_movable_joint_are_errors() {
    let text = urdf(&["a", "b", "stray"], &[("a", "b", "revolute")]);
    let error = ends(&text, None, None).unwrap_err();
    assert!(
        error.contains("2 root links") && error.contains("a, stray"),
        "{error}"
    );
    assert_eq!(ends(&text, None, Some("b")), Ok(("a".into(), "b".into())));
    let fixed = urdf(&["a", "b"], &[("a", "b", "fixed")]);
    let error = ends(&fixed, None, None).unwrap_err();
    assert!(
        error.contains("no movable joint below base link `a`"),
        "{error}"
    );
    let cycle = urdf(
        &["a", "b"],
        &[("a", "b", "revolute"), ("b", "a", "revolute")],
    );
    let error = ends(&cycle, None, None).unwrap_err();
    assert!(error.contains("cycle"), "{error}");
    let error = ends(&cycle, Some("a"), None).unwrap_err();
    assert!(error.contains("cycle"), "{error}");
}

#[test]
fn the_panda_is_found_from_its_urdf_alone() {
    let (chain, found) = Chain::from_urdf_str_auto(PANDA_URDF, None, None).unwrap();
    assert_eq!(
        (found.base.as_str(), found.tip.as_str()),
        (PANDA_BASE_LINK, PANDA_TIP_LINK)
    );
    assert_eq!(chain.dof(), 7);
    assert_eq!(chain.known_ready_pose(), Some(&PANDA_READY[..]));
    let (other, _) = Chain::from_urdf_str_auto(&arm_with_fixed_frames(), None, None).unwrap();
    assert_eq!(other.known_ready_pose(), None);
}
