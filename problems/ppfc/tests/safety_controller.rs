//! Regression tests of issue #16's controller and closed-loop items: implausible measurements
//! brake instead of solving (1), position limits hold in hard runs (4), contact with the skin
//! stops the run (5), noisy encoders never report a completed path (6), and a stalled run's
//! registration is flagged (11).

use std::sync::Arc;

use mpc_kinematics::{Chain, PANDA_BASE_LINK, PANDA_READY, PANDA_TIP_LINK, PANDA_URDF};
use nalgebra::Vector3;
use ppfc::{run_scenario, DesiredPath, PpfcParameters, PpfcProblem, ScenarioConfig, StopReason};

#[path = "support/straight_controller.rs"]
mod straight;
use straight::straight_controller;

fn urdf_panda() -> Chain {
    Chain::from_urdf_str(PANDA_URDF, PANDA_BASE_LINK, PANDA_TIP_LINK).unwrap()
}

#[test]
fn an_implausible_reading_brakes_with_a_finite_command_for_either_panda() {
    for chain in [Chain::panda(), urdf_panda()] {
        let limits = Chain::panda().limits().clone();
        let mut c = straight_controller(chain, 20, 4);
        let mut q = PANDA_READY.to_vec();
        for _ in 0..5 {
            let report = c.step(&q, Some(0.8e-3)).unwrap();
            assert!(report.implausible.is_none());
        }
        for bad in [1e10, f64::NAN, f64::INFINITY, PANDA_READY[4] + 0.5] {
            q[4] = bad;
            let report = c.step(&q, Some(0.8e-3)).unwrap();
            assert!(report.implausible.is_some(), "{bad} accepted");
            assert!(report.mode_loop.is_none(), "{bad} was solved on");
            for (j, v) in c.command().iter().enumerate() {
                assert!(
                    v.is_finite() && v.abs() <= limits.velocity_max[j],
                    "{bad}: {v}"
                );
            }
        }
        // Braking from the last accepted reading brings the robot to rest.
        for _ in 0..100 {
            c.brake(&q).unwrap();
        }
        assert!(c.at_rest());
        assert!(c.step(&q[..3], None).is_err());
    }
}

fn run(config: &ScenarioConfig) -> ppfc::ScenarioOutcome {
    run_scenario(config, &mut |_| {}).unwrap()
}

#[test]
fn position_limits_hold_from_a_start_far_off_the_path() {
    let mut config = ScenarioConfig::default();
    config.run.start_offset = 1.0;
    config.run.max_duration = 5.0;
    let outcome = run(&config);
    let v = outcome.metrics.max_violation;
    assert!(v.joint_position <= 0.0, "{v:?}");
    assert!(
        v.joint_velocity <= 0.0 && v.joint_acceleration <= 0.0,
        "{v:?}"
    );
    assert!(outcome.metrics.at_rest);
}

#[test]
fn a_nozzle_driven_into_the_skin_stops_the_run() {
    // A layer height of zero drives the nozzle onto the skin: the contact rule stops the run
    // before the nozzle goes in by more than a fraction of a millimetre.
    let mut config = ScenarioConfig::default();
    config.layer_height.desired_height = 0.0;
    config.run.max_duration = 10.0;
    let outcome = run(&config);
    let m = &outcome.metrics;
    assert_eq!(
        m.stop_reason,
        Some(StopReason::SurfaceContact),
        "{:?}",
        m.events
    );
    assert!(m.stopped_safely && !m.path_completed);
    assert!(m.events.get("surface_contact").copied().unwrap_or(0) > 0);
    assert!(
        m.max_violation.surface_penetration < 0.2e-3,
        "{:?}",
        m.max_violation
    );
}

#[test]
fn noisy_encoders_never_report_a_completed_path() {
    let mut config = ScenarioConfig::default();
    config.plant.position_noise = 0.1;
    let outcome = run(&config);
    let m = &outcome.metrics;
    assert!(!m.path_completed);
    assert_eq!(m.stop_reason, Some(StopReason::ImplausibleMeasurement));
    assert!(m.stopped_safely);
}

#[test]
fn a_stalled_run_flags_its_registration() {
    // A 10 µs budget: the robot hardly moves; ICP of a point cloud onto the path is no
    // tracking error.
    let mut config = ScenarioConfig::default();
    config.solver.time_limit_ms = Some(0.01);
    config.run.max_duration = 3.0;
    let outcome = run(&config);
    let m = &outcome.metrics;
    assert!(!m.registration_quality.meaningful);
    assert!(m.registration_quality.reason.is_some());
    assert!(m.registration_quality.coverage < 0.5);
    assert!(m.unregistered_position_error.rms.is_finite());
}

