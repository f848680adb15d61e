//! Issue #16, items 7, 8 and 12 through the built `ppfc` binary: bad flags and scenario values
//! fail fast (before the run) with a message naming the file, the section and key or the flag,
//! and what would be valid; never a panic, a hang or an abort by allocation.

use std::process::{Command, Output};
use std::time::{Duration, Instant};

#[path = "../../ppfc/tests/support/scratch_files.rs"]
mod scratch_files;
use scratch_files::{scratch, write};

/// Prefix of this file's scratch directories.
const PREFIX: &str = "ppfc-cli-safety";

/// Longest a rejected command may take: validation happens before any simulation.
const FAST: Duration = Duration::from_secs(5);

fn ppfc(args: &[&str]) -> (Output, Duration) {
    let started = Instant::now();
    let output = Command::new(env!("CARGO_BIN_EXE_ppfc"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    (output, started.elapsed())
}

/// Runs `ppfc args` and checks that it fails cleanly and fast, before printing anything on
/// stdout, with every one of `expected` in its error message.
fn fails_fast_naming(args: &[&str], expected: &[&str]) {
    let (output, elapsed) = ppfc(args);
    let stderr = String::from_utf8_lossy(&output.stderr);
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(!output.status.success(), "{args:?} succeeded");
    assert!(
        !stderr.contains("panicked") && !stderr.to_lowercase().contains("backtrace"),
        "{args:?}: {stderr}"
    );
    assert!(stderr.starts_with("error: "), "{args:?}: {stderr}");
    assert!(
        !stderr.contains("unexpected argument"),
        "{args:?}: {stderr}"
    );
    assert!(stdout.is_empty(), "{args:?} ran: {stdout}");
    assert!(elapsed < FAST, "{args:?} took {elapsed:?}");
    for e in expected {
        assert!(stderr.contains(e), "{args:?}: `{e}` not in: {stderr}");
    }
}

#[test]
fn negative_and_huge_flags_say_what_would_be_valid() {
    let dir = scratch(PREFIX, "flags");
    let out = dir.display().to_string();
    let simulate = |flag: &str, value: &str, expected: &[&str]| {
        fails_fast_naming(
            &["simulate", "--quiet", "--out", &out, flag, value],
            expected,
        );
    };
    simulate(
        "--horizon",
        "-1",
        &[
            "--horizon",
            "-1 is not a valid horizon",
            "must be an integer in 1..=200",
        ],
    );
    simulate(
        "--horizon",
        "10000",
        &["--horizon", "10000 is not a valid horizon", "1..=200"],
    );
    simulate("--horizon", "0", &["--horizon", "1..=200"]);
    simulate(
        "--seed",
        "-1",
        &[
            "--seed",
            "-1 is not a valid seed",
            "0..=18446744073709551615",
        ],
    );
    fails_fast_naming(
        &["soak", "--cycles", "-5"],
        &[
            "--cycles",
            "-5 is not a valid cycle count",
            "1..=1000000000",
        ],
    );
    fails_fast_naming(
        &["bench", "--states", "-1"],
        &["--states", "-1 is not a valid state count", "1..=100000"],
    );
    fails_fast_naming(
        &["bench", "--horizons", "4,-8"],
        &["--horizons", "-8 is not a valid horizon", "1..=200"],
    );
    fails_fast_naming(
        &["bench", "--horizons", "10000"],
        &["--horizons", "1..=200"],
    );
    fails_fast_naming(
        &["bench", "--cycles", "-1"],
        &["--cycles", "-1 is not a valid cycle count", "2..=1000000"],
    );
}

#[test]
fn an_out_path_that_cannot_be_a_directory_fails_before_the_run() {
    let dir = scratch(PREFIX, "out");
    let file = write(&dir, "existing_file", "not a directory\n");
    fails_fast_naming(
        &["simulate", "--quiet", "--out", &file],
        &["--out", "existing_file", "is not a directory"],
    );
    let below_file = format!("{file}/results");
    fails_fast_naming(
        &["simulate", "--quiet", "--out", &below_file],
        &[
            "--out",
            "existing_file/results",
            "cannot create the directory",
        ],
    );
    fails_fast_naming(
        &["soak", "--cycles", "10", "--out", &file],
        &["--out", "existing_file", "is not a directory"],
    );
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "not a directory\n",
        "the file was touched"
    );
}

#[test]
fn scenario_values_name_the_file_section_and_key() {
    let dir = scratch(PREFIX, "configs");
    let out = dir.join("out").display().to_string();
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "time_limit.toml",
            "[solver]\ntime_limit_ms = 1e300\n",
            &[
                "time_limit.toml: [solver] time_limit_ms",
                "must be in (0, 10000] ms",
                "got 1e300",
            ],
        ),
        (
            "latency.toml",
            "[plant]\nlatency = 1e9\n",
            &[
                "latency.toml: [plant] latency",
                "must be in [0, 1] s",
                "got 1e9",
            ],
        ),
        (
            "horizon.toml",
            "[controller]\nhorizon = 10000\n",
            &["horizon.toml: [controller] horizon", "1..=200 steps"],
        ),
        (
            "outer.toml",
            "[solver]\nmax_outer_iterations = 1000000000\n",
            &["outer.toml: [solver] max_outer_iterations", "1..=100"],
        ),
        (
            "cycles.toml",
            "[controller]\ndt = 0.0001\n[run]\nmax_duration = 1e5\n",
            &[
                "cycles.toml: [run] max_duration",
                "more than 1000000",
                "must be at most 100 s",
            ],
        ),
        (
            "substeps.toml",
            "[plant]\nsubsteps = 1e12\n",
            &["substeps.toml", "line 2", "substeps"],
        ),
    ];
    for (name, text, expected) in cases {
        let file = write(&dir, name, text);
        fails_fast_naming(
            &["simulate", "--quiet", "--out", &out, "--config", &file],
            expected,
        );
        fails_fast_naming(&["soak", "--cycles", "10", "--config", &file], expected);
    }
}
