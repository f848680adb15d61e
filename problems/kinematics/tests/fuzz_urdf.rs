//! Fuzzing URDF loading (issue #16): adversarial texts, most of them
//! mutations of the embedded Panda URDF (truncations, deleted, duplicated
//! and nested tags, huge, NaN and negative numbers in limits and origins,
//! stray markup and random bytes), go into [`Chain::from_urdf_str`]. It must
//! never panic, overflow its stack or hang, and every chain it returns must
//! have valid limits with consistent sources and finite kinematics at valid
//! joint positions.
//!
//! The number of cases per test is `PPFC_FUZZ_CASES` (default 200, a few
//! seconds); the seed is fixed, so a failure reproduces. The campaign:
//! `PPFC_FUZZ_CASES=1000000 cargo test --release --workspace fuzz_`.

use mpc_kinematics::{
    Chain, JointKind, LimitSource, PANDA_ACCELERATION_MAX, PANDA_BASE_LINK, PANDA_JERK_MAX,
    PANDA_TIP_LINK, PANDA_URDF,
};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// The project's fuzz configuration: `PPFC_FUZZ_CASES` cases (default 200),
/// a fixed seed, no persisted failures.
fn fuzz_config() -> ProptestConfig {
    let cases = std::env::var("PPFC_FUZZ_CASES")
        .ok()
        .and_then(|value| value.parse().ok())
        .unwrap_or(200);
    ProptestConfig {
        cases,
        rng_seed: RngSeed::Fixed(0x5AFE_0016),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// One edit of the URDF bytes. Positions are taken modulo the current
/// length, so every edit applies to every text.
#[derive(Debug, Clone)]
enum Mutation {
    /// Keep only the first `at` bytes.
    Truncate { at: usize },
    /// Remove `len` bytes at `at`.
    Delete { at: usize, len: usize },
    /// Copy `len` bytes from `from` to `to`.
    Duplicate { from: usize, len: usize, to: usize },
    /// Insert `text` at `at`.
    Insert { at: usize, text: String },
    /// Insert `depth` opening `<tag>`s, and the closing ones if `balanced`.
    Nest {
        at: usize,
        tag: &'static str,
        depth: usize,
        balanced: bool,
    },
    /// Replace the `which`-th number of the text by `value`.
    Number { which: usize, value: String },
    /// Add `attributes` to the `which`-th `<limit` element.
    LimitAttributes { which: usize, attributes: String },
    /// Give `<robot>` a `version` attribute.
    Version { value: String },
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "NaN", "nan", "inf", "-inf", "infinity", "1e308", "-1e308", "1e400", "-1e400", "-0",
            "0", "-5", "1e-320", "", " ", "0x10", "1,5", "1 2", "+3", ".5", "5.", "e3",
        ])
        .prop_map(str::to_owned),
        any::<f64>().prop_map(|value| value.to_string()),
        (-10.0f64..10.0).prop_map(|value| value.to_string()),
    ]
}

fn markup() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "<",
            ">",
            "/>",
            "</",
            "</joint>",
            "<joint>",
            "</robot>",
            "<robot>",
            "<link name=\"x\"/>",
            "<!--",
            "-->",
            "--",
            "<![CDATA[",
            "]]>",
            "<?",
            "?>",
            "<!DOCTYPE r>",
            "\"",
            "'",
            "&",
            "&#0;",
            "&#x110000;",
            "&amp;",
            "&nbsp;",
            "=",
            "\u{0}",
            "\u{FFFD}",
            "é",
            "<limit velocity=\"1\"/>",
            "<limit lower=\"1\" upper=\"-1\" velocity=\"1\"/>",
            "<mimic joint=\"panda_joint1\"/>",
            "<axis xyz=\"0 0 0\"/>",
            "<origin xyz=\"NaN 0 0\"/>",
            "<origin quat_xyzw=\"0 0 0 1\"/>",
            " type=\"floating\"",
            "<joint name=\"panda_joint1\" type=\"revolute\"><parent link=\"panda_link0\"/>\
             <child link=\"panda_link1\"/><limit velocity=\"1\"/></joint>",
            "<joint name=\"loop\" type=\"fixed\"><parent link=\"panda_link8\"/>\
             <child link=\"panda_link0\"/></joint>",
        ])
        .prop_map(str::to_owned),
        "[<>/a-z =\"'0-9.&;!?-]{0,24}",
        prop::collection::vec(any::<u8>(), 0..16)
            .prop_map(|bytes| String::from_utf8_lossy(&bytes).into_owned()),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let at = any::<usize>();
    prop_oneof![
        at.prop_map(|at| Mutation::Truncate { at }),
        (at, 0usize..200).prop_map(|(at, len)| Mutation::Delete { at, len }),
        (at, 0usize..400, at).prop_map(|(from, len, to)| Mutation::Duplicate { from, len, to }),
        (at, markup()).prop_map(|(at, text)| Mutation::Insert { at, text }),
        (
            at,
            prop::sample::select(vec!["a", "link", "joint", "limit", "robot", "origin"]),
            prop_oneof![0usize..8, 50usize..80, 1000usize..3000],
            any::<bool>(),
        )
            .prop_map(|(at, tag, depth, balanced)| Mutation::Nest {
                at,
                tag,
                depth,
                balanced,
            }),
        (any::<usize>(), number()).prop_map(|(which, value)| Mutation::Number { which, value }),
        (
            any::<usize>(),
            prop::collection::vec(
                (
                    prop::sample::select(vec!["acceleration", "deceleration", "jerk"]),
                    number()
                ),
                1..4
            )
        )
            .prop_map(|(which, attributes)| Mutation::LimitAttributes {
                which,
                attributes: attributes
                    .iter()
                    .map(|(name, value)| format!(" {name}=\"{value}\""))
                    .collect(),
            }),
        prop::sample::select(vec!["1.0", "1.1", "1.2", "1.3", "2", "x", ""]).prop_map(|value| {
            Mutation::Version {
                value: value.to_owned(),
            }
        }),
    ]
}

