//! The Fig. 4 controller from Python: a robot (the embedded Panda or a URDF), a desired path
//! (arrays or CSV), the scenario's parameters, and a step per control cycle from the measured
//! joint positions — the call a real robot loop makes.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use mpc_kinematics::Chain;
use mpc_solvers::AnySolver;
use nalgebra::Vector3;
use numpy::PyArray1;
use ppfc::{
    place_tool_from_seeds, start_seeds, DesiredPath, ExperimentSetup, ExternalController,
    PpfcController, PpfcProblem, RobotChain, RobotConfig, ScenarioConfig, StepReport,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::callback::{as_matrix, with_vector};
use crate::errors::{array_error, invalid, path_error, ppfc_error, robot_error};
use crate::experiment::vectors3;
use crate::scenario::PyScenario;

/// A serial robot with its print head: the kinematic chain the PPFC drives (base frame = the
/// chain's base link; the tool frame's z axis is the tool axis n).
#[pyclass(name = "Robot", module = "ppfc_rs._native", frozen)]
pub struct PyRobot {
    pub chain: Chain,
    pub description: RobotChain,
}

impl PyRobot {
    fn build(config: &RobotConfig) -> PyResult<Self> {
        // The `[robot]` section's ranges (tool length, default limits), as a scenario checks them.
        ScenarioConfig {
            robot: config.clone(),
            ..ScenarioConfig::default()
        }
        .validate()
        .map_err(ppfc_error)?;
        let (chain, description) = RobotChain::build(config).map_err(ppfc_error)?;
        Ok(Self { chain, description })
    }
}

/// Two 1-D arrays (a position and a direction).
type VectorPair<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// `q` (any 1-D array-like) as joint positions of a robot with `dof` joints (rad).
fn joints(what: &str, q: &Bound<'_, PyAny>, dof: usize) -> PyResult<Vec<f64>> {
    let q = with_vector(what, q, |q| Ok(q.to_vec()))?;
    if q.len() != dof {
        return Err(invalid(
            what,
            format!("has {} entries, the robot has {dof} joints", q.len()),
        ));
    }
    Ok(q)
}

/// A 3-vector from a Python sequence.
fn vector3(what: &str, v: [f64; 3]) -> PyResult<Vector3<f64>> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::from(v))
    } else {
        Err(invalid(what, format!("must be finite, got {v:?}")))
    }
}

#[pymethods]
impl PyRobot {
    /// The embedded Franka Emika Panda (panda_link0 → panda_link8) with a print head of
    /// `tool_length` (m) along the flange's z axis.
    #[staticmethod]
    #[pyo3(signature = (tool_length=0.1))]
    fn panda(tool_length: f64) -> PyResult<Self> {
        Self::build(&RobotConfig {
            tool_length,
            ..RobotConfig::default()
        })
    }

    /// A robot from a URDF file: the chain from `base_link` to `tip_link` (found in the file when
    /// not given), a print head of `tool_length` (m), and for a robot that publishes no
    /// acceleration or jerk limits the defaults `default_acceleration_max` (rad/s²) and
    /// `default_jerk_max` (rad/s³).
    #[staticmethod]
    #[pyo3(signature = (path, base_link=None, tip_link=None, tool_length=0.1, default_acceleration_max=None, default_jerk_max=None))]
    fn from_urdf(
        path: PathBuf,
        base_link: Option<String>,
        tip_link: Option<String>,
        tool_length: f64,
        default_acceleration_max: Option<f64>,
        default_jerk_max: Option<f64>,
    ) -> PyResult<Self> {
        let defaults = RobotConfig::default();
        Self::build(&RobotConfig {
            urdf: Some(path),
            base_link,
            tip_link,
            tool_length,
            default_acceleration_max: default_acceleration_max
                .unwrap_or(defaults.default_acceleration_max),
            default_jerk_max: default_jerk_max.unwrap_or(defaults.default_jerk_max),
        })
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// The base link (the frame of every position and normal).
    #[getter]
    fn base_link(&self) -> String {
        self.description.base_link.clone()
    }

    /// The tip link the print head is attached to.
    #[getter]
    fn tip_link(&self) -> String {
        self.description.tip_link.clone()
    }

    /// The joint limits: `position_min`, `position_max` (rad), `velocity_max` (rad/s),
    /// `acceleration_max` (rad/s²), `jerk_max` (rad/s³), one entry per joint.
    #[getter]
    fn limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let l = self.chain.limits();
        let d = PyDict::new(py);
        d.set_item("position_min", PyArray1::from_slice(py, &l.position_min))?;
        d.set_item("position_max", PyArray1::from_slice(py, &l.position_max))?;
        d.set_item("velocity_max", PyArray1::from_slice(py, &l.velocity_max))?;
        d.set_item(
            "acceleration_max",
            PyArray1::from_slice(py, &l.acceleration_max),
        )?;
        d.set_item("jerk_max", PyArray1::from_slice(py, &l.jerk_max))?;
        Ok(d)
    }

