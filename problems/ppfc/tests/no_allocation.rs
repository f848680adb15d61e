//! The PPFC's hot paths allocate nothing after setup: cost, gradient, curvature, residuals,
//! modes, state updates, and a whole control cycle with PG-SQP.

use mpc_test_problems::{allocations, CountingAllocator};
use std::sync::Arc;

use mpc_core::{Curvature, DenseMatrix, DiscreteModes, GaussNewton, Problem};
use mpc_kinematics::{Chain, PANDA_READY};
use mpc_solvers::PgSqp;
use nalgebra::{Isometry3, Vector3};
use ppfc::{
    ControllerSettings, DesiredPath, LayerHeightController, PpfcController, PpfcParameters,
    PpfcProblem,
};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn allocations_during(f: impl FnOnce()) -> usize {
    let before = allocations();
    f();
    allocations() - before
}

fn problem() -> PpfcProblem {
    let chain = Chain::panda().with_tool(Isometry3::translation(0.0, 0.0, 0.1));
    let mut ws = chain.workspace();
    chain.update(&PANDA_READY, &mut ws).unwrap();
    let start = *ws.position();
    let normal = ws.tool_axis();
    let points = (0..400)
        .map(|k| {
            let s = 2.5e-4 * k as f64;
            start + Vector3::new(0.002 * (s / 0.01).sin(), s, 0.0)
        })
        .collect();
    let path = Arc::new(DesiredPath::new(points, vec![normal; 400]).unwrap());
    PpfcProblem::new(chain, path, PpfcParameters::default()).unwrap()
}

#[test]
fn evaluations_and_state_updates_do_not_allocate() {
    let mut problem = problem();
    let m = problem.dimension();
    let mut ws = problem.workspace();
    let mu: Vec<f64> = (0..m).map(|i| 0.1 * ((i as f64) * 0.7).sin()).collect();
    let mut gradient = vec![0.0; m];
    let mut hessian = DenseMatrix::zeros(m, m);
    let rows = problem.residual_count();
    let mut residuals = vec![0.0; rows];
    let mut jacobian = DenseMatrix::zeros(rows, m);
    let mut modes = vec![0; problem.mode_count()];
    let q0 = PANDA_READY;
    let count = allocations_during(|| {
        for k in 0..10 {
            problem.set_state(&q0, &[0.01; 7], &[0.1; 7], k).unwrap();
            problem.cost(&mut ws, &mu);
            problem.cost_gradient(&mut ws, &mu, &mut gradient);
            problem.cost_gradient_curvature(&mut ws, &mu, &mut gradient, &mut hessian);
            problem.residuals(&mut ws, &mu, &mut residuals, &mut jacobian);
            problem.modes_for(&mut ws, &mu, &mut modes);
            problem.set_modes(&modes).unwrap();
        }
    });
    assert_eq!(count, 0);
}

#[test]
fn a_control_cycle_with_pg_sqp_does_not_allocate_after_the_first() {
    let problem = problem();
    let mut controller = PpfcController::new(
        problem,
        PgSqp::new(),
        Box::new(LayerHeightController::default()),
        ControllerSettings::default(),
    )
    .unwrap();
    let mut q = PANDA_READY;
    controller.step(&q, Some(0.9e-3)).unwrap();
    let count = allocations_during(|| {
        for _ in 0..20 {
            controller.step(&q, Some(0.9e-3)).unwrap();
            for (q, v) in q.iter_mut().zip(controller.command()) {
                *q += v * 0.01;
            }
        }
    });
    assert_eq!(count, 0);
}

#[test]
fn a_real_time_iteration_cycle_does_not_allocate_after_the_first() {
    let settings = ControllerSettings {
        real_time_iteration: true,
        ..ControllerSettings::default()
    };
    let mut controller = PpfcController::new(
        problem(),
        mpc_solvers::RealTimeIteration::new(PgSqp::new()),
        Box::new(LayerHeightController::default()),
        settings,
    )
    .unwrap();
    let mut q = PANDA_READY;
    for _ in 0..2 {
        controller.step(&q, Some(0.9e-3)).unwrap();
        controller.prepare_next().unwrap();
    }
    let count = allocations_during(|| {
        for _ in 0..20 {
            controller.step(&q, Some(0.9e-3)).unwrap();
            for (q, v) in q.iter_mut().zip(controller.command()) {
                *q += v * 0.01;
            }
            controller.prepare_next().unwrap();
        }
    });
    assert_eq!(count, 0);
    // The feedback went through the prepared factors, not the fallback iteration.
    assert_eq!(
        controller.solver().last_path(),
        Some(mpc_solvers::FeedbackPath::Prepared)
    );
}