/// Positions just after each `needle` in `text`.
fn positions_after(text: &[u8], needle: &[u8]) -> Vec<usize> {
    text.windows(needle.len())
        .enumerate()
        .filter(|(_, window)| *window == needle)
        .map(|(start, _)| start + needle.len())
        .collect()
}

/// Byte ranges of the numbers (runs of `[-+.0-9eE]` holding a digit).
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let is_number_byte =
        |b: u8| b.is_ascii_digit() || matches!(b, b'-' | b'+' | b'.' | b'e' | b'E');
    let mut ranges = Vec::new();
    let mut start = None;
    for (index, &byte) in text.iter().chain([&b' ']).enumerate() {
        match (start, is_number_byte(byte)) {
            (None, true) => start = Some(index),
            (Some(begin), false) => {
                if text[begin..index].iter().any(u8::is_ascii_digit) {
                    ranges.push((begin, index));
                }
                start = None;
            }
            _ => {}
        }
    }
    ranges
}

fn apply(text: &mut Vec<u8>, mutation: &Mutation) {
    let position = |at: usize, text: &Vec<u8>| at % (text.len() + 1);
    match mutation {
        Mutation::Truncate { at } => text.truncate(position(*at, text)),
        Mutation::Delete { at, len } => {
            let start = position(*at, text);
            let end = (start + len).min(text.len());
            text.drain(start..end);
        }
        Mutation::Duplicate { from, len, to } => {
            let start = position(*from, text);
            let end = (start + len).min(text.len());
            let copy = text[start..end].to_vec();
            let to = position(*to, text);
            text.splice(to..to, copy);
        }
        Mutation::Insert { at, text: inserted } => {
            let at = position(*at, text);
            text.splice(at..at, inserted.bytes());
        }
        Mutation::Nest {
            at,
            tag,
            depth,
            balanced,
        } => {
            let at = position(*at, text);
            let mut nested = format!("<{tag}>").repeat(*depth);
            if *balanced {
                nested.push_str(&format!("</{tag}>").repeat(*depth));
            }
            text.splice(at..at, nested.bytes());
        }
        Mutation::Number { which, value } => {
            let ranges = numbers(text);
            if !ranges.is_empty() {
                let (start, end) = ranges[which % ranges.len()];
                text.splice(start..end, value.bytes());
            }
        }
        Mutation::LimitAttributes { which, attributes } => {
            let starts = positions_after(text, b"<limit");
            if !starts.is_empty() {
                let at = starts[which % starts.len()];
                text.splice(at..at, attributes.bytes());
            }
        }
        Mutation::Version { value } => {
            if let Some(&at) = positions_after(text, b"<robot").first() {
                text.splice(at..at, format!(" version=\"{value}\"").bytes());
            }
        }
    }
}

