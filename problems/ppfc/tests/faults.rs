//! Faults in the simulation, each from its scenario file in `scenarios/` on a scaled-down raster
//! (4 mm × 1 mm, a generous solver time limit so the outcome does not depend on the machine):
//! sensor dropouts and outliers, a start off the path, a path out of reach, a surface shift.
//! Every run completes or stops safely with the event logged, never exceeds a joint limit and
//! never sends a non-finite command.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use ppfc::experiment::{ForearmSurface, RasterConfig};
use ppfc::{run_scenario, ScenarioConfig, ScenarioOutcome, StopReason};

fn scenario(file: &str) -> ScenarioConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(file);
    let mut config = ScenarioConfig::from_toml_file(&path).unwrap();
    config.raster = RasterConfig {
        axial_length: 0.004,
        arc_width: 0.001,
        ..config.raster
    };
    config
}

fn describe(outcome: &ScenarioOutcome) -> String {
    let m = &outcome.metrics;
    format!(
        "completed {}, stop {:?}, at rest {}, cycles {}, position RMS {:.4} mm, layer RMS {:.4} mm, layer max {:.4} mm, violations {:?}, events {:?}",
        m.path_completed,
        m.stop_reason,
        m.stopped_safely,
        m.cycles,
        m.position_error.rms * 1e3,
        m.layer_height_error.rms * 1e3,
        m.layer_height_error.max * 1e3,
        m.max_violation,
        m.events
    )
}

fn assert_safe(outcome: &ScenarioOutcome) {
    let m = &outcome.metrics;
    let summary = describe(outcome);
    assert!(m.path_completed || m.stopped_safely, "{summary}");
    assert!(m.max_violation.joint_position <= 0.0, "{summary}");
    assert!(m.max_violation.joint_velocity <= 0.0, "{summary}");
    assert!(m.max_violation.joint_acceleration <= 0.0, "{summary}");
    assert!(
        outcome.log.joint_commands.iter().all(|v| v.is_finite()),
        "{summary}"
    );
}

#[test]
fn dropouts_and_outliers_are_rejected_and_the_layer_height_held() {
    let outcome = run_scenario(&scenario("sensor_faults.toml"), &mut |_| {}).unwrap();
    let summary = describe(&outcome);
    assert_safe(&outcome);
    let m = &outcome.metrics;
    assert!(m.path_completed, "{summary}");
    assert!(m.events["sensor_dropout"] > 0, "{summary}");
    assert!(m.events["outlier_rejected"] > 0, "{summary}");
    assert_eq!(m.events["reading_reacquired"], 0, "{summary}");
    // Measured: RMS 0.039 mm, max 0.15 mm (the max of the fault-free run).
    assert!(m.layer_height_error.max <= 0.3e-3, "{summary}");
    assert!(m.layer_height_error.rms <= 0.05e-3, "{summary}");
    // Without the gate the outliers reach the layer-height controller (measured: RMS 0.18 mm,
    // max 0.67 mm).
    let mut ungated = scenario("sensor_faults.toml");
    ungated.reading_gate.max_jump = f64::INFINITY;
    let ungated = run_scenario(&ungated, &mut |_| {}).unwrap();
    assert_safe(&ungated);
    assert!(
        ungated.metrics.layer_height_error.rms > 2.0 * m.layer_height_error.rms,
        "ungated: {}; gated: {summary}",
        describe(&ungated)
    );
}

#[test]
fn a_start_4_mm_off_the_path_joins_it() {
    let outcome = run_scenario(&scenario("start_offset.toml"), &mut |_| {}).unwrap();
    let summary = describe(&outcome);
    assert_safe(&outcome);
    let first = outcome.log.cycles.first().unwrap();
    let start_distance = (first.tool_position - outcome.path.points()[0]).norm();
    assert!(start_distance > 3.5e-3, "{start_distance} m; {summary}");
    assert!(outcome.metrics.path_completed, "{summary}");
    // Joined: the last second is on the path.
    let tail = &outcome.metrics.position_errors[outcome.metrics.position_errors.len() - 100..];
    assert!(tail.iter().all(|e| *e < 0.5e-3), "{summary}");
}

#[test]
fn a_surface_shift_is_followed_after_the_gate_reacquires() {
    let config = scenario("surface_shift.toml");
    let outcome = run_scenario(&config, &mut |_| {}).unwrap();
    let summary = describe(&outcome);
    assert_safe(&outcome);
    let m = &outcome.metrics;
    assert!(m.path_completed, "{summary}");
    assert_eq!(m.events["surface_shift"], 1, "{summary}");
    assert!(m.events["reading_reacquired"] >= 1, "{summary}");
    let desired = config.layer_height.desired_height;
    let last = outcome.log.cycles.last().unwrap();
    let height = last.true_layer_height.unwrap();
    assert!((height - desired).abs() < 0.1e-3, "{height}; {summary}");
}

fn out_of_reach_path_csv(config: &ScenarioConfig) -> PathBuf {
    let surface = ForearmSurface::new(&config.surface).unwrap();
    let print = config.raster.generate(&surface).unwrap();
    let start = print.path.points()[0];
    let normal = print.path.normals()[0];
    let outwards = nalgebra::Vector3::new(start.x, start.y, 0.0).normalize();
    let mut text = String::from("x,y,z,nx,ny,nz\n");
    for i in 0..=1000 {
        let p = start + outwards * (2e-3 * i as f64);
        let _ = writeln!(
            text,
            "{},{},{},{},{},{}",
            p.x, p.y, p.z, normal.x, normal.y, normal.z
        );
    }
    let file = std::env::temp_dir().join(format!("ppfc-out-of-reach-{}.csv", std::process::id()));
    std::fs::write(&file, text).unwrap();
    file
}

#[test]
fn a_path_out_of_reach_ends_in_a_controlled_stop() {
    let mut config = scenario("unreachable.toml");
    let file = out_of_reach_path_csv(&config);
    config.run.path_csv = Some(file.clone());
    let outcome = run_scenario(&config, &mut |_| {});
    std::fs::remove_file(&file).unwrap();
    let outcome = outcome.unwrap();
    let summary = describe(&outcome);
    assert_safe(&outcome);
    let m = &outcome.metrics;
    assert!(!m.path_completed, "{summary}");
    assert!(
        matches!(
            m.stop_reason,
            Some(StopReason::NoProgress | StopReason::RepeatedFallbacks | StopReason::PathLost)
        ),
        "{summary}"
    );
    assert!(m.stopped_safely, "{summary}");
    assert_eq!(m.events["controlled_stop"], 1, "{summary}");
    assert_eq!(m.events["stopped_at_rest"], 1, "{summary}");
    assert!(outcome.log.cycles.last().unwrap().braking, "{summary}");
    let n = outcome.log.dof;
    let last = &outcome.log.joint_commands[outcome.log.joint_commands.len() - n..];
    assert!(last.iter().all(|c| *c == 0.0), "{last:?}");
}