    /// The nozzle position (m) and the tool axis n (unit) at joint positions `q` (rad).
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<VectorPair<'py>> {
        let q = joints("q", q, self.chain.dof())?;
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(invalid(
                "q",
                format!("entry {i} is {} (joint positions must be finite)", q[i]),
            ));
        }
        let mut ws = self.chain.workspace();
        self.chain.update(&q, &mut ws).map_err(robot_error)?;
        let p = ws.position();
        let n = ws.tool_axis();
        Ok((
            PyArray1::from_slice(py, &[p.x, p.y, p.z]),
            PyArray1::from_slice(py, &[n.x, n.y, n.z]),
        ))
    }

    /// Joint positions (rad) that put the nozzle at `position` (m) with the tool axis along
    /// `normal`, within the joint limits (inverse kinematics from the robot's start seeds).
    fn place_tool<'py>(
        &self,
        py: Python<'py>,
        position: [f64; 3],
        normal: [f64; 3],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let p = vector3("position", position)?;
        let n = vector3("normal", normal)?;
        if n.norm() == 0.0 {
            return Err(invalid("normal", "is zero: give the tool axis' direction"));
        }
        let q = place_tool_from_seeds(&self.chain, &start_seeds(&self.chain), &p, &n)
            .map_err(ppfc_error)?;
        Ok(PyArray1::from_vec(py, q))
    }

    fn __repr__(&self) -> String {
        format!("Robot({})", self.description)
    }
}

/// A desired path: points P_d (m) with surface normals n_d (unit), in the robot's base frame.
#[pyclass(name = "Path", module = "ppfc_rs._native", frozen)]
pub struct PyPath {
    pub path: Arc<DesiredPath>,
}

/// An (n, 3) array-like as 3-vectors.
fn rows3(what: &str, value: &Bound<'_, PyAny>) -> PyResult<Vec<Vector3<f64>>> {
    let array = as_matrix(value).map_err(|e| array_error(what, "an (n, 3) float array", &e))?;
    let view = array.as_array();
    if view.ncols() != 3 {
        return Err(invalid(
            what,
            format!("has {} columns, expected 3 (x, y, z)", view.ncols()),
        ));
    }
    Ok(view
        .rows()
        .into_iter()
        .map(|r| Vector3::new(r[0], r[1], r[2]))
        .collect())
}

#[pymethods]
impl PyPath {
    /// A path from `points` and `normals`, both (n, 3) arrays (m, unit), validated as a CSV path
    /// is (no duplicate points, normals not along a segment, …).
    #[new]
    fn new(points: &Bound<'_, PyAny>, normals: &Bound<'_, PyAny>) -> PyResult<Self> {
        let path = DesiredPath::new(rows3("points", points)?, rows3("normals", normals)?)
            .map_err(path_error)?;
        Ok(Self {
            path: Arc::new(path),
        })
    }

    /// A path from a CSV file with columns x, y, z, nx, ny, nz (m, unit).
    #[staticmethod]
    fn from_csv(path: PathBuf) -> PyResult<Self> {
        let path = DesiredPath::from_csv_file(&path).map_err(path_error)?;
        Ok(Self {
            path: Arc::new(path),
        })
    }

