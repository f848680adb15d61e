//! Robots other than the embedded Panda, through the built `ppfc` binary (issue #17 items 3 and
//! 4): each runs the default scenario to the end of the path within every joint limit.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

#[path = "support/scratch_files.rs"]
#[allow(dead_code)] // `write` is for the robots of later tests
mod scratch_files;
use scratch_files::scratch;

/// Prefix of this file's scratch directories.
const PREFIX: &str = "ppfc-cli-robots";

fn ppfc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ppfc"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap()
}

/// A fixture of `tests/data/`.
fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
        .display()
        .to_string()
}

/// Runs `simulate --quiet --out <out> args…`, checks that it succeeded and returns its stdout
/// and `summary.json`.
fn simulate(out: &Path, args: &[&str]) -> (String, serde_json::Value) {
    let out_text = out.display().to_string();
    let mut all = vec!["simulate", "--quiet", "--out", &out_text];
    all.extend_from_slice(args);
    let output = ppfc(&all);
    let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{args:?}: {stdout}\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    (stdout, serde_json::from_str(&summary).unwrap())
}

/// The run reached the end of the path, stopped at rest by no stop rule, within every limit.
fn completed_within_limits(summary: &serde_json::Value) {
    assert_eq!(summary["path_completed"], true, "{summary:#}");
    assert_eq!(summary["at_rest"], true, "{summary:#}");
    assert!(summary["stop_reason"].is_null(), "{summary:#}");
    for (limit, value) in summary["max_violation"].as_object().unwrap() {
        assert_eq!(value.as_f64(), Some(0.0), "{limit}: {summary:#}");
    }
    let rms = summary["position_error_mm"]["rms"].as_f64().unwrap();
    assert!(rms < 1.0, "positioning error RMS {rms} mm");
}

#[test]
fn a_robot_with_continuous_joints_completes_the_default_scenario() {
    let out = scratch(PREFIX, "continuous");
    let (_, summary) = simulate(&out, &["--robot", &fixture("panda_continuous.urdf")]);
    completed_within_limits(&summary);
}
