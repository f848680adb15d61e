//! A PPFC controller on a short straight path under the Panda's ready-pose tool, for tests of the
//! control scheme.

use std::sync::Arc;

use mpc_core::Solver;
use mpc_kinematics::{Chain, PANDA_READY};
use mpc_solvers::PgSqp;
use nalgebra::{Isometry3, Vector3};
use ppfc::{
    ControllerSettings, DesiredPath, LayerHeightController, PpfcController, PpfcParameters,
    PpfcProblem,
};

/// `chain` with a 0.1 m tool, following `points` points 0.25 mm apart along x from the ready
/// pose's tool tip (normals along its axis), at horizon `horizon`, solved by PG-SQP.
pub fn straight_controller(chain: Chain, points: usize, horizon: usize) -> PpfcController<PgSqp> {
    straight_controller_with(
        chain,
        points,
        horizon,
        PgSqp::default(),
        ControllerSettings::default(),
    )
}

/// [`straight_controller`] with `solver` and `settings`.
pub fn straight_controller_with<S: Solver>(
    chain: Chain,
    points: usize,
    horizon: usize,
    solver: S,
    settings: ControllerSettings,
) -> PpfcController<S> {
    let chain = chain.with_tool(Isometry3::translation(0.0, 0.0, 0.1));
    let mut ws = chain.workspace();
    chain.update(&PANDA_READY, &mut ws).unwrap();
    let start = *ws.position();
    let axis = ws.tool_axis();
    let positions = (0..points)
        .map(|i| start + Vector3::new(i as f64 * 0.25e-3, 0.0, 0.0))
        .collect();
    let path = DesiredPath::new(positions, vec![axis; points]).unwrap();
    let parameters = PpfcParameters {
        horizon,
        ..PpfcParameters::default()
    };
    let problem = PpfcProblem::new(chain, Arc::new(path), parameters).unwrap();
    PpfcController::new(
        problem,
        solver,
        Box::new(LayerHeightController::default()),
        settings,
    )
    .unwrap()
}