    /// The points P_d ((n, 3), m).
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        vectors3(py, self.path.points())
    }

    /// The normals n_d ((n, 3), unit).
    #[getter]
    fn normals<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        vectors3(py, self.path.normals())
    }

    /// Total length (m).
    #[getter]
    fn length(&self) -> f64 {
        self.path.length()
    }

    /// Number of segments.
    #[getter]
    fn segment_count(&self) -> usize {
        self.path.segment_count()
    }

    /// The path as CSV text (x,y,z,nx,ny,nz).
    fn to_csv(&self) -> String {
        self.path.to_csv_string()
    }

    fn __repr__(&self) -> String {
        format!(
            "Path(points={}, length={:.4} m)",
            self.path.points().len(),
            self.path.length()
        )
    }
}

/// Block (d) of Fig. 4 written in Python: `function(feedback, dt) -> speed along n (m/s)`,
/// `feedback` the gated reading or `None`. A raise or a non-finite speed stops the tool along n
/// (speed 0) and is raised by the step that called it.
struct PythonExternal {
    function: Py<PyAny>,
    failure: Arc<Mutex<Option<PyErr>>>,
}

impl ExternalController for PythonExternal {
    fn name(&self) -> &str {
        "Python external controller"
    }

    fn normal_speed(&mut self, feedback: Option<f64>, dt: f64) -> f64 {
        Python::with_gil(|py| match self.function.bind(py).call1((feedback, dt)) {
            Ok(value) => match value.extract::<f64>() {
                Ok(speed) if speed.is_finite() => speed,
                _ => {
                    record_lock(&self.failure).get_or_insert_with(|| {
                        invalid(
                            "external controller",
                            format!("returned {value}, expected a finite speed (m/s)"),
                        )
                    });
                    0.0
                }
            },
            Err(e) => {
                record_lock(&self.failure).get_or_insert(e);
                0.0
            }
        })
    }
}