/// Every property a loaded chain must have.
fn check_chain(chain: &Chain) {
    let n = chain.dof();
    assert!(n >= 1);
    let limits = chain.limits();
    let sources = chain.limit_sources();
    for table in [
        &limits.position_min,
        &limits.position_max,
        &limits.velocity_max,
        &limits.acceleration_max,
        &limits.jerk_max,
    ] {
        assert_eq!(table.len(), n);
    }
    assert_eq!((sources.acceleration.len(), sources.jerk.len()), (n, n));
    for (i, kind) in chain.joint_kinds().iter().enumerate() {
        let (lower, upper) = (limits.position_min[i], limits.position_max[i]);
        assert!(lower <= upper, "joint {i}: [{lower}, {upper}]");
        if *kind != JointKind::Continuous {
            assert!(lower.is_finite() && upper.is_finite(), "joint {i}");
        }
        let velocity = limits.velocity_max[i];
        assert!(
            velocity.is_finite() && velocity > 0.0,
            "joint {i}: {velocity}"
        );
        for (value, source, known) in [
            (
                limits.acceleration_max[i],
                sources.acceleration[i],
                PANDA_ACCELERATION_MAX,
            ),
            (limits.jerk_max[i], sources.jerk[i], PANDA_JERK_MAX),
        ] {
            assert!(value > 0.0, "joint {i}: rate limit {value}");
            assert_eq!(
                value.is_infinite(),
                source == LimitSource::Unknown,
                "joint {i}"
            );
            if let LimitSource::KnownRobot(_) = source {
                assert_eq!(value, known[i]);
            }
        }
    }
    assert_eq!(
        chain.has_unknown_rate_limits(),
        !chain.unknown_rate_limits().is_empty()
    );

    let mut ws = chain.workspace();
    let qdot: Vec<f64> = limits
        .velocity_max
        .iter()
        .map(|velocity| 0.5 * velocity.min(1.0))
        .collect();
    let finite_bound = |bound: f64| if bound.is_finite() { bound } else { 0.0 };
    let configurations: [Vec<f64>; 3] = [
        (0..n)
            .map(|i| {
                0.5 * finite_bound(limits.position_min[i])
                    + 0.5 * finite_bound(limits.position_max[i])
            })
            .collect(),
        limits
            .position_min
            .iter()
            .map(|b| finite_bound(*b))
            .collect(),
        limits
            .position_max
            .iter()
            .map(|b| finite_bound(*b))
            .collect(),
    ];
    for q in configurations {
        chain.update(&q, &mut ws).expect("q has the chain's length");
        assert!(ws.position().iter().all(|v| v.is_finite()), "q = {q:?}");
        assert!(ws.rotation().iter().all(|v| v.is_finite()), "q = {q:?}");
        assert!(ws.jacobian().iter().all(|v| v.is_finite()), "q = {q:?}");
        chain
            .jacobian_rate_derivative(&qdot, &mut ws)
            .expect("qdot has the chain's length");
        assert!(ws.linear_rate_derivative().iter().all(|v| v.is_finite()));
        assert!(ws.angular_rate_derivative().iter().all(|v| v.is_finite()));
    }
}

/// Base and tip links to ask for: the Panda's, a sub-chain, a missing link.
fn links() -> impl Strategy<Value = (&'static str, &'static str)> {
    prop::sample::select(vec![
        (PANDA_BASE_LINK, PANDA_TIP_LINK),
        (PANDA_BASE_LINK, PANDA_TIP_LINK),
        (PANDA_BASE_LINK, "panda_link4"),
        ("panda_link3", PANDA_TIP_LINK),
        (PANDA_TIP_LINK, PANDA_BASE_LINK),
        ("x", PANDA_TIP_LINK),
    ])
}

proptest! {
    #![proptest_config(fuzz_config())]

    #[test]
    fn fuzz_urdf_from_str(
        mutations in prop::collection::vec(mutation(), 1..5),
        (base, tip) in links(),
    ) {
        let mut text = PANDA_URDF.as_bytes().to_vec();
        for mutation in &mutations {
            apply(&mut text, mutation);
        }
        let text = String::from_utf8_lossy(&text);
        if let Ok(chain) = Chain::from_urdf_str(&text, base, tip) {
            check_chain(&chain);
        }
    }

    #[test]
    fn fuzz_urdf_random_bytes(
        bytes in prop::collection::vec(any::<u8>(), 0..2000),
        (base, tip) in links(),
    ) {
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(chain) = Chain::from_urdf_str(&text, base, tip) {
            check_chain(&chain);
        }
    }

    #[test]
    fn fuzz_urdf_rate_limit_attributes(
        version in prop::sample::select(vec!["", " version=\"1.0\"", " version=\"1.2\""]),
        acceleration in prop::option::of(number()),
        deceleration in prop::option::of(number()),
        jerk in prop::option::of(number()),
    ) {
        let attribute = |name: &str, value: &Option<String>| {
            value.as_ref().map_or(String::new(), |value| format!(" {name}=\"{value}\""))
        };
        let text = format!(
            "<robot name=\"r\"{version}><link name=\"a\"/><link name=\"b\"/>\
             <joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
             <limit lower=\"-1\" upper=\"1\" velocity=\"1\"{}{}{}/></joint></robot>",
            attribute("acceleration", &acceleration),
            attribute("deceleration", &deceleration),
            attribute("jerk", &jerk),
        );
        let parse = |value: &Option<String>| {
            value.as_ref().map(|value| value.trim().parse::<f64>())
        };
        match Chain::from_urdf_str(&text, "a", "b") {
            Ok(chain) => {
                check_chain(&chain);
                // Whatever the version, the attributes that were given are
                // the limits: the smaller of acceleration and deceleration.
                let given = |value: &Option<String>| match parse(value) {
                    Some(Ok(value)) => value,
                    _ => f64::INFINITY,
                };
                let expected = given(&acceleration).min(given(&deceleration));
                prop_assert_eq!(chain.limits().acceleration_max[0], expected);
                prop_assert_eq!(chain.limits().jerk_max[0], given(&jerk));
            }
            Err(_) => {
                // Refused only for a value that is not a positive number.
                let bad = |value: &Option<String>| match parse(value) {
                    Some(Ok(value)) => value.is_nan() || value <= 0.0,
                    Some(Err(_)) => true,
                    None => false,
                };
                prop_assert!(
                    bad(&acceleration) || bad(&deceleration) || bad(&jerk),
                    "{}", text
                );
            }
        }
    }
}
