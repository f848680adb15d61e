//! The crates of the paper keep to their layers (book: Architecture): each one's direct
//! dependencies, read from its `Cargo.toml`, are within what its layer may use, so the OCP
//! compiles without the experiment's, the bench's or the CLI's crates.

use std::collections::BTreeSet;
use std::path::Path;

/// The direct (normal) dependencies of the crate at `path` (relative to the workspace root).
fn dependencies(path: &str) -> BTreeSet<String> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path)
        .join("Cargo.toml");
    let text = std::fs::read_to_string(&manifest)
        .unwrap_or_else(|e| panic!("{}: {e}", manifest.display()));
    let value: toml::Table = text.parse().expect("a valid manifest");
    value
        .get("dependencies")
        .and_then(toml::Value::as_table)
        .map(|table| table.keys().cloned().collect())
        .unwrap_or_default()
}

fn assert_within(path: &str, allowed: &[&str]) {
    let allowed: BTreeSet<String> = allowed.iter().map(|s| s.to_string()).collect();
    let extra: Vec<_> = dependencies(path).difference(&allowed).cloned().collect();
    assert!(
        extra.is_empty(),
        "{path} depends on {extra:?} beyond its layer"
    );
}

fn assert_without(path: &str, forbidden: &[&str]) {
    let found: Vec<_> = dependencies(path)
        .into_iter()
        .filter(|d| forbidden.contains(&d.as_str()))
        .collect();
    assert!(
        found.is_empty(),
        "{path} depends on {found:?}, above its layer"
    );
}

/// Crates of the experiment, the bench harness and the CLI, and what only they need.
const ABOVE_THE_CONTROL_SCHEME: &[&str] = &[
    "ppfc",
    "mpc-benches",
    "ppfc-cli",
    "mpc-solvers",
    "plotters",
    "clap",
    "indicatif",
    "kiddo",
    "optimization_engine",
];

#[test]
fn the_ocp_needs_only_the_core_the_kinematics_and_nalgebra() {
    assert_within(
        "problems/ppfc-ocp",
        &[
            "mpc-core",
            "mpc-kinematics",
            "nalgebra",
            "thiserror",
            "serde",
        ],
    );
}

#[test]
fn the_control_scheme_sits_on_the_ocp_only() {
    assert_within(
        "problems/ppfc-control",
        &[
            "mpc-core",
            "mpc-kinematics",
            "ppfc-ocp",
            "nalgebra",
            "serde",
        ],
    );
    assert_without("problems/ppfc-control", ABOVE_THE_CONTROL_SCHEME);
}

#[test]
fn nothing_below_the_cli_imports_it_or_the_bench() {
    assert_without(
        "problems/ppfc",
        &[
            "mpc-benches",
            "ppfc-cli",
            "clap",
            "indicatif",
            "optimization_engine",
        ],
    );
    assert_without("benches", &["ppfc-cli"]);
    for path in ["mpc-core", "solvers", "tests/problems"] {
        assert_without(
            path,
            &[
                "ppfc",
                "ppfc-ocp",
                "ppfc-control",
                "ppfc-cli",
                "mpc-benches",
            ],
        );
    }
}

#[test]
fn nothing_imports_the_python_bindings() {
    for path in [
        "mpc-core",
        "solvers",
        "tests/problems",
        "problems/kinematics",
        "problems/ppfc-ocp",
        "problems/ppfc-control",
        "problems/ppfc",
        "problems/ppfc-cli",
        "benches",
        "tests",
    ] {
        assert_without(path, &["ppfc-python", "pyo3", "numpy"]);
    }
}