/// `slot` locked (a lock poisoned by a panic elsewhere still holds valid data here).
fn record_lock<T>(slot: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    slot.lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// What one control cycle did.
#[pyclass(name = "StepResult", module = "ppfc_rs._native", frozen, get_all)]
pub struct StepResult {
    /// The joint velocity command to send (rad/s), after the limit stage.
    pub command: Py<PyArray1<f64>>,
    /// The OCP solve's status (`None` for a braking cycle or a set-up error).
    pub status: Option<String>,
    /// Solver iterations, summed over Algorithm 2's inner solves.
    pub iterations: usize,
    /// Inner solves of Algorithm 2 (0 for real-time iterations and braking cycles).
    pub outer_iterations: usize,
    /// Wall time of the OCP solve (s).
    pub solve_time: f64,
    /// Whether the shifted previous solution replaced the solve.
    pub fallback: bool,
    /// The segment k0 tracked (Algorithm 1).
    pub tracked_segment: usize,
    /// λ of the tool on the tracked segment (m).
    pub abscissa: f64,
    /// Distance of the tool to the tracked segment's plane Π_k (m).
    pub lateral_distance: f64,
    /// Whether the end of the path was reached with every segment visited.
    pub completed: bool,
    /// The speed along n the external controller commanded (m/s).
    pub normal_speed: f64,
    /// Whether the limit stage changed the command (scaled, clamped or braked).
    pub limited: bool,
    /// Why the measured joints were refused (`None`: accepted; the cycle braked otherwise).
    pub implausible: Option<String>,
    /// What the reading gate did with the feedback: `accepted`, `rejected` (a jump beyond
    /// `max_jump`), `reacquired` (a consistent run of rejections became the reference) or
    /// `missing` (no finite reading).
    pub feedback: String,
}

/// The PPFC of Fig. 4 around any solver: build it from a robot, a path and a scenario's
/// controller, solver and scheme sections, then call `step(q, feedback)` once per control period
/// (`dt`, the scenario's `controller.dt`) and send `command` to the robot.
///
/// It may be built on one thread and stepped on another (a ROS or GUI worker); calls from two
/// threads at once are refused by Python (`RuntimeError: Already borrowed`), as is a call from
/// inside its own Python external controller.
#[pyclass(name = "Controller", module = "ppfc_rs._native")]
pub struct PyController {
    /// Behind a lock only so that the class may move between threads (PyO3 gives `&mut self`
    /// methods exclusive access; they use `get_mut`, which does not lock).
    controller: Mutex<PpfcController<AnySolver>>,
    dof: usize,
    dt: f64,
    step_time: f64,
    external_failure: Arc<Mutex<Option<PyErr>>>,
}

/// The scenario a controller is built from: a `Scenario`, a dict of sections merged onto the
/// default one, or `None` for the default.
fn scenario_config(scenario: Option<&Bound<'_, PyAny>>) -> PyResult<ScenarioConfig> {
    let Some(scenario) = scenario else {
        return Ok(ScenarioConfig::default());
    };
    if let Ok(given) = scenario.downcast::<PyScenario>() {
        return Ok(given.borrow().config.clone());
    }
    match scenario.downcast::<PyDict>() {
        Ok(values) => Ok(PyScenario::from_dict(values)?.config),
        Err(_) => Err(invalid(
            "scenario",
            "give a Scenario, a dict of sections or None",
        )),
    }
}

fn build_controller(
    chain: Chain,
    path: Arc<DesiredPath>,
    config: &ScenarioConfig,
    external: Option<Py<PyAny>>,
) -> PyResult<PyController> {
    let kind = config.solver_kind().map_err(ppfc_error)?;
    let settings = config.controller_settings().map_err(ppfc_error)?;
    let dof = chain.dof();
    let external_failure = Arc::new(Mutex::new(None));
    let problem = PpfcProblem::new(chain, path, config.controller).map_err(ppfc_error)?;
    let external: Box<dyn ExternalController + Send> = match external {
        Some(function) => Box::new(PythonExternal {
            function,
            failure: external_failure.clone(),
        }),
        None => Box::new(config.layer_height),
    };
    let controller = PpfcController::new(problem, AnySolver::new(kind), external, settings)
        .map_err(ppfc_error)?;
    Ok(PyController {
        controller: Mutex::new(controller),
        dof,
        dt: config.controller.dt,
        step_time: 0.0,
        external_failure,
    })
}

fn step_result(py: Python<'_>, report: &StepReport, command: &[f64]) -> StepResult {
    let cycle = report.cycle.as_ref();
    let action = &report.limit_action;
    StepResult {
        command: PyArray1::from_slice(py, command).unbind(),
        status: cycle.map(|c| c.status.to_string()),
        iterations: cycle.map_or(0, |c| c.iterations),
        outer_iterations: report.mode_loop.map_or(0, |m| m.outer_iterations),
        solve_time: report.solve_time.as_secs_f64(),
        fallback: report.fallback,
        tracked_segment: report.tracked_segment,
        abscissa: report.abscissa,
        lateral_distance: report.lateral_distance,
        completed: report.completed,
        normal_speed: report.normal_speed,
        limited: action.scaled || action.clamped || action.non_finite || action.unknown_position,
        implausible: report.implausible.as_ref().map(|i| i.name().to_owned()),
        feedback: format!("{:?}", report.feedback).to_lowercase(),
    }
}

impl PyController {
    /// The controller, for a method that has the class exclusively.
    fn inner(&mut self) -> &mut PpfcController<AnySolver> {
        self.controller
            .get_mut()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// The controller, for a read-only method.
    fn shared(&self) -> std::sync::MutexGuard<'_, PpfcController<AnySolver>> {
        record_lock(&self.controller)
    }
}

#[pymethods]
impl PyController {
    /// The controller for `robot` on `path` with the `controller` (Table I), `layer_height`,
    /// `solver` and `scheme` sections of `scenario` (a `Scenario`, a dict of sections merged onto
    /// the default one, or `None` for the default), the solver
    /// named `solver` if given, and as block (d) either the layer-height law (22) or `external`,
    /// a Python callable `(feedback, dt) -> speed along n (m/s)`.
    #[new]
    #[pyo3(signature = (robot, path, scenario=None, *, solver=None, external=None))]
    fn new(
        robot: &PyRobot,
        path: &PyPath,
        scenario: Option<&Bound<'_, PyAny>>,
        solver: Option<String>,
        external: Option<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        if external.as_ref().is_some_and(|f| !f.is_callable()) {
            return Err(invalid(
                "external",
                "is not callable: give a function (feedback, dt) -> speed along n (m/s)",
            ));
        }
        let external = external.map(Bound::unbind);
        let mut config = scenario_config(scenario)?;
        if let Some(name) = solver {
            config.solver.name = name;
        }
        build_controller(robot.chain.clone(), path.path.clone(), &config, external)
    }

    /// The controller of the simulated experiment of `scenario`, as `run_experiment` builds it,
    /// with the robot, the camera's path and the start joint positions (rad):
    /// `(controller, robot, path, q_start)`.
    #[staticmethod]
    #[pyo3(signature = (scenario=None))]
    fn from_scenario<'py>(
        py: Python<'py>,
        scenario: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Self, PyRobot, PyPath, Bound<'py, PyArray1<f64>>)> {
        let config = scenario_config(scenario)?;
        let setup = ExperimentSetup::new(&config).map_err(ppfc_error)?;
        let (_, description) = RobotChain::load(&config.robot).map_err(ppfc_error)?;
        let controller = build_controller(setup.chain.clone(), setup.path.clone(), &config, None)?;
        Ok((
            controller,
            PyRobot {
                chain: setup.chain,
                description,
            },
            PyPath { path: setup.path },
            PyArray1::from_vec(py, setup.start),
        ))
    }

    /// One control cycle from the measured joint positions `q` (rad) and the external
    /// controller's feedback (the layer height in m, `None` on a dropout): Algorithm 1, the OCP
    /// (14) through Algorithm 2, blocks (b)–(d) and the limit stage. Returns what it did; the
    /// command to send is `StepResult.command` (also `Controller.command`).
    #[pyo3(signature = (q, feedback=None))]
    fn step(
        &mut self,
        py: Python<'_>,
        q: &Bound<'_, PyAny>,
        feedback: Option<f64>,
    ) -> PyResult<StepResult> {
        let dof = self.dof;
        let (report, elapsed) = with_vector("q", q, |q| {
            if q.len() != dof {
                return Err(invalid(
                    "q",
                    format!("has {} entries, the robot has {dof} joints", q.len()),
                ));
            }
            let start = Instant::now();
            let report = self.inner().step(q, feedback);
            Ok((report, start.elapsed()))
        })?;
        self.step_time = elapsed.as_secs_f64();
        let report = report.map_err(ppfc_error)?;
        if let Some(error) = record_lock(&self.external_failure).take() {
            return Err(error);
        }
        Ok(step_result(py, &report, self.inner().command()))
    }

    /// Replaces a cycle by one of a controlled stop from `q` (rad); returns the command.
    fn brake<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = joints("q", q, self.dof)?;
        self.inner().brake(&q).map_err(ppfc_error)?;
        Ok(PyArray1::from_slice(py, self.inner().command()))
    }

    /// With real-time iterations (solver `rti`): the preparation phase for the next cycle, to call
    /// after the command was sent. Returns its wall time (s), `None` when nothing was prepared.
    fn prepare_next(&mut self) -> Option<f64> {
        self.inner().prepare_next().map(|d| d.as_secs_f64())
    }

    /// The last command (rad/s).
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.shared().command())
    }

    /// The last OCP solution µ (the predicted inputs, stage-major).
    #[getter]
    fn solution<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.shared().solution())
    }

    /// The control period Δt (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of joints.
    #[getter]
    fn dof(&self) -> usize {
        self.dof
    }

    /// Wall time (s) of the Rust `PpfcController::step` inside the last `step` call: the call's
    /// own time minus this is the bindings' overhead.
    #[getter]
    fn last_step_time(&self) -> f64 {
        self.step_time
    }

    /// Whether the last command was zero (the robot commanded to rest).
    #[getter]
    fn at_rest(&self) -> bool {
        self.shared().at_rest()
    }
}
