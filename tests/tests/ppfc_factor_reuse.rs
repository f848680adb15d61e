//! PG-SQP's reuse of the Riccati factors (`PgSqpSettings::factor_reuse`) on the PPFC's OCPs of
//! the default closed loop: the same solutions as factoring at every iterate, with fewer
//! factorisations.

use mpc_benches::bench::StateRecording;
use mpc_core::{DiscreteModes, Problem, SolveStatus, Solver};
use mpc_solvers::{PgSqp, PgSqpSettings};
use ppfc::ScenarioConfig;

/// Solves snapshot `index` of `recording` from its warm start, with the segment indices
/// Algorithm 1 assigns to it frozen (one inner solve of Algorithm 2), with PG-SQP at
/// `factor_reuse`; returns µ*, the status and the reused factorisations.
fn solve(
    recording: &StateRecording,
    index: usize,
    factor_reuse: f64,
) -> (Vec<f64>, SolveStatus, usize) {
    let mut problem = recording.problem().unwrap();
    recording.set_state(&mut problem, index).unwrap();
    let mut workspace = problem.workspace();
    let mut mu = recording.snapshots()[index].warm_start.clone();
    let mut modes = vec![0; problem.mode_count()];
    problem.modes_for(&mut workspace, &mu, &mut modes);
    problem.set_modes(&modes).unwrap();
    let mut solver =
        PgSqp::with_settings(PgSqpSettings::default().with_factor_reuse(factor_reuse)).unwrap();
    let report = solver
        .solve(
            &problem,
            &mut workspace,
            &mut mu,
            &recording.controller_settings().solver,
        )
        .unwrap();
    assert!(solver.used_stage_structure());
    (mu, report.status, solver.reused_factorisations())
}

#[test]
fn reusing_the_factors_reaches_the_same_solutions() {
    let recording = StateRecording::record(&ScenarioConfig::default(), Some(60)).unwrap();
    let mut reused_somewhere = 0;
    for index in (1..60).step_by(6) {
        let (fresh, fresh_status, none) = solve(&recording, index, 0.0);
        let (reused, status, reuses) = solve(&recording, index, 0.1);
        assert_eq!(none, 0, "cycle {index}: factor_reuse 0 reused factors");
        assert_eq!(fresh_status, SolveStatus::Converged, "cycle {index}");
        assert_eq!(status, SolveStatus::Converged, "cycle {index}");
        reused_somewhere += reuses;
        let gap = reused
            .iter()
            .zip(&fresh)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(
            gap <= 1e-6,
            "cycle {index}: solutions differ by {gap} rad/s²"
        );
    }
    assert!(reused_somewhere > 0, "no solve reused a factorisation");
}
