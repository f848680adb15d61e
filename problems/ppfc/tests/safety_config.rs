//! Issue #16, items 7, 8 and 12 (library part): every numeric scenario setting has a documented
//! valid range checked by `ScenarioConfig::validate`, whose errors name the section, the key,
//! what would be valid and the value (and the file, through `validate_named`); no bad value
//! panics, hangs or aborts by allocation.

use ppfc::{PlantConfig, PpfcError, PpfcParameters, ScenarioConfig};

/// The default scenario with `text` (TOML) parsed over it, then validated; the error's message.
fn error_of(text: &str) -> String {
    let config = ScenarioConfig::from_toml_str(text, "scenario.toml").expect("parses");
    match config.validate_named("scenario.toml") {
        Ok(()) => panic!("{text:?} validated"),
        Err(e) => e.to_string(),
    }
}

/// Checks that `text` fails validation with every one of `expected` in the message.
fn rejects(text: &str, expected: &[&str]) {
    let message = error_of(text);
    for e in expected {
        assert!(message.contains(e), "{text:?}: `{e}` not in: {message}");
    }
}

#[test]
fn the_default_scenario_is_valid_and_round_trips() {
    let config = ScenarioConfig::default();
    assert!(config.validate().is_ok());
    let text = config.to_toml_string();
    let parsed = ScenarioConfig::from_toml_str(&text, "default").unwrap();
    assert_eq!(parsed, config);
    assert_eq!(config.max_cycles(), 40_000);
    assert!(config.controller_settings().is_ok());
}

#[test]
fn item_7_a_huge_time_limit_is_an_error_not_a_panic() {
    rejects(
        "[solver]\ntime_limit_ms = 1e300\n",
        &[
            "scenario.toml: [solver] time_limit_ms",
            "must be in (0, 10000] ms",
            "got 1e300",
        ],
    );
    let config = ScenarioConfig::from_toml_str("[solver]\ntime_limit_ms = 1e300\n", "s").unwrap();
    assert!(matches!(
        config.controller_settings(),
        Err(PpfcError::InvalidSetting {
            section: "solver",
            key: "time_limit_ms",
            ..
        })
    ));
    for value in ["0.0", "-1.0", "nan", "inf", "10000.5"] {
        rejects(
            &format!("[solver]\ntime_limit_ms = {value}\n"),
            &["[solver] time_limit_ms"],
        );
    }
    assert!(
        ScenarioConfig::from_toml_str("[solver]\ntime_limit_ms = 10000.0\n", "s")
            .unwrap()
            .validate()
            .is_ok()
    );
}

#[test]
fn item_8_settings_that_would_allocate_without_bound_are_rejected() {
    rejects(
        "[controller]\nhorizon = 10000\n",
        &[
            "scenario.toml: [controller] horizon",
            "must be in 1..=200 steps",
            "got 10000",
        ],
    );
    rejects(
        "[plant]\nlatency = 1e9\n",
        &[
            "scenario.toml: [plant] latency",
            "must be in [0, 1] s",
            "got 1e9",
        ],
    );
    rejects(
        "[plant]\nsubsteps = 1000000000000\n",
        &["[plant] substeps", "must be in 1..=1000"],
    );
    rejects(
        "[solver]\nmax_outer_iterations = 1000000000\n",
        &["[solver] max_outer_iterations", "must be in 1..=100"],
    );
    rejects(
        "[solver]\nmax_iterations = 1000000000\n",
        &["[solver] max_iterations", "must be in 1..=10000"],
    );
    // The products: cycles = max_duration / dt and the plant's delay line.
    rejects(
        "[controller]\ndt = 0.0001\n[run]\nmax_duration = 1000.0\n",
        &[
            "[run] max_duration",
            "10000000 control cycles",
            "at most 100 s",
        ],
    );
    rejects(
        "[controller]\ndt = 0.0001\n[plant]\nlatency = 1.0\nsubsteps = 1000\n[run]\nmax_duration = 1.0\n",
        &["[plant] latency", "delay steps, more than 100000"],
    );
    rejects(
        "[raster]\narc_width = 0.1\npoint_spacing = 0.000001\n",
        &["[raster] point_spacing", "points, more than 1e6"],
    );
    assert_eq!(
        (
            PpfcParameters::MAX_HORIZON,
            PlantConfig::MAX_DELAY_STEPS,
            ScenarioConfig::MAX_CYCLES
        ),
        (200, 100_000, 1_000_000)
    );
}

