//! Issue #17 item 3: continuous joints (no position bound) work in every part of the PPFC. A
//! robot may report a continuous joint's angle wrapped to any interval of 2π; the controller
//! must see neither an implausible reading nor a velocity in a wrap.

use std::f64::consts::TAU;
use std::path::PathBuf;

use mpc_kinematics::{Chain, JointKind, PANDA_BASE_LINK, PANDA_TIP_LINK};
use mpc_solvers::AnySolver;
use ppfc::experiment::DistanceSensor;
use ppfc::{
    ExperimentSetup, Implausible, MeasurementGuard, MeasurementGuardSettings, PpfcController,
    PpfcProblem, ScenarioConfig, SimulatedRobot,
};

/// The Panda with joints 1 and 7 continuous (tests/data/panda_continuous.urdf).
fn continuous_urdf() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/panda_continuous.urdf")
}

fn continuous_panda() -> Chain {
    Chain::from_urdf_file(continuous_urdf(), PANDA_BASE_LINK, PANDA_TIP_LINK).unwrap()
}

#[test]
fn the_fixture_has_two_unbounded_continuous_joints() {
    let chain = continuous_panda();
    let continuous: Vec<usize> = (0..chain.dof())
        .filter(|&j| chain.joint_kinds()[j] == JointKind::Continuous)
        .collect();
    assert_eq!(continuous, [0, 6]);
    for j in 0..chain.dof() {
        assert_eq!(chain.limits().is_unbounded(j), continuous.contains(&j));
    }
    assert!(!chain.limits().is_unbounded(chain.dof()));
}

#[test]
fn a_wrapped_continuous_reading_is_no_jump_but_a_real_jump_still_is() {
    let chain = continuous_panda();
    let limits = chain.limits().clone();
    let mut guard = MeasurementGuard::new(limits, MeasurementGuardSettings::default());
    let mut q = vec![3.1, 0.0, 0.0, -1.5, 0.0, 1.5, -3.1];
    assert_eq!(guard.check(&q, 0.01), Ok(()));
    // Joint 1 crosses +π and is reported in (−π, π]; joint 7 by a multi-turn count.
    q[0] = 3.13 - TAU;
    q[6] = -3.1 + 3.0 * TAU;
    assert_eq!(guard.check(&q, 0.01), Ok(()));
    // 0.5 rad in 10 ms is beyond joint 1's 2.175 rad/s, however it is wrapped.
    q[0] += 0.5 + TAU;
    assert_eq!(guard.check(&q, 0.01), Err(Implausible::Jump { joint: 0 }));
    // A bounded joint's 2π step is a jump.
    let mut bounded = MeasurementGuard::new(
        Chain::panda().limits().clone(),
        MeasurementGuardSettings::default(),
    );
    let mut q = vec![0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.1];
    assert_eq!(bounded.check(&q, 0.01), Ok(()));
    q[2] = TAU - 0.1;
    assert!(bounded.check(&q, 0.01).is_err());
}

/// The commands of `cycles` closed-loop cycles of the default scenario with the continuous
/// Panda, the continuous joints' readings shifted by `wrap(cycle)` turns of 2π.
fn commands(cycles: usize, wrap: impl Fn(usize) -> f64) -> Vec<f64> {
    let mut config = ScenarioConfig::default();
    config.robot.urdf = Some(continuous_urdf());
    let setup = ExperimentSetup::new(&config).unwrap();
    let problem =
        PpfcProblem::new(setup.chain.clone(), setup.path.clone(), config.controller).unwrap();
    // Solves bounded by iterations only, so that both runs solve alike under any load.
    let mut settings = config.controller_settings().unwrap();
    settings.solver = settings.solver.with_time_limit(None);
    let mut controller = PpfcController::new(
        problem,
        AnySolver::new(config.solver_kind().unwrap()),
        Box::new(config.layer_height),
        settings,
    )
    .unwrap();
    let dt = config.controller.dt;
    let mut robot = SimulatedRobot::new(config.plant, &setup.start, dt).unwrap();
    let mut sensor = DistanceSensor::new(&config.sensor).unwrap();
    let chain = &setup.chain;
    let mut kinematics = chain.workspace();
    let mut q = vec![0.0; chain.dof()];
    let mut sent = Vec::new();
    for cycle in 0..cycles {
        robot.measure(&mut q);
        for j in [0, 6] {
            q[j] += TAU * wrap(cycle);
        }
        chain.update(robot.positions(), &mut kinematics).unwrap();
        let reading = sensor.measure(
            &setup.surface,
            kinematics.position(),
            &kinematics.tool_axis(),
        );
        let report = controller.step(&q, reading).unwrap();
        assert_eq!(report.implausible, None, "cycle {cycle}");
        assert!(!report.fallback, "cycle {cycle}");
        sent.extend_from_slice(controller.command());
        robot.advance(controller.command(), dt);
    }
    // Block (a) ran through the receding-horizon runner once per cycle.
    let statistics = controller.statistics();
    assert_eq!((statistics.cycles, statistics.fallbacks), (cycles, 0));
    sent
}

#[test]
fn the_controller_sees_no_jump_and_no_velocity_in_a_wrap() {
    // The reported representative changes every cycle (−1, 0, +1 turns): the commands are those
    // of the unwrapped readings, to the rounding of an angle near 2π.
    let cycles = 150;
    let plain = commands(cycles, |_| 0.0);
    let wrapped = commands(cycles, |cycle| (cycle % 3) as f64 - 1.0);
    let largest = plain.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(largest > 1e-3, "the arm did not move: {largest}");
    for (cycle, (a, b)) in plain.chunks(7).zip(wrapped.chunks(7)).enumerate() {
        for (j, (a, b)) in a.iter().zip(b).enumerate() {
            assert!(
                (a - b).abs() <= 1e-9,
                "cycle {cycle}, joint {j}: {a} vs {b}"
            );
        }
    }
}
