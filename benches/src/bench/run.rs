//! A whole benchmark run.

use std::collections::BTreeMap;

use crate::bench::{
    machine_description, mean_cost_gaps, solve_states, BenchError, BenchOptions, BenchRecord,
    BenchReport, HorizonCase, TimeSummary,
};

/// Analytic cost + gradient evaluations timed per state for `eval_time_us`.
const EVALUATION_REPEATS: usize = 50;

/// Runs the benchmark `options` describes, per horizon:
///
/// 1. records the closed loop of the scenario at that horizon with PG-SQP
///    ([`BenchOptions::record_at`]) and picks `options.states`
///    states spread over it, each with the controller's warm start ([`HorizonCase::new`]);
/// 2. times one analytic cost + gradient evaluation;
/// 3. per solver and gradient, solves every state through Algorithm 2 ([`solve_states`]);
/// 4. computes each configuration's cost gap to the best cost found on each state
///    ([`mean_cost_gaps`], shift k_a·h_p, with a terminal weight k_a·(h_p − 1 + w_N)).
///
/// `progress` receives a line per step. Nothing is asserted about the times.
///
/// # Errors
/// Invalid options, an invalid scenario, a recording of fewer than two cycles, set-up errors.
pub fn run_bench(
    options: &BenchOptions,
    progress: &mut dyn FnMut(&str),
) -> Result<BenchReport, BenchError> {
    options.validate()?;
    let mut eval_time_us = BTreeMap::new();
    let mut records = Vec::new();
    for &horizon in &options.horizons {
        progress(&format!(
            "h_p {horizon}: recording the closed loop with pg-sqp"
        ));
        let recording = options.record_at(horizon)?;
        let cycles = recording.snapshots().len();
        let states = recording.select(options.states);
        let ending = match (recording.completed(), recording.stop_reason()) {
            (true, _) => "path completed".to_owned(),
            (false, Some(reason)) => format!("path not completed: stopped by {}", reason.name()),
            (false, None) => "path not completed".to_owned(),
        };
        let cone = recording
            .parameters()
            .tilt_cone_deg
            .map_or(String::new(), |angle| {
                format!(", tool-tilt cone α_max = {angle}°")
            });
        progress(&format!(
            "h_p {horizon}: recorded {cycles} cycles ({ending}{cone}); benchmarking {} states",
            states.len()
        ));
        let (settings, loop_settings) = options.solver_settings(&recording);
        let mut case = HorizonCase::new(&recording, &states)?;
        // The constant that makes the cost a sum of squares: k_a Σ w_s (k_a h_p at w_N = 1).
        let shift = -mpc_core::GaussNewton::cost_offset(case.problem());
        let mut gradient = vec![0.0; case.problem().horizon() * case.problem().dof()];
        let mut total = 0.0;
        for i in 0..case.len() {
            total += case.time_evaluation(&recording, i, EVALUATION_REPEATS, &mut gradient)?;
        }
        eval_time_us.insert(horizon, total / case.len() as f64);

        let mut costs = Vec::new();
        let mut pending = Vec::new();
        for &solver in &options.solvers {
            for &gradient in &options.gradients {
                progress(&format!("h_p {horizon}: {solver} on {gradient} gradients"));
                let outcomes = solve_states(
                    &recording,
                    &mut case,
                    solver,
                    gradient,
                    &settings,
                    &loop_settings,
                )?;
                let times: Vec<f64> = outcomes.iter().map(|o| o.time_us).collect();
                let solves = outcomes.len();
                pending.push(BenchRecord {
                    solver,
                    horizon,
                    gradient,
                    solves,
                    solve_time_us: TimeSummary::of(&times),
                    iterations_mean: outcomes.iter().map(|o| o.iterations as f64).sum::<f64>()
                        / solves as f64,
                    cost_gap: f64::NAN,
                    max_violation: outcomes.iter().map(|o| o.violation).fold(0.0, f64::max),
                    converged: outcomes.iter().filter(|o| o.converged).count(),
                    passes_mean: outcomes.iter().map(|o| o.passes as f64).sum::<f64>()
                        / solves as f64,
                    preparation_time_us: {
                        let preparations: Vec<f64> =
                            outcomes.iter().filter_map(|o| o.preparation_us).collect();
                        (!preparations.is_empty()).then(|| TimeSummary::of(&preparations))
                    },
                });
                costs.push(outcomes.iter().map(|o| o.cost).collect());
            }
        }
        let gaps = mean_cost_gaps(&costs, shift);
        for (mut record, gap) in pending.into_iter().zip(gaps) {
            record.cost_gap = gap;
            records.push(record);
        }
    }
    Ok(BenchReport {
        machine: machine_description(),
        eval_time_us,
        records,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bench::{BenchSolver, GradientKind};

    #[test]
    fn a_tiny_run_reports_every_configuration() {
        let options = BenchOptions {
            horizons: vec![4, 8],
            states: 2,
            cycles: Some(12),
            ..BenchOptions::default()
        };
        let mut lines = Vec::new();
        let report = run_bench(&options, &mut |line| lines.push(line.to_owned())).unwrap();
        assert!(lines[0].contains("h_p 4: recording"), "{lines:?}");
        let configurations = BenchSolver::ALL.len() * GradientKind::ALL.len();
        assert_eq!(report.records.len(), 2 * configurations);
        assert_eq!(
            report.eval_time_us.keys().copied().collect::<Vec<_>>(),
            [4, 8]
        );
        for record in &report.records {
            assert_eq!(record.solves, 2);
            assert!(record.cost_gap >= 0.0, "{record:?}");
            assert!(record.solve_time_us.mean > 0.0);
        }
        // Some configuration found the best cost on every state.
        for horizon in [4, 8] {
            let best = report
                .records
                .iter()
                .filter(|r| r.horizon == horizon)
                .map(|r| r.cost_gap)
                .fold(f64::INFINITY, f64::min);
            assert!(best < 1e-6, "h_p {horizon}: smallest gap {best}");
        }
        let json: serde_json::Value = serde_json::from_str(&report.to_json().unwrap()).unwrap();
        assert_eq!(
            json["records"].as_array().unwrap().len(),
            2 * configurations
        );
    }

    #[test]
    fn bad_options_are_errors_before_any_work() {
        let options = BenchOptions {
            states: 0,
            ..BenchOptions::default()
        };
        let error = run_bench(&options, &mut |_| {}).unwrap_err();
        assert!(error.to_string().contains("states"), "{error}");
    }
}
