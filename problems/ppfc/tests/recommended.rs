//! The recommended configuration (`scenarios/recommended.toml`) on a scaled-down raster (4 mm ×
//! 1 mm): it loads, validates, runs within every limit, and tracks the path it is given tighter
//! than Table I's gains on the same raster (lateral error to Π_k, angle to n_d,t, layer height).
//! Also: the summary reports that decomposition in its display units.

use std::path::Path;

use ppfc::experiment::RasterConfig;
use ppfc::{run_scenario, ScenarioConfig, ScenarioOutcome, Summary};

fn scaled(mut config: ScenarioConfig) -> ScenarioConfig {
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
        "completed {}, cycles {}, lateral RMS {:.4} mm, angle RMS {:.4}°, layer RMS {:.4} mm, positioning RMS {:.4} mm (floor {:.4}), violations {:?}",
        m.path_completed,
        m.cycles,
        m.lateral_error.rms * 1e3,
        m.tracking_angle.rms.to_degrees(),
        m.layer_height_error.rms * 1e3,
        m.position_error.rms * 1e3,
        m.metric_floor.rms * 1e3,
        m.max_violation
    )
}

#[test]
fn the_recommended_configuration_tracks_tighter_than_table_one() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/recommended.toml");
    let recommended = scaled(ScenarioConfig::from_toml_file(&file).unwrap());
    assert!(recommended.controller.terminal_weight > 1.0);
    let table_one = scaled(ScenarioConfig::default());
    let tuned = run_scenario(&recommended, &mut |_| {}).unwrap();
    let paper = run_scenario(&table_one, &mut |_| {}).unwrap();
    let (t, p) = (&tuned.metrics, &paper.metrics);
    let summary = format!(
        "recommended: {}\nTable I: {}",
        describe(&tuned),
        describe(&paper)
    );
    assert!(t.path_completed && p.path_completed, "{summary}");
    for violation in [
        t.max_violation.joint_position,
        t.max_violation.joint_velocity,
        t.max_violation.joint_acceleration,
        t.max_violation.joint_jerk,
        t.max_violation.surface_penetration,
    ] {
        assert!(violation <= 0.0, "{summary}");
    }
    assert!(t.lateral_error.rms < 0.5 * p.lateral_error.rms, "{summary}");
    assert!(
        t.tracking_angle.rms < 0.5 * p.tracking_angle.rms,
        "{summary}"
    );
    assert!(
        t.layer_height_error.rms < p.layer_height_error.rms,
        "{summary}"
    );
    // Same geometry, same calibration error: the same floor.
    assert_eq!(t.metric_floor, p.metric_floor, "{summary}");
}

#[test]
fn the_summary_reports_the_decomposition_in_millimetres_and_degrees() {
    let config = scaled(ScenarioConfig::default());
    let outcome = run_scenario(&config, &mut |_| {}).unwrap();
    let summary = Summary::new(&outcome, &config);
    let m = &outcome.metrics;
    assert!(m.metric_floor.rms > 0.0 && m.lateral_error.rms > 0.0 && m.tracking_angle.rms > 0.0);
    for (shown, si, factor) in [
        (summary.metric_floor_mm, m.metric_floor, 1e3),
        (summary.lateral_error_mm, m.lateral_error, 1e3),
        (
            summary.tracking_angle_deg,
            m.tracking_angle,
            180.0 / std::f64::consts::PI,
        ),
    ] {
        for (a, b) in [
            (shown.rms, si.rms),
            (shown.std, si.std),
            (shown.max, si.max),
        ] {
            assert!(
                (a - b * factor).abs() <= 1e-12 * a.abs().max(1.0),
                "{a} vs {b} × {factor}"
            );
        }
    }
    // Table I's gains on this raster: sub-millimetre errors, a floor below the registered error.
    assert!(
        summary.lateral_error_mm.rms < 1.0
            && summary.metric_floor_mm.rms < summary.position_error_mm.rms
    );
    assert!(summary.preparation_time_us.is_none());
}
