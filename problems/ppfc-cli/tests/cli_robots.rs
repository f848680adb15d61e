//! Robots other than the embedded Panda, through the built `ppfc` binary (issue #17 items 3 and
//! 4): each runs the default scenario to the end of the path within every joint limit.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

#[path = "../../ppfc/tests/support/scratch_files.rs"]
mod scratch_files;
use scratch_files::{scratch, write};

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
        .join("../ppfc/tests/data")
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

#[test]
fn a_6_dof_arm_with_its_own_link_names_completes_the_default_scenario() {
    // The UR5e from its published DH parameters and limits; its links are not the Panda's.
    let out = scratch(PREFIX, "ur5e");
    let (stdout, summary) = simulate(
        &out,
        &[
            "--robot",
            &fixture("ur5e.urdf"),
            "--base-link",
            "base_link",
            "--tip-link",
            "tool0",
        ],
    );
    completed_within_limits(&summary);
    let robot = &summary["robot"];
    assert_eq!(robot["base_link"], "base_link", "{robot}");
    assert_eq!(robot["tip_link"], "tool0", "{robot}");
    assert_eq!(robot["joints"], 6, "{robot}");
    assert_eq!(robot["chosen"], "given", "{robot}");
    assert!(
        stdout.contains("base_link → tool0, 6 joints (given)"),
        "{stdout}"
    );
    // The acceleration and jerk limits the UR5e does not publish are the stated defaults.
    let sources = summary["rate_limit_sources"].as_str().unwrap();
    assert!(sources.contains("default"), "{sources}");
}

/// A scenario of the first `seconds` of the default one, for the runs that only need to start.
fn short_run(dir: &Path, seconds: f64) -> String {
    write(
        dir,
        "short.toml",
        &format!("[run]\nmax_duration = {seconds}\n"),
    )
}

#[test]
fn the_chain_is_found_and_reported_when_no_link_is_given() {
    let out = scratch(PREFIX, "found");
    let config = short_run(&out, 1.0);
    let (stdout, summary) = simulate(
        &out,
        &["--config", &config, "--robot", &fixture("ur5e.urdf")],
    );
    // The `base` frame hanging off base_link through a fixed joint is no chain.
    let chosen = "base_link → tool0, 6 joints (base the root of the URDF tree, tip the only leaf ending a chain of movable joints)";
    assert!(stdout.contains(chosen), "{stdout}");
    assert_eq!(summary["robot"]["tip_link"], "tool0");
    assert!(summary["robot"]["chosen"]
        .as_str()
        .unwrap()
        .contains("only leaf"));
    assert_eq!(
        summary["max_violation"]["joint_position"].as_f64(),
        Some(0.0)
    );
    // config.toml names the chain, so the run repeats from it.
    let written = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(
        written.contains("base_link = \"base_link\"") && written.contains("tip_link = \"tool0\""),
        "{written}"
    );
}

/// Runs `simulate` with `args` and returns its error message, checking it failed cleanly.
fn fails(out: &Path, args: &[&str]) -> String {
    let out_text = out.display().to_string();
    let mut all = vec!["simulate", "--quiet", "--out", &out_text];
    all.extend_from_slice(args);
    let output = ppfc(&all);
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    assert!(!output.status.success(), "{args:?} succeeded");
    assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    stderr
}

#[test]
fn an_ambiguous_tree_is_an_error_listing_the_candidate_leaves() {
    let dir = scratch(PREFIX, "ambiguous");
    let ur5e = std::fs::read_to_string(fixture("ur5e.urdf")).unwrap();
    let camera = "  <link name=\"camera\"/>\n  <joint name=\"camera_mount\" type=\"fixed\">\n    \
                  <parent link=\"wrist_3_link\"/>\n    <child link=\"camera\"/>\n  </joint>\n</robot>";
    let urdf = write(&dir, "ur5e_camera.urdf", &ur5e.replace("</robot>", camera));
    let error = fails(&dir, &["--robot", &urdf]);
    for part in [
        "ur5e_camera.urdf",
        "ambiguous",
        "`camera` (6 movable joints)",
        "`tool0` (6 movable joints)",
        "--tip-link",
    ] {
        assert!(error.contains(part), "`{part}` not in: {error}");
    }
    // Naming the tip resolves it.
    let config = short_run(&dir, 0.1);
    simulate(
        &dir,
        &["--config", &config, "--robot", &urdf, "--tip-link", "tool0"],
    );
}

#[test]
fn a_robot_with_too_few_joints_is_refused_saying_so() {
    let out = scratch(PREFIX, "five");
    let error = fails(
        &out,
        &[
            "--robot",
            &fixture("ur5e.urdf"),
            "--tip-link",
            "wrist_2_link",
        ],
    );
    assert!(
        error.contains("has 5 joints") && error.contains("at least 6"),
        "{error}"
    );
    let error = fails(
        &out,
        &["--robot", &fixture("ur5e.urdf"), "--tip-link", "no_link"],
    );
    assert!(
        error.contains("tip link `no_link` does not exist"),
        "{error}"
    );
}