#[test]
fn item_12_messages_name_section_key_and_range_without_a_file() {
    let config =
        ScenarioConfig::from_toml_str("[solver]\nmax_iterations = 0\n", "scenario.toml").unwrap();
    assert_eq!(
        config.validate().unwrap_err().to_string(),
        "[solver] max_iterations: must be in 1..=10000 iterations, got 0"
    );
    assert_eq!(
        config.validate_named("my.toml").unwrap_err().to_string(),
        "my.toml: [solver] max_iterations: must be in 1..=10000 iterations, got 0"
    );
    // The experiment's sections are named as in the file (`[sensor]`, not the type's name).
    rejects(
        "[sensor]\nmax_range = 5.0\n",
        &["scenario.toml: [sensor] max_range", "must be in (0, 1] m"],
    );
    rejects(
        "[surface]\nradius = 1e300\n",
        &["[surface] radius", "must be in [0.001, 1] m", "got 1e300"],
    );
    rejects(
        "[calibration]\ntranslation = -1.0\n",
        &["[calibration] translation", "[0, 0.1] m"],
    );
    rejects(
        "[surface_shift]\ntime = 1.0\ntranslation = [0.0, 1e300, 0.0]\n",
        &["[surface_shift] translation", "[-1, 1] m"],
    );
    rejects(
        "[robot]\ntool_length = 1e300\n",
        &["[robot] tool_length", "[0, 1] m"],
    );
    rejects(
        "[reading_gate]\nmax_jump = -1.0\n",
        &["[reading_gate] max_jump", "(0, 1] m (or inf)"],
    );
    assert!(
        ScenarioConfig::from_toml_str("[reading_gate]\nmax_jump = inf\n", "s")
            .unwrap()
            .validate()
            .is_ok()
    );
    // The parser's own errors keep the file and line.
    let error = ScenarioConfig::from_toml_str("[plant]\nsubsteps = 1e12\n", "scenario.toml")
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("scenario.toml") && error.contains("line 2"),
        "{error}"
    );
}

/// The sections whose ranges this suite checks (issue #16, item 8).
const SECTIONS: [&str; 14] = [
    "controller",
    "layer_height",
    "solver",
    "scheme",
    "robot",
    "plant",
    "surface",
    "raster",
    "calibration",
    "sensor",
    "reading_gate",
    "stop_rule",
    "surface_shift",
    "run",
];

/// Every numeric key of the default scenario's sections (and of a surface shift), set to each of
/// a list of bad values, is rejected with a message naming its section and key (or by the
/// parser, naming the line), never a panic.
#[test]
fn every_numeric_setting_has_a_checked_range() {
    let config = ScenarioConfig {
        surface_shift: Some(ppfc::SurfaceShift {
            time: 1.0,
            translation: [0.0, 0.0, -1e-3],
        }),
        ..ScenarioConfig::default()
    };
    let table: toml::Table = toml::from_str(&config.to_toml_string()).unwrap();
    let mut checked = 0;
    for section in SECTIONS {
        let keys = &table[section];
        let keys = keys.as_table().unwrap();
        for (key, value) in keys {
            let bad: Vec<String> = match value {
                toml::Value::Float(_) => ["1e300", "-1e300", "nan", "inf", "-inf"]
                    .iter()
                    .filter(|b| !(key == "max_jump" && **b == "inf"))
                    .map(|b| (*b).to_owned())
                    .collect(),
                toml::Value::Integer(_) if key == "seed" => Vec::new(),
                toml::Value::Integer(_) => vec!["9223372036854775807".to_owned()],
                toml::Value::Array(items) if items.iter().all(toml::Value::is_float) => {
                    ["1e300", "-1e300", "nan", "inf"]
                        .iter()
                        .map(|b| format!("[{}]", vec![*b; items.len()].join(", ")))
                        .collect()
                }
                _ => Vec::new(),
            };
            for b in bad {
                let mut text = format!("[{section}]\n{key} = {b}\n");
                if section == "surface_shift" {
                    let other = if key == "time" {
                        "translation = [0.0, 0.0, 0.0]"
                    } else {
                        "time = 1.0"
                    };
                    text.push_str(other);
                    text.push('\n');
                }
                let message = match ScenarioConfig::from_toml_str(&text, "scenario.toml") {
                    Ok(config) => match config.validate_named("scenario.toml") {
                        Ok(()) => panic!("{text:?} validated"),
                        Err(e) => e.to_string(),
                    },
                    Err(e) => e.to_string(),
                };
                let named = format!("[{section}] {key}");
                assert!(
                    message.contains(&named) || message.contains("line 2"),
                    "{text:?}: {message}"
                );
                checked += 1;
            }
        }
    }
    assert!(checked > 100, "{checked}");
}

/// The ranges' ends are valid: the documented range is the checked one. A long period or
/// latency needs a layer-height gain low enough for a stable loop (`validate_loop`).
#[test]
fn range_ends_are_accepted() {
    for text in [
        "[controller]\nhorizon = 1\n",
        "[controller]\nhorizon = 200\n[run]\nmax_duration = 1.0\n",
        "[controller]\ndt = 1.0\n[layer_height]\ngain = 0.2\n",
        "[controller]\ndt = 0.0001\n[run]\nmax_duration = 100.0\n",
        "[plant]\nlatency = 1.0\nsubsteps = 1000\n[layer_height]\ngain = 0.2\n",
        "[solver]\nmax_outer_iterations = 100\nmax_iterations = 10000\n",
        "[run]\nmax_duration = 10000.0\n",
    ] {
        let config = ScenarioConfig::from_toml_str(text, "s").unwrap();
        assert!(config.validate().is_ok(), "{text}: {:?}", config.validate());
        assert!(config.max_cycles() <= ScenarioConfig::MAX_CYCLES);
    }
}
