//! Regression tests of issue #30's input items: over-long arrays in a scenario file are refused
//! naming the key (8), and scenario and path files that are not regular files or are too large
//! are refused before they are read (9).

use std::path::Path;
use std::process::Command;

use ppfc::{DesiredPath, ScenarioConfig};

#[test]
fn a_list_of_another_length_is_refused_naming_its_key() {
    // `axis_origin = [0.45, 0.0, 0.2, 9.0]` ran with the 9.0 dropped.
    for (section, key, value) in [
        ("surface", "axis_origin", "[0.45, 0.0, 0.2, 9.0]"),
        ("surface", "axis_direction", "[0.0, 1.0, 0.0, \"x\"]"),
        ("surface", "bump_centre", "[0.0, 0.0, 0.0]"),
        ("surface", "bump_centre", "[0.0]"),
        ("raster", "centre", "[0.0, 0.0, true]"),
        ("calibration", "pivot", "[0.45, 0.0, 0.24, [1]]"),
        ("surface_shift", "translation", "[0.0, 0.0, 0.001, 0.0]"),
    ] {
        let mut text = format!("[{section}]\n{key} = {value}\n");
        if section == "surface_shift" {
            text.push_str("time = 1.0\n");
        }
        let error = ScenarioConfig::from_toml_str(&text, "scenario.toml")
            .unwrap_err()
            .to_string();
        assert!(error.contains(key), "{text}: {error}");
        assert!(error.contains("scenario.toml"), "{text}: {error}");
        assert!(error.contains("exactly"), "{text}: {error}");
    }
}

fn fifo(name: &str) -> std::path::PathBuf {
    let path = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
    std::fs::remove_file(&path).ok();
    let made = Command::new("mkfifo").arg(&path).status().unwrap();
    assert!(made.success());
    path
}

#[test]
fn devices_fifos_and_huge_files_are_refused_before_they_are_read() {
    // `--config /dev/zero` and `--path /dev/zero` read until memory ran out; a FIFO blocked.
    let config_fifo = fifo("ppfc-config-fifo");
    let path_fifo = fifo("ppfc-path-fifo");
    for file in [Path::new("/dev/zero"), config_fifo.as_path()] {
        let error = ScenarioConfig::from_toml_file(file)
            .unwrap_err()
            .to_string();
        assert!(error.contains("not a regular file"), "{error}");
    }
    for file in [Path::new("/dev/zero"), path_fifo.as_path()] {
        let error = DesiredPath::from_csv_file(file).unwrap_err().to_string();
        assert!(error.contains("not a regular file"), "{error}");
    }
    // A URDF read through a FIFO blocked too.
    let error = mpc_kinematics::Chain::from_urdf_file_auto(&path_fifo, None, None)
        .unwrap_err()
        .to_string();
    assert!(error.contains("not a regular file"), "{error}");
    std::fs::remove_file(config_fifo).ok();
    std::fs::remove_file(path_fifo).ok();
    let large = std::env::temp_dir().join(format!("ppfc-large-{}.toml", std::process::id()));
    let comment = "#".repeat(ScenarioConfig::MAX_FILE_BYTES as usize);
    std::fs::write(&large, format!("{comment}\n")).unwrap();
    let error = ScenarioConfig::from_toml_file(&large)
        .unwrap_err()
        .to_string();
    std::fs::remove_file(&large).ok();
    assert!(error.contains("more than 1048576 bytes"), "{error}");
    assert!(error.contains("scenario file"), "{error}");
}

#[test]
fn a_joint_range_narrower_than_the_position_margin_names_the_file_and_the_joint() {
    // Issue #30 item 11: refused as "`position_margin` … less than half the narrowest joint
    // range (0.00000999…)", an internal parameter, with the full range printed as the half.
    let urdf = mpc_kinematics::PANDA_URDF.replace(
        r#"<limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.61"/>"#,
        r#"<limit lower="0.5" upper="0.50001" effort="12" velocity="2.61"/>"#,
    );
    let file = std::env::temp_dir().join(format!("ppfc-narrow-{}.urdf", std::process::id()));
    std::fs::write(&file, urdf).unwrap();
    let mut config = ScenarioConfig::default();
    config.robot.urdf = Some(file.clone());
    let error = ppfc::ExperimentSetup::new(&config).unwrap_err().to_string();
    std::fs::remove_file(&file).ok();
    for expected in [
        file.display().to_string().as_str(),
        "joint `panda_joint",
        "1.000e-5",
        "1e-4",
    ] {
        assert!(error.contains(expected), "{expected} not in: {error}");
    }
}
