//! Fuzz campaign over the last stages before the robot: `LimitStage::apply` on adversarial
//! joint positions and requests, and `PpfcController::step` on adversarial measurement
//! sequences, for the embedded and the URDF-loaded Panda, solved to convergence and by real-time
//! iterations (with the preparation after each command). Every command must be finite and within
//! the velocity, acceleration and jerk limits.
//!
//! Seeded; the case count comes from `PPFC_FUZZ_CASES` (defaults 256 and 24 here). The campaign:
//! `PPFC_FUZZ_CASES=1000000 cargo test --release --workspace fuzz_`.

use mpc_kinematics::{
    Chain, JointLimits, PANDA_BASE_LINK, PANDA_READY, PANDA_TIP_LINK, PANDA_URDF,
};
use ppfc::LimitStage;
use proptest::prelude::*;

#[path = "support/fuzz_config.rs"]
mod fuzz_support;
#[path = "support/straight_controller.rs"]
mod straight;
use fuzz_support::fuzz_config;
use mpc_solvers::{PgSqp, RealTimeIteration};
use ppfc::ControllerSettings;
use straight::{straight_controller, straight_controller_with};

fn chains() -> [Chain; 2] {
    [
        Chain::panda(),
        Chain::from_urdf_str(PANDA_URDF, PANDA_BASE_LINK, PANDA_TIP_LINK).unwrap(),
    ]
}

/// A value for one joint reading or request: ordinary, huge, beyond the range, non-finite.
fn adversarial(scale: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -scale..scale,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-1e300),
        1 => -1e10f64..1e10,
    ]
}

/// Checks one command against the full limits given the previous two commands, returning its
/// acceleration.
fn within_limits(
    limits: &JointLimits,
    command: &[f64],
    previous: &[f64],
    previous_acceleration: &[f64],
    dt: f64,
) -> Result<Vec<f64>, TestCaseError> {
    let mut accelerations = Vec::with_capacity(command.len());
    for j in 0..command.len() {
        let c = command[j];
        prop_assert!(c.is_finite(), "joint {}: {}", j, c);
        prop_assert!(
            c.abs() <= limits.velocity_max[j] * (1.0 + 1e-12),
            "joint {} speed {}",
            j,
            c
        );
        let a = (c - previous[j]) / dt;
        prop_assert!(
            a.abs() <= limits.acceleration_max[j] * (1.0 + 1e-9) + 1e-9,
            "joint {} acceleration {}",
            j,
            a
        );
        let jerk = (a - previous_acceleration[j]) / dt;
        prop_assert!(
            jerk.abs() <= limits.jerk_max[j] * (1.0 + 1e-9) + 1e-6,
            "joint {} jerk {}",
            j,
            jerk
        );
        accelerations.push(a);
    }
    Ok(accelerations)
}

proptest! {
    #![proptest_config(fuzz_config(256))]

    #[test]
    fn fuzz_limit_stage_apply(
        steps in prop::collection::vec(
            (prop::collection::vec(adversarial(4.0), 7), prop::collection::vec(adversarial(5.0), 7)),
            1..40,
        ),
        margin in 0.5f64..=1.0,
        delay in 0.0f64..2.0,
    ) {
        // The stage of either Panda enforces the Panda's published limits (the URDF-loaded one
        // gets them as a known robot, or would be checked against its own).
        let limits = Chain::panda().limits().clone();
        let mut stage = LimitStage::new(limits.clone(), margin)
            .unwrap()
            .with_response_delay(delay, 0.01)
            .unwrap();
        let dt = 0.01;
        let (mut previous, mut previous_acceleration) = (vec![0.0; 7], vec![0.0; 7]);
        for (q, request) in steps {
            let mut command = request.clone();
            stage.apply(&q, dt, &mut command).unwrap();
            previous_acceleration =
                within_limits(&limits, &command, &previous, &previous_acceleration, dt)?;
            previous = command;
        }
    }
}

/// One adversarial measurement: a small move from the ready pose, or a glitch in one joint.
fn measurement() -> impl Strategy<Value = (Vec<f64>, Option<(usize, f64)>, Option<f64>)> {
    (
        prop::collection::vec(-0.02f64..0.02, 7),
        prop::option::weighted(0.3, (0usize..7, adversarial(10.0))),
        prop_oneof![
            Just(None),
            (-0.01f64..0.01).prop_map(Some),
            Just(Some(f64::NAN)),
            Just(Some(1e300))
        ],
    )
}

proptest! {
    #![proptest_config(fuzz_config(24))]

    #[test]
    fn fuzz_controller_step(
        sequence in prop::collection::vec(measurement(), 1..12),
        urdf in any::<bool>(),
    ) {
        let chain = chains()[usize::from(urdf)].clone();
        let limits = Chain::panda().limits().clone();
        let mut c = straight_controller(chain, 12, 3);
        let dt = c.problem().parameters().dt;
        let (mut previous, mut previous_acceleration) = (vec![0.0; 7], vec![0.0; 7]);
        for (offsets, glitch, reading) in sequence {
            let mut q: Vec<f64> = PANDA_READY.iter().zip(&offsets).map(|(a, b)| a + b).collect();
            if let Some((joint, value)) = glitch {
                q[joint] = value;
            }
            c.step(&q, reading).unwrap();
            let command = c.command().to_vec();
            previous_acceleration =
                within_limits(&limits, &command, &previous, &previous_acceleration, dt)?;
            previous = command;
        }
    }
}

proptest! {
    #![proptest_config(fuzz_config(24))]

    #[test]
    fn fuzz_controller_step_rti(
        sequence in prop::collection::vec(measurement(), 1..12),
        urdf in any::<bool>(),
    ) {
        let chain = chains()[usize::from(urdf)].clone();
        let limits = Chain::panda().limits().clone();
        let settings = ControllerSettings {
            real_time_iteration: true,
            ..ControllerSettings::default()
        };
        let mut c = straight_controller_with(chain, 12, 3, RealTimeIteration::new(PgSqp::new()), settings);
        let dt = c.problem().parameters().dt;
        let (mut previous, mut previous_acceleration) = (vec![0.0; 7], vec![0.0; 7]);
        for (offsets, glitch, reading) in sequence {
            let mut q: Vec<f64> = PANDA_READY.iter().zip(&offsets).map(|(a, b)| a + b).collect();
            if let Some((joint, value)) = glitch {
                q[joint] = value;
            }
            let report = c.step(&q, reading).unwrap();
            let command = c.command().to_vec();
            previous_acceleration =
                within_limits(&limits, &command, &previous, &previous_acceleration, dt)?;
            previous = command;
            // A refused reading brakes; only a cycle that solved is followed by a preparation.
            prop_assert_eq!(c.prepare_next().is_some(), report.implausible.is_none());
        }
    }
}
