//! Real-time iterations on the PPFC's OCP: one iteration from the converged solution stays at it
//! (through the prepared Riccati factors), and repeated iterations on fixed data reach the
//! converged solution.

use std::sync::Arc;

use mpc_core::{ModeLoop, ModeLoopSettings, Problem, Solver, SolverSettings};
use mpc_kinematics::{Chain, PANDA_READY};
use mpc_solvers::{FeedbackPath, PgSqp, RealTimeIteration};
use nalgebra::{Isometry3, Vector3};
use ppfc::{DesiredPath, PpfcParameters, PpfcProblem};

/// The PPFC from the ready pose moving at 0.05 rad/s per joint, on a line along y through its
/// tool point, and the converged solution of its OCP (Algorithm 2 with PG-SQP).
fn converged() -> (PpfcProblem, Vec<f64>) {
    let chain = Chain::panda().with_tool(Isometry3::translation(0.0, 0.0, 0.1));
    let mut ws = chain.workspace();
    chain.update(&PANDA_READY, &mut ws).unwrap();
    let start = *ws.position();
    let normal = ws.tool_axis();
    let points = (0..160)
        .map(|k| start + Vector3::y() * (2.5e-4 * k as f64) + Vector3::x() * 1e-3)
        .collect();
    let path = Arc::new(DesiredPath::new(points, vec![normal; 160]).unwrap());
    let mut problem = PpfcProblem::new(chain, path, PpfcParameters::default()).unwrap();
    problem
        .set_state(&PANDA_READY, &[0.05; 7], &[0.0; 7], 0)
        .unwrap();
    let mut mu = vec![0.0; problem.dimension()];
    let mut ws = problem.workspace();
    let settings = SolverSettings::default().with_tolerance(1e-10);
    let report = ModeLoop::new()
        .run(
            &mut problem,
            &mut ws,
            &mut PgSqp::new(),
            &mut mu,
            &settings,
            &ModeLoopSettings::default(),
        )
        .unwrap();
    assert!(report.solve.status.is_converged(), "{report:?}");
    (problem, mu)
}

#[test]
fn one_real_time_iteration_from_the_optimum_stays_at_it() {
    let (problem, optimum) = converged();
    let mut ws = problem.workspace();
    let mut rti = RealTimeIteration::new(PgSqp::new());
    let mut mu = optimum.clone();
    rti.prepare(&problem, &mut ws, &mu).unwrap();
    assert!(rti.is_prepared());
    let report = rti
        .feedback(&problem, &mut ws, &mut mu, &SolverSettings::default())
        .unwrap();
    assert_eq!(rti.last_path(), Some(FeedbackPath::Prepared));
    assert!(report.status.is_converged(), "{report:?}");
    let moved = mu
        .iter()
        .zip(&optimum)
        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    let scale = optimum.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(
        moved <= 1e-8 * scale.max(1.0),
        "moved {moved} (scale {scale})"
    );
}

#[test]
fn repeated_real_time_iterations_on_fixed_data_reach_the_optimum() {
    let (problem, optimum) = converged();
    let mut ws = problem.workspace();
    let mut rti = RealTimeIteration::new(PgSqp::new());
    let mut mu = vec![0.0; problem.dimension()];
    let gap = |mu: &[f64]| {
        mu.iter()
            .zip(&optimum)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()))
    };
    let first = gap(&mu);
    for _ in 0..15 {
        rti.solve(&problem, &mut ws, &mut mu, &SolverSettings::default())
            .unwrap();
    }
    assert!(gap(&mu) <= 1e-6 * first, "{} from {first}", gap(&mu));
}

#[test]
fn the_closed_loop_with_real_time_iterations_prints_as_the_converged_one() {
    // The default scenario on a scaled raster (4 mm × 1 mm), converged against RTI.
    let scaled = |solver: &str| {
        let mut config = ppfc::ScenarioConfig::default();
        config.raster = ppfc::experiment::RasterConfig {
            axial_length: 0.004,
            arc_width: 0.001,
            ..config.raster
        };
        config.solver.name = solver.to_owned();
        config
    };
    let converged = ppfc::run_scenario(&scaled("pg-sqp"), &mut |_| {}).unwrap();
    let rti = ppfc::run_scenario(&scaled("rti"), &mut |_| {}).unwrap();
    let (c, r) = (&converged.metrics, &rti.metrics);
    let summary = format!("converged {c:?}\nrti {r:?}");
    assert!(r.path_completed, "{summary}");
    for violation in [
        r.max_violation.joint_position,
        r.max_violation.joint_velocity,
        r.max_violation.joint_acceleration,
        r.max_violation.joint_jerk,
        r.max_violation.surface_penetration,
    ] {
        assert!(violation <= 0.0, "{summary}");
    }
    assert_eq!(r.fallbacks, 0, "{summary}");
    // Table II within 10 % of the converged solver's (measured: within 1 %).
    for (rti, converged) in [
        (r.position_error.rms, c.position_error.rms),
        (r.lateral_error.rms, c.lateral_error.rms),
        (r.angle_error.rms, c.angle_error.rms),
        (r.layer_height_error.rms, c.layer_height_error.rms),
    ] {
        assert!((rti - converged).abs() <= 0.1 * converged, "{summary}");
    }
    // Every solving cycle prepared the next one; the converged run has no preparation.
    let preparation = r.preparation_time.expect("RTI prepares");
    assert!(preparation.mean > 0.0);
    assert!(c.preparation_time.is_none());
    assert!(rti.log.cycles.iter().all(|c| c.iterations <= 1));
}
