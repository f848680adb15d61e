//! Issue #16: rate limits survive URDF loading whatever the URDF version,
//! known robots keep their published limits, every limit says where it came
//! from (item 3); oversized and deeply nested URDFs are errors, not aborts
//! (item 9).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use mpc_kinematics::{
    Chain, JointLimits, KinematicsError, LimitKind, LimitSource, UrdfSource, MAX_CHAIN_REACH,
    PANDA_ACCELERATION_MAX, PANDA_BASE_LINK, PANDA_JERK_MAX, PANDA_READY, PANDA_ROBOT_NAME,
    PANDA_TIP_LINK, PANDA_URDF, URDF_MAX_BYTES, URDF_MAX_DEPTH,
};

use crate::support::mixed_chain;

const PANDA: LimitSource = LimitSource::KnownRobot(PANDA_ROBOT_NAME);

fn panda_from(urdf: &str) -> Result<Chain, KinematicsError> {
    Chain::from_urdf_str(urdf, PANDA_BASE_LINK, PANDA_TIP_LINK)
}

/// The embedded Panda URDF with `<robot name="panda">` given `attributes`.
fn panda_with_robot_attributes(attributes: &str) -> String {
    let replaced = PANDA_URDF.replacen(
        "<robot name=\"panda\">",
        &format!("<robot name=\"panda\" {attributes}>"),
        1,
    );
    assert_ne!(
        replaced, PANDA_URDF,
        "the embedded URDF has <robot name=\"panda\">"
    );
    replaced
}

/// A one-joint robot a → b whose `<limit>` has the extra `limit_attributes`.
fn one_joint(robot_attributes: &str, limit_attributes: &str) -> String {
    format!(
        r#"<robot name="r" {robot_attributes}>
        <link name="a"/><link name="b"/>
        <joint name="j" type="revolute">
          <parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
          <limit lower="-1" upper="1" effort="5" velocity="2" {limit_attributes}/>
        </joint></robot>"#
    )
}

fn temporary_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("urdf-safety-{}-{name}", std::process::id()))
}

// ---- item 3: rate limits and their sources ----

#[test]
fn panda_urdf_without_version_or_with_version_1_0_keeps_the_published_rate_limits() {
    for urdf in [
        PANDA_URDF.to_owned(),
        panda_with_robot_attributes("version=\"1.0\""),
        panda_with_robot_attributes("version=\"1.1\""),
    ] {
        let chain = panda_from(&urdf).unwrap();
        assert_eq!(chain.limits().acceleration_max, PANDA_ACCELERATION_MAX);
        assert_eq!(chain.limits().jerk_max, PANDA_JERK_MAX);
        assert_eq!(chain.limit_sources().acceleration, [PANDA; 7]);
        assert_eq!(chain.limit_sources().jerk, [PANDA; 7]);
        assert!(!chain.has_unknown_rate_limits());
        assert!(chain.unknown_rate_limits().is_empty());
    }
    let summary = Chain::panda().limit_sources().to_string();
    assert_eq!(
        summary,
        "acceleration: published limits of the Franka Emika Panda; \
         jerk: published limits of the Franka Emika Panda"
    );
}

#[test]
fn acceleration_and_jerk_attributes_are_read_whatever_the_version() {
    for version in ["", "version=\"1.0\"", "version=\"1.1\"", "version=\"1.2\""] {
        let chain = Chain::from_urdf_str(
            &one_joint(version, "acceleration=\"7\" jerk=\"70\""),
            "a",
            "b",
        )
        .unwrap();
        assert_eq!(chain.limits().acceleration_max, [7.0], "{version}");
        assert_eq!(chain.limits().jerk_max, [70.0], "{version}");
        assert_eq!(chain.limit_sources().acceleration, [LimitSource::Urdf]);
        assert_eq!(chain.limit_sources().jerk, [LimitSource::Urdf]);
        // A smaller deceleration limits the symmetric acceleration limit.
        let chain = Chain::from_urdf_str(
            &one_joint(version, "acceleration=\"7\" deceleration=\"3\""),
            "a",
            "b",
        )
        .unwrap();
        assert_eq!(chain.limits().acceleration_max, [3.0], "{version}");
        assert_eq!(chain.limits().jerk_max, [f64::INFINITY]);
        assert_eq!(chain.unknown_rate_limits(), [(0, LimitKind::Jerk)]);
    }
    // The file loader reads them as well.
    let path = temporary_path("rates.urdf");
    std::fs::write(&path, one_joint("", "acceleration=\"7\" jerk=\"70\"")).unwrap();
    let chain = Chain::from_urdf_file(&path, "a", "b").unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(chain.limits().acceleration_max, [7.0]);
    assert_eq!(chain.limits().jerk_max, [70.0]);
}

