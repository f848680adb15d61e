//! Every class of bad input, through the built `ppfc` binary: the run fails with a non-zero exit
//! code and a message on stderr naming the file, line or field, never a panic or a backtrace.
//! Also: a good run writes the event counts to `summary.json` and the first events to
//! `events.csv`.

use std::path::Path;
use std::process::{Command, Output};

use mpc_kinematics::PANDA_URDF;

#[path = "../../ppfc/tests/support/scratch_files.rs"]
mod scratch_files;
use scratch_files::{scratch, write};

/// Prefix of this file's scratch directories.
const PREFIX: &str = "ppfc-cli";

fn ppfc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ppfc"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap()
}

/// Runs `simulate` with `args`, writing to `out`, and checks that it fails cleanly with every one
/// of `expected` in its error message.
fn fails_naming(args: &[&str], out: &Path, expected: &[&str]) {
    let out = out.display().to_string();
    let mut all = vec!["simulate", "--quiet", "--out", &out];
    all.extend_from_slice(args);
    let output = ppfc(&all);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{args:?} succeeded");
    assert!(
        !stderr.contains("panicked") && !stderr.to_lowercase().contains("backtrace"),
        "{args:?}: {stderr}"
    );
    assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: `{e}` not in: {stderr}");
    }
}

const HEADER: &str = "x,y,z,nx,ny,nz\n";

#[test]
fn bad_path_files_name_the_file_and_line() {
    let dir = scratch(PREFIX, "paths");
    let cases: [(&str, String, &[&str]); 9] = [
        ("empty.csv", String::new(), &["empty.csv", "got 0"]),
        (
            "header_only.csv",
            HEADER.to_owned(),
            &["header_only.csv", "got 0"],
        ),
        (
            "truncated.csv",
            format!("{HEADER}0.4,0,0.3,0,0,-1\n0.4,0.001,0."),
            &["truncated.csv", "line 3", "expected 6 columns"],
        ),
        (
            "columns.csv",
            format!("{HEADER}0.4,0,0.3,0,0,-1\n0.4,0.001,0.3,0,0,-1,7\n"),
            &["columns.csv", "line 3", "found 7"],
        ),
        (
            "not_a_number.csv",
            format!("{HEADER}0.4,0,0.3,0,0,-1\n0.4,zero,0.3,0,0,-1\n"),
            &["not_a_number.csv", "line 3", "`y`"],
        ),
        (
            "nan.csv",
            format!("{HEADER}0.4,0,0.3,0,0,-1\n0.4,0.001,nan,0,0,-1\n"),
            &["nan.csv", "path point 1", "z is not finite"],
        ),
        (
            "one_point.csv",
            format!("{HEADER}0.4,0,0.3,0,0,-1\n"),
            &["one_point.csv", "got 1"],
        ),
        (
            "duplicates.csv",
            format!("{HEADER}0.4,0,0.3,0,0,-1\n0.4,0,0.3,0,0,-1\n0.4,0,0.3,0,0,-1\n"),
            &["duplicates.csv", "two distinct points, got 1"],
        ),
        (
            "zero_normal.csv",
            format!("{HEADER}0.4,0,0.3,0,0,-1\n0.4,0.001,0.3,0,0,0\n"),
            &["zero_normal.csv", "path point 1", "normal has length"],
        ),
    ];
    for (name, text, expected) in cases {
        let file = write(&dir, name, &text);
        fails_naming(&["--path", &file], &dir, expected);
    }
    fails_naming(
        &["--path", &dir.join("missing.csv").display().to_string()],
        &dir,
        &["missing.csv", "cannot read"],
    );
}

