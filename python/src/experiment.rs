//! The simulated Section V experiment from Python: run a scenario, get Table II's summary as a
//! dict, the per-cycle log and the figures' series as numpy arrays, and the run's files.

use std::ops::ControlFlow;
use std::path::PathBuf;

use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use ppfc::{
    events_csv, log_csv, run_scenario_until, table_one, table_two, write_plots, ClosedLoopLog,
    PlotSeries, RobotChain, ScenarioConfig, ScenarioOutcome, Summary,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{invalid, ppfc_error};
use crate::scenario::PyScenario;

/// Rows of 3-vectors as an (n, 3) array.
pub fn vectors3<'py>(py: Python<'py>, rows: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), 3), |(r, c)| rows[r][c]).into_pyarray(py)
}

/// `rows` × `cols` values, row-major (`flat` has `rows · cols` entries), as a 2-D array.
pub fn matrix<'py>(
    py: Python<'py>,
    flat: &[f64],
    rows: usize,
    cols: usize,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows, cols), |(r, c)| flat[r * cols + c]).into_pyarray(py)
}

/// A finished run of the simulated experiment.
#[pyclass(name = "Experiment", module = "ppfc_rs._native", frozen)]
pub struct Experiment {
    outcome: ScenarioOutcome,
    config: ScenarioConfig,
    summary: Summary,
}

#[pymethods]
impl Experiment {
    /// Table II-style results and the run's statistics, as `summary.json` holds them (errors in
    /// mm and degrees, times in µs).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let text = serde_json::to_string(&self.summary).map_err(|e| invalid("summary", e))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The per-cycle log (one entry per control cycle, SI units, base frame): `time` (s),
    /// `tool_position`, `tool_axis`, `true_position` ((n, 3), m / unit), `true_layer_height`,
    /// `measured_layer_height` (m; NaN without surface in range / on a dropout), `penetration`,
    /// `lateral_distance` (m), `tracked_segment`, `arc_length` (m), `solve_time_us`,
    /// `preparation_time_us`, `cycle_time_us`, `outer_iterations`, `iterations`, `normal_speed`
    /// (m/s), the flags `converged`, `fallback`, `limited`, `braking`, `implausible`, and
    /// `joint_positions`, `joint_commands` ((n, dof), rad and rad/s). Built on each access:
    /// keep a reference rather than reading the property in a loop.
    #[getter]
    fn log<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let log = &self.outcome.log;
        let cycles = &log.cycles;
        let d = PyDict::new(py);
        let floats =
            |f: &dyn Fn(&ppfc::CycleRecord) -> f64| -> Vec<f64> { cycles.iter().map(f).collect() };
        let flags = |f: &dyn Fn(&ppfc::CycleRecord) -> bool| -> Vec<bool> {
            cycles.iter().map(f).collect()
        };
        let counts = |f: &dyn Fn(&ppfc::CycleRecord) -> usize| -> Vec<i64> {
            cycles.iter().map(|c| f(c) as i64).collect()
        };
        let points = |f: &dyn Fn(&ppfc::CycleRecord) -> Vector3<f64>| -> Vec<Vector3<f64>> {
            cycles.iter().map(f).collect()
        };
        d.set_item("time", PyArray1::from_vec(py, floats(&|c| c.time)))?;
        d.set_item("tool_position", vectors3(py, &points(&|c| c.tool_position)))?;
        d.set_item("tool_axis", vectors3(py, &points(&|c| c.tool_axis)))?;
        d.set_item("true_position", vectors3(py, &points(&|c| c.true_position)))?;
        d.set_item(
            "true_layer_height",
            PyArray1::from_vec(py, floats(&|c| c.true_layer_height.unwrap_or(f64::NAN))),
        )?;
        d.set_item(
            "measured_layer_height",
            PyArray1::from_vec(py, floats(&|c| c.measured_layer_height.unwrap_or(f64::NAN))),
        )?;
        d.set_item(
            "penetration",
            PyArray1::from_vec(py, floats(&|c| c.penetration)),
        )?;
        d.set_item(
            "lateral_distance",
            PyArray1::from_vec(py, floats(&|c| c.lateral_distance)),
        )?;
        d.set_item(
            "tracked_segment",
            PyArray1::from_vec(py, counts(&|c| c.tracked_segment)),
        )?;
        d.set_item(
            "arc_length",
            PyArray1::from_vec(py, floats(&|c| c.arc_length)),
        )?;
        d.set_item(
            "solve_time_us",
            PyArray1::from_vec(py, floats(&|c| c.solve_time_us)),
        )?;
        d.set_item(
            "preparation_time_us",
            PyArray1::from_vec(py, floats(&|c| c.preparation_time_us)),
        )?;
        d.set_item(
            "cycle_time_us",
            PyArray1::from_vec(py, floats(&|c| c.cycle_time_us)),
        )?;
        d.set_item(
            "outer_iterations",
            PyArray1::from_vec(py, counts(&|c| c.outer_iterations)),
        )?;
        d.set_item(
            "iterations",
            PyArray1::from_vec(py, counts(&|c| c.iterations)),
        )?;
        d.set_item(
            "normal_speed",
            PyArray1::from_vec(py, floats(&|c| c.normal_speed)),
        )?;
        d.set_item("converged", PyArray1::from_vec(py, flags(&|c| c.converged)))?;
        d.set_item("fallback", PyArray1::from_vec(py, flags(&|c| c.fallback)))?;
        d.set_item("limited", PyArray1::from_vec(py, flags(&|c| c.limited)))?;
        d.set_item("braking", PyArray1::from_vec(py, flags(&|c| c.braking)))?;
        d.set_item(
            "implausible",
            PyArray1::from_vec(py, flags(&|c| c.implausible)),
        )?;
        let n = cycles.len();
        d.set_item(
            "joint_positions",
            matrix(py, &log.joint_positions, n, log.dof),
        )?;
        d.set_item(
            "joint_commands",
            matrix(py, &log.joint_commands, n, log.dof),
        )?;
        Ok(d)
    }

    /// The series of the paper's figures, per cycle: `position_error` (m, Fig. 6's {P, P_r}),
    /// `angle_error` (rad) and `desired_normal` ((n, 3), N_d of Fig. 7 at the measured tool
    /// position), `registered_path` ((k, 3), P_r: the desired path moved by the ICP
    /// registration), `path_points` and `path_normals` ((k, 3), the path given to the
    /// controller).
    #[getter]
    fn figures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let metrics = &self.outcome.metrics;
        let d = PyDict::new(py);
        d.set_item(
            "position_error",
            PyArray1::from_slice(py, &metrics.position_errors),
        )?;
        d.set_item(
            "angle_error",
            PyArray1::from_slice(py, &metrics.angle_errors),
        )?;
        d.set_item("desired_normal", vectors3(py, &metrics.desired_normals))?;
        d.set_item(
            "registered_path",
            vectors3(py, metrics.registered_path.points()),
        )?;
        d.set_item("path_points", vectors3(py, self.outcome.path.points()))?;
        d.set_item("path_normals", vectors3(py, self.outcome.path.normals()))?;
        Ok(d)
    }

    /// Table II (positioning, angular and layer-height errors, solve times) as text.
    #[getter]
    fn table_two(&self) -> String {
        table_two(&self.summary)
    }

    /// Table I (the control parameters) as text.
    #[getter]
    fn table_one(&self) -> String {
        table_one(&self.config.controller, &self.config.layer_height)
    }

    /// The first events of each kind as CSV (cycle, time, event, detail).
    #[getter]
    fn events_csv(&self) -> String {
        events_csv(&self.outcome.log)
    }

    /// Wall time of the run (s).
    #[getter]
    fn wall_time(&self) -> f64 {
        self.outcome.wall_time
    }

    /// Writes the files `ppfc simulate` writes into the directory `out` (created if missing):
    /// summary.json, log.csv, events.csv, config.toml, path.csv and the SVG plots.
    fn write(&self, out: PathBuf) -> PyResult<()> {
        std::fs::create_dir_all(&out).map_err(|e| {
            invalid(
                "out",
                format!("{}: cannot create the directory: {e}", out.display()),
            )
        })?;
        let write = |name: &str, text: String| {
            let file = out.join(name);
            std::fs::write(&file, text)
                .map_err(|e| invalid("out", format!("cannot write {}: {e}", file.display())))
        };
        let summary =
            serde_json::to_string_pretty(&self.summary).map_err(|e| invalid("summary", e))?;
        write("summary.json", summary)?;
        write("log.csv", log_csv(&self.outcome.log))?;
        write("events.csv", events_csv(&self.outcome.log))?;
        write("config.toml", self.config.to_toml_string())?;
        write("path.csv", self.outcome.path.to_csv_string())?;
        let series =
            PlotSeries::from_outcome(&self.outcome, self.config.layer_height.desired_height);
        write_plots(&out, &self.outcome.log, &series).map_err(ppfc_error)
    }

    fn __repr__(&self) -> String {
        format!(
            "Experiment(cycles={}, completed={}, solver={:?}, wall_time={:.1} s)",
            self.outcome.log.cycles.len(),
            self.outcome.log.completed,
            self.outcome.solver,
            self.outcome.wall_time
        )
    }
}