#[test]
fn invalid_rate_limit_attributes_are_errors_whatever_the_version() {
    for version in ["", "version=\"1.0\""] {
        let error =
            Chain::from_urdf_str(&one_joint(version, "jerk=\"fast\""), "a", "b").unwrap_err();
        let KinematicsError::InvalidLimitAttribute {
            origin,
            joint,
            attribute,
            value,
            line,
        } = &error
        else {
            panic!("unexpected error {error:?}");
        };
        assert_eq!(
            (origin, joint.as_str(), *attribute, value.as_str(), *line),
            (&UrdfSource::Text, "j", "jerk", "fast", 5)
        );
        for attributes in [
            "acceleration=\"-1\"",
            "acceleration=\"0\"",
            "jerk=\"NaN\"",
            "deceleration=\"NaN\"",
        ] {
            let error =
                Chain::from_urdf_str(&one_joint(version, attributes), "a", "b").unwrap_err();
            assert!(
                matches!(error, KinematicsError::InvalidLimit { index: 0, .. }),
                "{attributes}: {error:?}"
            );
        }
    }
}

#[test]
fn panda_urdf_rate_limits_take_precedence_over_the_published_tables() {
    // Joint 1 states its own limits (no version attribute): they are kept,
    // the other joints get the published table.
    let urdf = PANDA_URDF.replacen(
        "effort=\"87\" velocity=\"2.175\"/>",
        "effort=\"87\" velocity=\"2.175\" acceleration=\"5\" jerk=\"500\"/>",
        1,
    );
    let chain = panda_from(&urdf).unwrap();
    let mut acceleration = PANDA_ACCELERATION_MAX;
    acceleration[0] = 5.0;
    let mut jerk = PANDA_JERK_MAX;
    jerk[0] = 500.0;
    assert_eq!(chain.limits().acceleration_max, acceleration);
    assert_eq!(chain.limits().jerk_max, jerk);
    let sources = chain.limit_sources();
    assert_eq!(sources.acceleration[0], LimitSource::Urdf);
    assert_eq!(sources.acceleration[1..], [PANDA; 6]);
    assert_eq!(sources.uniform_acceleration(), None);
    assert!(sources
        .to_string()
        .starts_with("acceleration: joint 1 URDF, joint 2 published limits of the Franka"));
}

#[test]
fn a_chain_with_other_joint_names_is_not_taken_for_a_panda() {
    // The Panda's geometry under other joint names is not a Panda.
    let renamed = PANDA_URDF.replace("name=\"panda_joint", "name=\"arm_joint");
    let chain = panda_from(&renamed).unwrap();
    assert!(chain.has_unknown_rate_limits());
    assert_eq!(
        chain.limit_sources().uniform_acceleration(),
        Some(LimitSource::Unknown)
    );
    assert_eq!(chain.unknown_rate_limits().len(), 14);
    // Nor is a sub-chain of the Panda.
    let part = Chain::from_urdf_str(PANDA_URDF, PANDA_BASE_LINK, "panda_link4").unwrap();
    assert!(part
        .limits()
        .acceleration_max
        .iter()
        .all(|a| a.is_infinite()));
}

#[test]
fn unknown_rate_limits_get_stated_defaults_and_known_ones_stay() {
    let chain = Chain::from_urdf_str(&one_joint("", "acceleration=\"7\""), "a", "b").unwrap();
    assert_eq!(chain.unknown_rate_limits(), [(0, LimitKind::Jerk)]);
    let chain = chain.with_default_rate_limits(1.0, 10.0).unwrap();
    assert_eq!(chain.limits().acceleration_max, [7.0]);
    assert_eq!(chain.limits().jerk_max, [10.0]);
    assert_eq!(chain.limit_sources().acceleration, [LimitSource::Urdf]);
    assert_eq!(chain.limit_sources().jerk, [LimitSource::Default]);
    assert!(!chain.has_unknown_rate_limits());

    let mixed = mixed_chain("world", "flange")
        .with_default_rate_limits(2.0, 20.0)
        .unwrap();
    assert_eq!(mixed.limits().acceleration_max, [2.0; 6]);
    assert_eq!(
        mixed.limit_sources().to_string(),
        "acceleration: stated default; jerk: stated default"
    );

    for (acceleration, jerk, kind) in [
        (f64::INFINITY, 1.0, LimitKind::Acceleration),
        (0.0, 1.0, LimitKind::Acceleration),
        (1.0, f64::NAN, LimitKind::Jerk),
        (1.0, -1.0, LimitKind::Jerk),
    ] {
        let error = mixed_chain("world", "flange")
            .with_default_rate_limits(acceleration, jerk)
            .unwrap_err();
        assert!(
            matches!(error, KinematicsError::InvalidDefaultLimit { kind: k, .. } if k == kind),
            "{error:?}"
        );
    }
}

