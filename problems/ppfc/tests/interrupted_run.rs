//! A run whose progress callback asks to stop (an interrupted program) ends at that cycle.

use std::ops::ControlFlow;

use ppfc::experiment::RasterConfig;
use ppfc::{run_scenario_until, ClosedLoopLog, ScenarioConfig};

#[test]
fn a_progress_that_breaks_ends_the_run_at_that_cycle() {
    let defaults = ScenarioConfig::default();
    let config = ScenarioConfig {
        raster: RasterConfig {
            axial_length: 0.004,
            arc_width: 0.001,
            ..defaults.raster
        },
        ..defaults
    };
    let mut calls = 0;
    let interrupted = run_scenario_until(
        &config,
        &mut |_| {
            calls += 1;
            if calls == 5 {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        },
        ClosedLoopLog::default(),
    )
    .unwrap();
    assert!(interrupted.is_none());
    assert_eq!(calls, 5, "no cycle runs after the break");

    let mut calls = 0;
    let completed = run_scenario_until(
        &config,
        &mut |_| {
            calls += 1;
            ControlFlow::Continue(())
        },
        ClosedLoopLog::default(),
    )
    .unwrap()
    .expect("a run that is not interrupted has an outcome");
    assert!(completed.log.completed);
    assert_eq!(calls, completed.log.cycles.len());
}
