//! Property test of one control cycle: from arbitrary joint positions within the limits, any
//! layer-height reading (none, ordinary, huge, non-finite) and random small paths, a step never
//! panics, never commands a non-finite value and keeps the command within the joint limits.

use std::sync::Arc;

use mpc_kinematics::{Chain, PANDA_READY};
use mpc_solvers::PgSqp;
use nalgebra::{Isometry3, Vector3};
use ppfc::{
    ControllerSettings, DesiredPath, LayerHeightController, PpfcController, PpfcParameters,
    PpfcProblem,
};
use proptest::prelude::*;

fn reading() -> impl Strategy<Value = Option<f64>> {
    prop_oneof![
        Just(None),
        (-0.05f64..0.05).prop_map(Some),
        Just(Some(1e300)),
        Just(Some(-1e300)),
        Just(Some(f64::MAX)),
        Just(Some(f64::NAN)),
        Just(Some(f64::INFINITY)),
    ]
}

fn chain() -> Chain {
    Chain::panda().with_tool(Isometry3::translation(0.0, 0.0, 0.1))
}

/// A path of 2–6 points within ±0.1 m of the ready pose's tool, steps up to 5 mm per axis, normals
/// tilted at random around the ready pose's tool axis.
fn path(offset: [f64; 3], steps: &[[f64; 6]]) -> Option<DesiredPath> {
    let chain = chain();
    let mut ws = chain.workspace();
    chain.update(&PANDA_READY, &mut ws).ok()?;
    let mut p = *ws.position() + Vector3::from(offset);
    let axis = ws.tool_axis();
    let mut points = vec![p];
    let mut normals = vec![axis];
    for s in steps {
        p += Vector3::new(s[0], s[1], s[2]);
        points.push(p);
        normals.push(axis + Vector3::new(s[3], s[4], s[5]));
    }
    DesiredPath::new(points, normals).ok()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn a_step_from_any_state_gives_a_finite_command_within_the_limits(
        fractions in prop::array::uniform7(0.0f64..=1.0),
        offset in prop::array::uniform3(-0.1f64..0.1),
        steps in prop::collection::vec(
            (prop::array::uniform3(-5e-3f64..5e-3), prop::array::uniform3(-0.5f64..0.5))
                .prop_map(|(a, b)| [a[0], a[1], a[2], b[0], b[1], b[2]]),
            1..6,
        ),
        horizon in 1usize..=8,
        readings in prop::collection::vec(reading(), 4),
    ) {
        let Some(path) = path(offset, &steps) else { return Ok(()) };
        let chain = chain();
        let limits = chain.limits().clone();
        let parameters = PpfcParameters { horizon, ..PpfcParameters::default() };
        let dt = parameters.dt;
        let Ok(problem) = PpfcProblem::new(chain, Arc::new(path), parameters) else {
            return Ok(());
        };
        let mut controller = PpfcController::new(
            problem,
            PgSqp::new(),
            Box::new(LayerHeightController::default()),
            ControllerSettings::default(),
        )
        .unwrap();
        let mut q: Vec<f64> = fractions
            .iter()
            .enumerate()
            .map(|(j, f)| limits.position_min[j] + f * (limits.position_max[j] - limits.position_min[j]))
            .collect();
        // The first step starts at rest.
        let _ = controller.step(&q, readings[0]);
        for (j, c) in controller.command().iter().enumerate() {
            prop_assert!(c.is_finite());
            prop_assert!(c.abs() <= limits.velocity_max[j]);
            prop_assert!(c.abs() / dt <= limits.acceleration_max[j] + 1e-9);
            let next = q[j] + c * dt;
            prop_assert!(
                next >= limits.position_min[j] - 1e-12 && next <= limits.position_max[j] + 1e-12,
                "joint {j}: {} -> {next}", q[j]
            );
        }
        // Further steps from the state the first left: every limit still holds.
        for reading in &readings[1..] {
            let previous = controller.command().to_vec();
            for (qj, c) in q.iter_mut().zip(&previous) {
                *qj += c * dt;
            }
            let outcome = controller.step(&q, *reading);
            prop_assert!(outcome.is_ok(), "{outcome:?}");
            for (j, c) in controller.command().iter().enumerate() {
                prop_assert!(c.is_finite());
                prop_assert!(c.abs() <= limits.velocity_max[j]);
                prop_assert!((c - previous[j]).abs() / dt <= limits.acceleration_max[j] + 1e-9);
                let next = q[j] + c * dt;
                prop_assert!(
                    next >= limits.position_min[j] - 1e-12 && next <= limits.position_max[j] + 1e-12,
                    "joint {j}: {} -> {next}", q[j]
                );
            }
        }
    }
}