/// A serial chain of `joints` revolute joints 0.1 m apart, axes alternating z and y.
fn serial_urdf(joints: usize) -> String {
    let mut text = String::from("<robot name=\"serial\"><link name=\"l0\"/>");
    for j in 0..joints {
        let axis = if j % 2 == 0 { "0 0 1" } else { "0 1 0" };
        text.push_str(&format!(
            "<link name=\"l{next}\"/><joint name=\"j{j}\" type=\"revolute\"><parent link=\"l{j}\"/>\
             <child link=\"l{next}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"{axis}\"/>\
             <limit lower=\"-2\" upper=\"2\" velocity=\"2\" acceleration=\"10\" jerk=\"5000\"/></joint>",
            next = j + 1
        ));
    }
    text.push_str("</robot>");
    text
}

#[test]
fn chains_the_ppfc_cannot_drive_are_refused_with_the_reason() {
    // Five joints: the PPFC's six task DoFs are named, not "the tool cannot reach".
    let file = std::env::temp_dir().join(format!("ppfc-five-{}.urdf", std::process::id()));
    std::fs::write(&file, PANDA_URDF).unwrap();
    let mut config = ScenarioConfig::default();
    config.robot.urdf = Some(file.clone());
    config.robot.tip_link = Some("panda_link5".into());
    let error = ppfc::ExperimentSetup::new(&config).unwrap_err().to_string();
    std::fs::remove_file(&file).unwrap();
    assert!(
        error.contains("5 joints") && error.contains("at least 6"),
        "{error}"
    );
    assert!(!error.contains("cannot reach"), "{error}");

    // Too many joints, and too many decision variables for a control cycle.
    assert!(ppfc::check_joint_count(ppfc::MAX_JOINTS + 1).is_err());
    let chain = Chain::from_urdf_str(&serial_urdf(9), "l0", "l9").unwrap();
    let path = DesiredPath::new(
        vec![Vector3::new(0.0, 0.0, 0.5), Vector3::new(0.001, 0.0, 0.5)],
        vec![Vector3::z(); 2],
    )
    .unwrap();
    let parameters = PpfcParameters {
        horizon: 200,
        ..PpfcParameters::default()
    };
    let error = PpfcProblem::new(chain.clone(), Arc::new(path.clone()), parameters)
        .err()
        .unwrap()
        .to_string();
    assert!(
        error.contains("1800 decision variables") && error.contains("h_p ≤ 177"),
        "{error}"
    );
    let parameters = PpfcParameters {
        horizon: 177,
        ..PpfcParameters::default()
    };
    assert!(PpfcProblem::new(chain, Arc::new(path), parameters).is_ok());
}

#[test]
fn a_continuous_joint_builds_the_ppfc_and_runs() {
    // Joints 1 and 7 of the Panda made continuous (no position bound): the OCP no longer starts
    // from the middle of an infinite range (NaN), and the run keeps every limit.
    let urdf = PANDA_URDF
        .replace(
            "name=\"panda_joint1\" type=\"revolute\"",
            "name=\"panda_joint1\" type=\"continuous\"",
        )
        .replace(
            "name=\"panda_joint7\" type=\"revolute\"",
            "name=\"panda_joint7\" type=\"continuous\"",
        );
    assert_ne!(urdf, PANDA_URDF);
    let file = std::env::temp_dir().join(format!("ppfc-continuous-{}.urdf", std::process::id()));
    std::fs::write(&file, &urdf).unwrap();
    let mut config = ScenarioConfig::default();
    config.robot.urdf = Some(file.clone());
    config.run.max_duration = 3.0;
    let outcome = run_scenario(&config, &mut |_| {});
    std::fs::remove_file(&file).unwrap();
    let m = outcome.unwrap().metrics;
    assert!(m.stop_reason.is_none() || m.stop_reason == Some(StopReason::MaxDuration));
    assert!(m.max_violation.joint_velocity <= 0.0 && m.max_violation.joint_acceleration <= 0.0);
    assert!(m.position_error.rms < 1e-3, "{:?}", m.position_error);
}

#[test]
fn the_safety_sections_have_ranges_named_with_the_file() {
    for (text, key) in [
        (
            "[contact]\nmin_layer_height = 1e300\n",
            "[contact] min_layer_height",
        ),
        ("[contact]\nsettle_time = -1.0\n", "[contact] settle_time"),
        (
            "[measurement]\njump_factor = 0.5\n",
            "[measurement] jump_factor",
        ),
        (
            "[measurement]\nposition_tolerance = nan\n",
            "[measurement] position_tolerance",
        ),
        (
            "[layer_height]\nmax_correction = 1.0\n",
            "[layer_height] max_correction",
        ),
        (
            "[robot]\ndefault_acceleration_max = 0.0\n",
            "[robot] default_acceleration_max",
        ),
    ] {
        let config = ScenarioConfig::from_toml_str(text, "safety.toml").unwrap();
        let error = config
            .validate_named("safety.toml")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("safety.toml") && error.contains(key),
            "{text}: {error}"
        );
        assert!(error.contains("must be in"), "{text}: {error}");
    }
}