#[test]
fn explicit_limits_are_recorded_as_explicit_and_unchanged_ones_keep_their_source() {
    let panda = Chain::panda();
    let mut acceleration = PANDA_ACCELERATION_MAX;
    acceleration[2] = 1.0;
    let chain = panda
        .clone()
        .with_acceleration_and_jerk_limits(&acceleration, &PANDA_JERK_MAX)
        .unwrap();
    let sources = chain.limit_sources();
    assert_eq!(sources.acceleration[2], LimitSource::Explicit);
    assert_eq!(sources.acceleration[3], PANDA);
    assert_eq!(sources.jerk, [PANDA; 7]);

    // Narrower position limits leave the rate limits' sources alone; an
    // infinite rate limit is unknown.
    let mut limits: JointLimits = panda.limits().clone();
    limits.position_max[0] = 1.0;
    limits.jerk_max[6] = f64::INFINITY;
    let chain = panda.with_limits(limits).unwrap();
    assert_eq!(chain.limit_sources().acceleration, [PANDA; 7]);
    assert_eq!(chain.limit_sources().jerk[6], LimitSource::Unknown);
    assert_eq!(chain.unknown_rate_limits(), [(6, LimitKind::Jerk)]);
}

#[test]
fn chains_that_reach_beyond_any_robot_are_refused() {
    let far = PANDA_URDF.replacen("xyz=\"0 0 0.333\"", "xyz=\"0 0 1e308\"", 1);
    let error = panda_from(&far).unwrap_err();
    assert!(
        matches!(error, KinematicsError::ChainReachTooLarge { limit, .. } if limit == MAX_CHAIN_REACH),
        "{error:?}"
    );
    let mixed = mixed_chain("world", "flange");
    let mut limits = mixed.limits().clone();
    limits.position_max[1] = 1e300;
    assert!(matches!(
        mixed.with_limits(limits),
        Err(KinematicsError::ChainReachTooLarge { .. })
    ));
}

// ---- item 9: size and nesting bounds before the parser ----

/// A URDF with `depth` nested `<link>` elements inside the root, all on line 2.
fn nested(depth: usize) -> String {
    let mut text = String::with_capacity(13 * depth + 64);
    text.push_str("<robot name=\"deep\">\n");
    for _ in 0..depth {
        text.push_str("<link name=\"x\">");
    }
    for _ in 0..depth {
        text.push_str("</link>");
    }
    text.push_str("</robot>\n");
    text
}

fn assert_too_deep(error: &KinematicsError, origin: &UrdfSource) {
    let KinematicsError::UrdfTooDeep {
        origin: found,
        element,
        line,
        limit,
    } = error
    else {
        panic!("unexpected error {error:?}");
    };
    assert_eq!(
        (found, element.as_str(), *line, *limit),
        (origin, "link", 2, URDF_MAX_DEPTH)
    );
    let message = error.to_string();
    assert!(
        message.contains("line 2") && message.contains("64"),
        "{message}"
    );
}

#[test]
fn deeply_nested_urdfs_are_errors_and_quick() {
    // 20,000 levels (260 kB) overflowed the parser's stack; 100,000 levels
    // (1.2 MB) took it quadratic time.
    for depth in [URDF_MAX_DEPTH, 20_000, 100_000] {
        let text = nested(depth);
        let started = Instant::now();
        let error = Chain::from_urdf_str(&text, "a", "b").unwrap_err();
        assert_too_deep(&error, &UrdfSource::Text);
        let path = temporary_path(&format!("deep-{depth}.urdf"));
        std::fs::write(&path, &text).unwrap();
        let error = Chain::from_urdf_file(&path, "a", "b").unwrap_err();
        std::fs::remove_file(&path).unwrap();
        assert_too_deep(&error, &UrdfSource::File(path.clone()));
        assert!(error.to_string().contains(&path.display().to_string()));
        assert!(
            started.elapsed() < Duration::from_secs(2),
            "{:?}",
            started.elapsed()
        );
    }
}

#[test]
fn nesting_up_to_the_limit_parses_without_overflow() {
    // URDF_MAX_DEPTH elements in all: the root, a <gazebo> extension and
    // its nested content, inside the Panda URDF.
    let inner = URDF_MAX_DEPTH - 2;
    let extension = format!(
        "<gazebo>{}{}</gazebo>\n</robot>",
        "<plugin name=\"p\">".repeat(inner),
        "</plugin>".repeat(inner)
    );
    let urdf = PANDA_URDF.replacen("</robot>", &extension, 1);
    let chain = std::thread::Builder::new()
        .stack_size(256 * 1024)
        .spawn(move || panda_from(&urdf).map(|chain| chain.limits().clone()))
        .unwrap()
        .join()
        .expect("no stack overflow")
        .unwrap();
    assert_eq!(&chain, Chain::panda().limits());
}