#[test]
fn bad_scenario_files_name_the_file_line_and_field() {
    let dir = scratch(PREFIX, "configs");
    let cases: [(&str, &str, &[&str]); 12] = [
        (
            "truncated.toml",
            "[controller]\nhorizon = ",
            &["truncated.toml", "line 2"],
        ),
        (
            "unknown_field.toml",
            "[controller]\nhorizon = 8\nhorizn = 8\n",
            &["unknown_field.toml", "line 3", "horizn"],
        ),
        (
            "wrong_type.toml",
            "[controller]\nhorizon = \"eight\"\n",
            &["wrong_type.toml", "line 2"],
        ),
        (
            "horizon.toml",
            "[controller]\nhorizon = 0\n",
            &["horizon.toml: [controller] horizon", "1..=200"],
        ),
        (
            "dt_zero.toml",
            "[controller]\ndt = 0.0\n",
            &["dt_zero.toml: [controller] dt", "[0.0001, 1] s"],
        ),
        (
            "dt_negative.toml",
            "[controller]\ndt = -0.01\n",
            &["[controller] dt", "got -0.01"],
        ),
        (
            "dt_nan.toml",
            "[controller]\ndt = nan\n",
            &["[controller] dt", "NaN"],
        ),
        (
            "gain.toml",
            "[controller]\nk_d = -1.0\n",
            &["gain.toml: [controller] k_d", "[0, 1e12]"],
        ),
        (
            "layer_gain.toml",
            "[layer_height]\ngain = -4.0\n",
            &["layer_gain.toml: [layer_height] gain", "[0, 1000] 1/s"],
        ),
        (
            "solver.toml",
            "[solver]\nname = \"newton\"\n",
            &["solver.toml: [solver] name", "newton"],
        ),
        (
            "outliers.toml",
            "[sensor]\noutlier_probability = 2.0\n",
            &["outliers.toml: [sensor] outlier_probability", "[0, 1]"],
        ),
        (
            "shift.toml",
            "[surface_shift]\ntime = 1.0\ntranslation = [0.0, inf, 0.0]\n",
            &["shift.toml: [surface_shift] translation", "[-1, 1] m"],
        ),
    ];
    for (name, text, expected) in cases {
        let file = write(&dir, name, text);
        fails_naming(&["--config", &file], &dir, expected);
    }
    fails_naming(
        &["--config", &dir.join("missing.toml").display().to_string()],
        &dir,
        &["missing.toml", "cannot read"],
    );
}

#[test]
fn bad_command_line_values_name_the_field() {
    let dir = scratch(PREFIX, "flags");
    fails_naming(&["--horizon", "0"], &dir, &["--horizon", "1..=200"]);
    fails_naming(&["--solver", "newton"], &dir, &["[solver] name", "newton"]);
    let output = ppfc(&["soak", "--cycles", "0"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(
        stderr.contains("--cycles") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

#[test]
fn bad_robots_name_the_file_and_link() {
    let dir = scratch(PREFIX, "robots");
    let urdf = write(&dir, "panda.urdf", PANDA_URDF);
    let config = write(
        &dir,
        "links.toml",
        &format!("[robot]\nurdf = {urdf:?}\ntip_link = \"no_such_link\"\n"),
    );
    fails_naming(
        &["--config", &config],
        &dir,
        &["robot.urdf", "panda.urdf", "no_such_link"],
    );
    let empty = write(&dir, "empty.urdf", "");
    fails_naming(&["--robot", &empty], &dir, &["robot.urdf", "empty.urdf"]);
    let truncated = write(&dir, "truncated.urdf", &PANDA_URDF[..PANDA_URDF.len() / 2]);
    fails_naming(
        &["--robot", &truncated],
        &dir,
        &["robot.urdf", "truncated.urdf"],
    );
}

#[test]
fn a_run_writes_its_events_to_summary_json_and_events_csv() {
    let dir = scratch(PREFIX, "events");
    let config = write(
        &dir,
        "small.toml",
        "[raster]\naxial_length = 0.004\narc_width = 0.001\n\n[sensor]\ndropout_probability = 0.1\n",
    );
    let out = dir.display().to_string();
    let output = ppfc(&["simulate", "--quiet", "--out", &out, "--config", &config]);
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let events = summary["events"].as_object().unwrap();
    assert!(events["sensor_dropout"].as_u64().unwrap() > 0, "{events:?}");
    assert_eq!(events["controlled_stop"].as_u64(), Some(0));
    assert_eq!(summary["path_completed"], serde_json::Value::Bool(true));
    assert_eq!(summary["outcome"], "completed");
    assert!(
        summary["stopped_safely"].is_null(),
        "no controlled stop was needed"
    );
    let csv = std::fs::read_to_string(dir.join("events.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("cycle,time_s,event,detail"));
    let dropouts = lines.filter(|l| l.contains(",sensor_dropout,")).count();
    assert!((1..=5).contains(&dropouts), "{csv}");
}

#[test]
fn a_reader_that_goes_away_is_not_a_crash() {
    // `ppfc simulate | head -1`: the pipe's reader closes before the run prints its tables.
    // The run goes on, writes its files and exits normally, without a panic.
    let out = scratch(PREFIX, "closed-pipe");
    let config = write(
        &out,
        "short.toml",
        "[raster]\naxial_length = 0.002\narc_width = 0.001\n",
    );
    let out_dir = out.join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_ppfc"))
        .args(["simulate", "--quiet", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&out_dir)
        .env("RUST_BACKTRACE", "1")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(out_dir.join("summary.json").is_file());
}
