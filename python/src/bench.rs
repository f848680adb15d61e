//! The bench (`ppfc bench`) from Python: solvers × horizons × gradients on states recorded
//! along the closed-loop experiment, its JSON report as a dict.

use std::path::PathBuf;
use std::str::FromStr;

use mpc_benches::bench::{run_bench, BenchOptions, BenchSolver, GradientKind};
use pyo3::prelude::*;

use crate::errors::{self, bench_error, invalid};
use crate::limits::count;

/// Runs the bench and returns its JSON report (the `--json` file of `ppfc bench`) as a dict.
/// `solvers` and `gradients` name the bench's rows (`None`: all of them), `config` is a scenario
/// TOML file; `progress` (a callable or `None`) receives a line per step. Nothing is asserted
/// about the times; quote them as ratios measured in the same run (a record's
/// `solve_time_us["mean"]` over `eval_time_us[str(horizon)]`, one cost + gradient evaluation).
#[pyfunction]
#[pyo3(signature = (horizons=vec![4, 8, 16, 32], solvers=None, gradients=None, states=50, *, cycles=None, seed=None, config=None, time_limit_ms=1000.0, progress=None))]
#[allow(clippy::too_many_arguments)]
pub fn bench<'py>(
    py: Python<'py>,
    horizons: Vec<i64>,
    solvers: Option<Vec<String>>,
    gradients: Option<Vec<String>>,
    states: i64,
    cycles: Option<i64>,
    seed: Option<u64>,
    config: Option<PathBuf>,
    time_limit_ms: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let defaults = BenchOptions::default();
    let solvers = match solvers {
        Some(names) => names
            .iter()
            .map(|n| BenchSolver::from_str(n).map_err(|e| errors::config(e.to_string())))
            .collect::<PyResult<Vec<_>>>()?,
        None => defaults.solvers.clone(),
    };
    let gradients = match gradients {
        Some(names) => names
            .iter()
            .map(|n| GradientKind::from_str(n).map_err(|e| errors::config(e.to_string())))
            .collect::<PyResult<Vec<_>>>()?,
        None => defaults.gradients.clone(),
    };
    let horizons = horizons
        .into_iter()
        .map(|h| count("horizons", h))
        .collect::<PyResult<Vec<_>>>()?;
    let states = count("states", states)?;
    let cycles = cycles.map(|c| count("cycles", c)).transpose()?;
    let options = BenchOptions {
        horizons,
        solvers,
        gradients,
        states,
        json: None,
        config,
        seed,
        cycles,
        time_limit_ms,
        tilt_cone_deg: None,
    };
    let mut raised: Option<PyErr> = None;
    let report = py.allow_threads(|| {
        run_bench(&options, &mut |line| {
            let Some(callback) = &progress else { return };
            if raised.is_some() {
                return;
            }
            Python::with_gil(|py| {
                if let Err(e) = callback.bind(py).call1((line,)) {
                    raised = Some(e);
                }
            });
        })
    });
    let report = report.map_err(bench_error)?;
    if let Some(error) = raised {
        return Err(error);
    }
    let text = serde_json::to_string(&report).map_err(|e| invalid("bench report", e))?;
    py.import("json")?.call_method1("loads", (text,))
}