#[test]
fn comments_cdata_processing_instructions_and_quoted_angle_brackets_are_fine() {
    let urdf = PANDA_URDF.replacen(
        "<robot name=\"panda\">",
        "<?xml-stylesheet href=\"a>b\"?>\n<!DOCTYPE robot>\n\
             <robot name=\"panda\" note='1 > 0 and <x/>'>\n\
             <!-- </robot> <joint name=\"fake\"> -->\n\
             <documentation><![CDATA[ </robot> <a><b><c> ]]></documentation>",
        1,
    );
    let chain = panda_from(&urdf).unwrap();
    assert_eq!(chain.limits(), Chain::panda().limits());
    let mut ws = chain.workspace();
    chain.update(&PANDA_READY, &mut ws).unwrap();
}

#[test]
fn oversized_urdfs_are_refused_before_parsing() {
    let mut text = PANDA_URDF.to_owned();
    text.push_str(&" ".repeat(URDF_MAX_BYTES + 1 - text.len()));
    let error = panda_from(&text).unwrap_err();
    assert!(
        matches!(
            error,
            KinematicsError::UrdfTooLarge { ref origin, bytes, limit }
                if *origin == UrdfSource::Text && bytes == URDF_MAX_BYTES as u64 + 1 && limit == URDF_MAX_BYTES as u64
        ),
        "{error:?}"
    );
    // A file is refused from its size alone: a sparse 1 GB file is never read.
    let path = temporary_path("huge.urdf");
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(1 << 30).unwrap();
    drop(file);
    let started = Instant::now();
    let error = Chain::from_urdf_file(&path, PANDA_BASE_LINK, PANDA_TIP_LINK).unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert!(started.elapsed() < Duration::from_millis(500));
    assert!(
        matches!(error, KinematicsError::UrdfTooLarge { bytes, .. } if bytes == 1 << 30),
        "{error:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("huge.urdf") && message.contains(&URDF_MAX_BYTES.to_string()),
        "{message}"
    );
    // Exactly at the limit is accepted.
    text.pop();
    assert_eq!(text.len(), URDF_MAX_BYTES);
    assert!(panda_from(&text).is_ok());
}

#[test]
fn structure_errors_name_the_line() {
    let urdf = PANDA_URDF.replacen("</joint>", "</link>", 1);
    let error = panda_from(&urdf).unwrap_err();
    assert!(
        matches!(error, KinematicsError::UrdfSyntax { line: 25, .. }),
        "{error:?}"
    );
    assert!(error.to_string().contains("line 25"));
}

#[test]
fn duplicate_names_missing_links_and_cycles_are_refused_with_the_panda_links_given() {
    // Issue #30 item 11: a duplicate <link> name was accepted, and a cycle (a fixed joint
    // panda_link8 → panda_link0) went unreported when the Panda's links were found.
    let cycle = PANDA_URDF.replace(
        "</robot>",
        r#"<joint name="loop" type="fixed"><parent link="panda_link8"/><child link="panda_link0"/></joint></robot>"#,
    );
    let duplicate_link = PANDA_URDF.replace(
        r#"<link name="panda_link8"/>"#,
        r#"<link name="panda_link8"/><link name="panda_link8"/>"#,
    );
    let duplicate_joint = PANDA_URDF.replace(
        "</robot>",
        r#"<link name="extra"/><joint name="panda_joint8" type="fixed"><parent link="panda_link8"/><child link="extra"/></joint></robot>"#,
    );
    let missing_link = PANDA_URDF.replace(
        "</robot>",
        r#"<joint name="dangling" type="fixed"><parent link="panda_link8"/><child link="nowhere"/></joint></robot>"#,
    );
    for (urdf, expected) in [
        (&cycle, "form a cycle"),
        (&duplicate_link, "two <link> elements named `panda_link8`"),
        (
            &duplicate_joint,
            "two <joint> elements named `panda_joint8`",
        ),
        (&missing_link, "`nowhere`"),
    ] {
        for result in [
            panda_from(urdf).map(|_| ()),
            Chain::from_urdf_str_auto(urdf, None, None).map(|_| ()),
        ] {
            let error = result.unwrap_err().to_string();
            assert!(error.contains(expected), "{expected}: {error}");
        }
    }
}
