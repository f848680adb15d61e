//! The benchmark report: what was measured, as a table and as JSON.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::bench::{BenchError, BenchSolver, GradientKind, TimeSummary};

/// The measurements of one (solver, horizon, gradient) configuration over the benchmark's states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchRecord {
    /// The solver.
    pub solver: BenchSolver,
    /// The horizon h_p.
    pub horizon: usize,
    /// The gradient the solver used.
    pub gradient: GradientKind,
    /// Number of timed solves (one per state).
    pub solves: usize,
    /// Wall time of one OCP solve, Algorithm 2 loop included (µs); for real-time iterations
    /// (`rti`), the feedback phase's.
    pub solve_time_us: TimeSummary,
    /// For real-time iterations (`rti`), the preparation phase's wall time (µs); absent from the
    /// JSON for the other solvers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preparation_time_us: Option<TimeSummary>,
    /// Solver iterations per solve, summed over the loop's inner solves, averaged over the states.
    pub iterations_mean: f64,
    /// Mean relative gap of the cost (shifted by k_a·h_p, k_a·(h_p − 1 + w_N) with a terminal
    /// weight) to the best cost any configuration of
    /// the run found on the same state ([`crate::bench::mean_cost_gaps`]).
    pub cost_gap: f64,
    /// Largest constraint violation over the states (rad, rad/s, rad/s²; the tilt-cone rows in
    /// cosine units).
    pub max_violation: f64,
    /// Solves whose returned inner solve converged. Shown in the table; not part of the JSON,
    /// whose shape is fixed.
    #[serde(skip)]
    pub converged: usize,
    /// Inner solves of Algorithm 2 per OCP solve (its passes), averaged over the states. Shown
    /// in the table; not part of the JSON.
    #[serde(skip)]
    pub passes_mean: f64,
}

/// A benchmark run: the machine, the cost + gradient evaluation time per horizon and one
/// [`BenchRecord`] per configuration.
///
/// Its JSON is
/// `{"machine": str, "eval_time_us": {"<hp>": µs, …}, "records": [{"solver", "horizon",
/// "gradient", "solves", "solve_time_us": {"mean", "p50", "p99", "max"}, "iterations_mean",
/// "cost_gap", "max_violation"}, …]}`, an `rti` record also with `"preparation_time_us"` as
/// `solve_time_us` (a non-finite number is written as `null`); its
/// [`std::fmt::Display`] is the table [`BenchReport::table`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BenchReport {
    /// CPU model and core count.
    pub machine: String,
    /// Mean wall time of one analytic cost + gradient evaluation per horizon (µs).
    pub eval_time_us: BTreeMap<usize, f64>,
    /// One record per (solver, horizon, gradient).
    pub records: Vec<BenchRecord>,
}

impl BenchReport {
    /// The report as pretty-printed JSON.
    ///
    /// # Errors
    /// [`BenchError::Json`] (does not happen for a report built by [`crate::bench::run_bench`]).
    pub fn to_json(&self) -> Result<String, BenchError> {
        Ok(serde_json::to_string_pretty(self)?)
    }

    /// Writes [`BenchReport::to_json`] to `path`.
    ///
    /// # Errors
    /// [`BenchError::Io`] naming the file.
    pub fn write_json(&self, path: &Path) -> Result<(), BenchError> {
        std::fs::write(path, self.to_json()? + "\n").map_err(|source| BenchError::Io {
            path: path.to_path_buf(),
            source,
        })
    }

    /// The table: one row per record, with each mean solve time also in units of one cost +
    /// gradient evaluation at that horizon.
    pub fn table(&self) -> String {
        crate::bench::table::format(self)
    }
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.table())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> BenchReport {
        BenchReport {
            machine: "Test CPU (2 cores)".into(),
            eval_time_us: BTreeMap::from([(4, 1.5), (16, 6.0)]),
            records: vec![BenchRecord {
                solver: BenchSolver::PgSqp,
                horizon: 16,
                gradient: GradientKind::FiniteDifference,
                solves: 3,
                solve_time_us: TimeSummary {
                    mean: 60.0,
                    p50: 50.0,
                    p99: 90.0,
                    max: 90.0,
                },
                iterations_mean: 4.5,
                cost_gap: 1e-9,
                max_violation: 0.0,
                converged: 3,
                passes_mean: 1.5,
                preparation_time_us: None,
            }],
        }
    }

    #[test]
    fn json_has_exactly_the_documented_shape() {
        let json: serde_json::Value = serde_json::from_str(&sample().to_json().unwrap()).unwrap();
        let keys = |v: &serde_json::Value| {
            let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
            k.sort();
            k
        };
        assert_eq!(keys(&json), ["eval_time_us", "machine", "records"]);
        assert_eq!(json["machine"], "Test CPU (2 cores)");
        assert_eq!(keys(&json["eval_time_us"]), ["16", "4"]);
        assert_eq!(json["eval_time_us"]["4"], 1.5);
        let record = &json["records"][0];
        assert_eq!(
            keys(record),
            [
                "cost_gap",
                "gradient",
                "horizon",
                "iterations_mean",
                "max_violation",
                "solve_time_us",
                "solver",
                "solves"
            ]
        );
        assert_eq!(record["solver"], "pg-sqp");
        assert_eq!(record["gradient"], "finite-difference");
        assert_eq!(record["horizon"], 16);
        assert_eq!(record["solves"], 3);
        assert_eq!(
            keys(&record["solve_time_us"]),
            ["max", "mean", "p50", "p99"]
        );
        assert_eq!(record["solve_time_us"]["p99"], 90.0);
        assert_eq!(record["iterations_mean"], 4.5);
        assert_eq!(record["cost_gap"], 1e-9);
        // A real-time iteration record has its preparation phase too.
        let mut report = sample();
        report.records[0].solver = BenchSolver::Rti;
        report.records[0].preparation_time_us = Some(report.records[0].solve_time_us);
        let json: serde_json::Value = serde_json::from_str(&report.to_json().unwrap()).unwrap();
        let record = &json["records"][0];
        assert_eq!(record["solver"], "rti");
        assert_eq!(
            keys(&record["preparation_time_us"]),
            ["max", "mean", "p50", "p99"]
        );
        assert_eq!(keys(record).len(), 9);
    }

    #[test]
    fn json_round_trips_except_the_table_only_fields() {
        let report = sample();
        let back: BenchReport = serde_json::from_str(&report.to_json().unwrap()).unwrap();
        assert_eq!(back.records[0].converged, 0);
        assert_eq!(back.records[0].passes_mean, 0.0);
        let mut expected = report;
        expected.records[0].converged = 0;
        expected.records[0].passes_mean = 0.0;
        assert_eq!(back, expected);
    }

    #[test]
    fn the_table_shows_solves_in_units_of_one_evaluation() {
        let table = sample().table();
        assert!(table.contains("Test CPU (2 cores)"), "{table}");
        assert!(table.contains("pg-sqp"), "{table}");
        // 60 µs at h_p 16, where one evaluation takes 6 µs: 10 evaluations.
        assert!(table.contains("10.0"), "{table}");
    }
}