/// Runs the simulated experiment of `scenario`, calling `progress(fraction)` (a Python callable
/// or `None`) as the path is printed, at most every 0.5 % of it; the interpreter's other threads
/// run meanwhile. Every 0.5 % the run also checks for a signal (Ctrl-C): a `KeyboardInterrupt`
/// ends it there and is raised; so is an exception raised by `progress`.
#[pyfunction]
#[pyo3(signature = (scenario, progress=None))]
pub fn run_experiment(
    py: Python<'_>,
    scenario: &PyScenario,
    progress: Option<Py<PyAny>>,
) -> PyResult<Experiment> {
    let mut config = scenario.config.clone();
    let (_, robot) = RobotChain::load(&config.robot).map_err(ppfc_error)?;
    if config.robot.urdf.is_some() {
        config.robot.base_link = Some(robot.base_link.clone());
        config.robot.tip_link = Some(robot.tip_link.clone());
    }
    let mut reported = -1.0;
    let mut raised: Option<PyErr> = None;
    let outcome = py.allow_threads(|| {
        run_scenario_until(
            &config,
            &mut |fraction| {
                if fraction - reported < 0.005 && fraction < 1.0 {
                    return ControlFlow::Continue(());
                }
                reported = fraction;
                Python::with_gil(|py| {
                    let called = match &progress {
                        Some(callback) => callback
                            .bind(py)
                            .call1((fraction.clamp(0.0, 1.0),))
                            .map(|_| ()),
                        None => Ok(()),
                    };
                    match called.and_then(|()| py.check_signals()) {
                        Ok(()) => ControlFlow::Continue(()),
                        Err(e) => {
                            raised = Some(e);
                            ControlFlow::Break(())
                        }
                    }
                })
            },
            ClosedLoopLog::default(),
        )
    });
    if let Some(error) = raised {
        return Err(error);
    }
    let Some(outcome) = outcome.map_err(ppfc_error)? else {
        return Err(invalid("run_experiment", "the run was interrupted"));
    };
    let summary = Summary::new(&outcome, &config).with_robot(robot);
    Ok(Experiment {
        outcome,
        config,
        summary,
    })
}
