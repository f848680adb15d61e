//! Fuzzing of the scenario configuration (issue #16, item 8): TOML texts made by mutating the
//! default scenario's TOML are parsed and validated; nothing panics, and every config that
//! validates runs in bounded memory (its cycle count, horizon, substeps, delay line and raster
//! within their documented caps; a fraction of them is built into an experiment).
//!
//! Cases: `PPFC_FUZZ_CASES` (default 300), fixed seed. The campaign:
//! `PPFC_FUZZ_CASES=1000000 cargo test --release --workspace fuzz_`.

use ppfc::{ExperimentSetup, PlantConfig, PpfcParameters, ScenarioConfig};
use proptest::prelude::*;

#[path = "support/fuzz_config.rs"]
mod fuzz_support;
use fuzz_support::fuzz_config;

/// Values that break naive checks: huge, negative, non-finite, zero, integers for floats.
const SPECIALS: &[&str] = &[
    "1e300",
    "-1e300",
    "nan",
    "-nan",
    "inf",
    "-inf",
    "0",
    "0.0",
    "-0.0",
    "1",
    "-1",
    "1e9",
    "1e12",
    "1e-300",
    "5e-324",
    "10000",
    "1000000000",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "\"text\"",
    "true",
    "[]",
    "{}",
];

/// One edit of the TOML text.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the value of line `line` (modulo the line count) by a special value.
    Special { line: usize, value: usize },
    /// Replace the value of a line by a random float.
    Float { line: usize, value: f64 },
    /// Replace the value of a line by a random integer.
    Integer { line: usize, value: i64 },
    /// Drop a line.
    Drop { line: usize },
    /// Duplicate a line.
    Duplicate { line: usize },
    /// Insert bytes at a position (modulo the text's length).
    Bytes { at: usize, bytes: Vec<u8> },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), 0..SPECIALS.len())
            .prop_map(|(line, value)| Mutation::Special { line, value }),
        2 => (any::<usize>(), any::<f64>()).prop_map(|(line, value)| Mutation::Float { line, value }),
        2 => (any::<usize>(), any::<i64>())
            .prop_map(|(line, value)| Mutation::Integer { line, value }),
        1 => any::<usize>().prop_map(|line| Mutation::Drop { line }),
        1 => any::<usize>().prop_map(|line| Mutation::Duplicate { line }),
        1 => (any::<usize>(), proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(at, bytes)| Mutation::Bytes { at, bytes }),
    ]
}

/// `line` with its value replaced by `value`: after `key = ` for a key line, the whole line
/// (keeping a trailing comma) for an element of a multi-line array; other lines unchanged.
fn with_value(line: &str, value: &str) -> String {
    if let Some((key, _)) = line.split_once(" = ") {
        format!("{key} = {value}")
    } else if line.trim_end().ends_with(',') {
        format!("    {value},")
    } else {
        line.to_owned()
    }
}

fn apply(text: &str, mutations: &[Mutation]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut tail = String::new();
    for m in mutations {
        let n = lines.len().max(1);
        match m {
            Mutation::Special { line, value } => {
                if let Some(l) = lines.get_mut(line % n) {
                    *l = with_value(l, SPECIALS[*value]);
                }
            }
            Mutation::Float { line, value } => {
                if let Some(l) = lines.get_mut(line % n) {
                    *l = with_value(l, &format!("{value:?}").replace("NaN", "nan"));
                }
            }
            Mutation::Integer { line, value } => {
                if let Some(l) = lines.get_mut(line % n) {
                    *l = with_value(l, &value.to_string());
                }
            }
            Mutation::Drop { line } => {
                if !lines.is_empty() {
                    lines.remove(line % n);
                }
            }
            Mutation::Duplicate { line } => {
                if let Some(l) = lines.get(line % n).cloned() {
                    lines.insert(line % n, l);
                }
            }
            Mutation::Bytes { at, bytes } => {
                let noise = String::from_utf8_lossy(bytes).into_owned();
                if let Some(l) = lines.get_mut(at % n) {
                    let cut = l
                        .char_indices()
                        .map(|(i, _)| i)
                        .nth(at % (l.len() + 1))
                        .unwrap_or(l.len());
                    l.insert_str(cut, &noise);
                } else {
                    tail.push_str(&noise);
                }
            }
        }
    }
    lines.join("\n") + "\n" + &tail
}

/// What bounds a validated scenario's memory: everything the run allocates per cycle, per step
/// of the horizon, per delay step and per path point is within its documented cap.
fn assert_bounded(config: &ScenarioConfig) {
    assert!((1..=PpfcParameters::MAX_HORIZON).contains(&config.controller.horizon));
    assert!(config
        .controller
        .tilt_cone_deg
        .is_none_or(|angle| angle > 0.0 && angle <= 90.0));
    assert!(config.max_cycles() <= ScenarioConfig::MAX_CYCLES);
    assert!((1..=1000).contains(&config.plant.substeps));
    let delay = config.plant.latency * config.plant.substeps as f64 / config.controller.dt;
    assert!(delay <= PlantConfig::MAX_DELAY_STEPS as f64, "{delay}");
    let raster = &config.raster;
    assert!(raster.line_count() <= 1_000_001);
    let points = raster.line_count() as f64
        * (raster.axial_length + 0.5 * std::f64::consts::PI * raster.line_spacing)
        / raster.point_spacing;
    assert!(points <= 1.1e6, "{points}");
    assert!((1..=100).contains(&config.solver.max_outer_iterations));
    assert!((1..=10_000).contains(&config.solver.max_iterations));
    let settings = config.controller_settings().expect("valid settings");
    assert!(settings
        .solver
        .time_limit
        .is_none_or(|t| t.as_secs_f64() <= 10.0));
    let text = config.to_toml_string();
    assert_eq!(
        ScenarioConfig::from_toml_str(&text, "round trip").as_ref(),
        Ok(config)
    );
}

/// The default scenario with every optional key written out (the tool-tilt cone on), so the
/// mutations reach those keys too (dropping the line turns the cone off again).
fn base_scenario() -> ScenarioConfig {
    let mut config = ScenarioConfig::default();
    config.controller.tilt_cone_deg = Some(1.0);
    config
}

proptest! {
    #![proptest_config(fuzz_config(300))]

    #[test]
    fn fuzz_scenario_validate(
        mutations in proptest::collection::vec(mutation(), 1..5),
        build in 0u8..64,
    ) {
        let text = apply(&base_scenario().to_toml_string(), &mutations);
        if let Ok(config) = ScenarioConfig::from_toml_str(&text, "fuzz.toml") {
            if config.validate_named("fuzz.toml").is_ok() {
                assert_bounded(&config);
                if build == 0 {
                    // Builds the raster, the calibration error and the start (IK): an error or
                    // a set-up, never a panic.
                    if let Ok(setup) = ExperimentSetup::new(&config) {
                        prop_assert!(setup.path.points().len() <= 1_000_000);
                    }
                }
            }
        }
    }
}
