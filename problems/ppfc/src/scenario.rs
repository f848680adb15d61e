//! The simulated bioprinting experiment of Section V, configured from one TOML file.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use mpc_core::{ModeLoopSettings, SolverSettings};
use mpc_solvers::{AnySolver, SolverKind};
use serde::{Deserialize, Serialize};

use crate::closed_loop::{run_closed_loop_until, ClosedLoopLog, Plant};
use crate::experiment::{
    CalibrationError, DistanceSensor, DistanceSensorConfig, ExperimentError, RasterConfig,
    SurfaceConfig,
};
use crate::experiment_setup::ExperimentSetup;
use crate::metric_floor::metric_floor;
use crate::metrics::{evaluate_run, RunMetrics};
use crate::shared_skin::SharedSkin;
use crate::surface_contact::SurfaceContactRule;
use crate::surface_shift::SurfaceShift;
use crate::MeasurementGuardSettings;
use crate::{
    ControllerSettings, DesiredPath, LayerHeightController, PlantConfig, PpfcController,
    PpfcParameters, PpfcProblem, SimulatedRobot,
};
use ppfc_control::ReadingGateSettings;
use ppfc_control::StopRule;
pub(crate) use ppfc_ocp::validation::{above, count_within, setting, shown, within};
use ppfc_ocp::PpfcError;

/// The solver and its termination settings (the `[solver]` section).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// Solver name: `pg-sqp`, `clarabel-sqp`, or `rti` (real-time iterations around PG-SQP: one
    /// Gauss-Newton iteration per cycle, its preparation run after each command is sent; no
    /// Algorithm 2 loop). Default `pg-sqp`.
    pub name: String,
    /// Optimality tolerance of each inner solve. Default 1e-6. Valid: [1e-15, 1] (below 1e-15
    /// the residual is rounding noise).
    pub tolerance: f64,
    /// Iteration cap of each inner solve. Default 50. Valid: 1..=10,000. With the outer cap
    /// below it is the simulation's budget per cycle: counted in iterations, so a run gives the
    /// same numbers on every machine and under any load.
    pub max_iterations: usize,
    /// Wall-time budget of one OCP solve, Algorithm 2 included (ms): the real-time option, as a
    /// robot would run it (a solve cut short returns its best iterate). Default: none, so the
    /// simulation is deterministic (its wall times are reported beside the results). Valid:
    /// (0, 10,000] ms: a budget of more than 10 s per cycle is no real-time controller.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_limit_ms: Option<f64>,
    /// Outer iteration cap of Algorithm 2. Default 10. Valid: 1..=100 (each pass is one inner
    /// solve; the default run needs 1.3 on average).
    pub max_outer_iterations: usize,
    /// ε of Algorithm 2 (rad/s²). Default 1e-6. Valid: [1e-15, 1000] rad/s².
    pub step_tolerance: f64,
}

impl Default for SolverConfig {
    fn default() -> Self {
        let controller = ControllerSettings::default();
        Self {
            name: SolverKind::PgSqp.name().to_owned(),
            tolerance: controller.solver.tolerance,
            max_iterations: controller.solver.max_iterations,
            time_limit_ms: None,
            max_outer_iterations: controller.mode_loop.max_outer_iterations,
            step_tolerance: controller.mode_loop.step_tolerance,
        }
    }
}

/// The robot: the embedded Panda or a URDF, and the print head.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// A URDF file; `None` for the embedded Panda.
    pub urdf: Option<PathBuf>,
    /// Base link name; the frame the path and the surface are given in. Not given (the
    /// default): the embedded Panda's `panda_link0`; with a `urdf`, `panda_link0` if the URDF
    /// has the Panda's links `panda_link0` and `panda_link8`, otherwise the root of its tree.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base_link: Option<String>,
    /// Tip link name; the print head is attached to it. Not given (the default): the embedded
    /// Panda's flange `panda_link8`; with a `urdf`, `panda_link8` if the URDF has the Panda's
    /// links, otherwise the one leaf below the base that ends the chain of movable joints (an
    /// error lists the candidates when there are several).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_link: Option<String>,
    /// Print-head length along the tip link's z axis, flange to nozzle (m). Default 0.1.
    /// Valid: [0, 1] m (a tool longer than the Panda's reach makes no sense).
    pub tool_length: f64,
    /// Acceleration limit (rad/s², or m/s² for a prismatic joint) given to every joint whose
    /// URDF states none and which is not a known robot's (the Panda's joints get Franka's
    /// published tables). Default 5 rad/s², below the Panda's smallest (7.5). The source of
    /// every limit is named in `summary.json` (`rate_limit_sources`). Valid: (0, 1000].
    pub default_acceleration_max: f64,
    /// Jerk limit (rad/s³, or m/s³) for every joint whose URDF states none, as
    /// `default_acceleration_max`. Default 2500 rad/s³, below the Panda's smallest (5000), and
    /// with ∆t = 10 ms at least twice the default acceleration per period, so the jerk limit
    /// never conflicts with the acceleration limit. Valid: (0, 10⁶].
    pub default_jerk_max: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            urdf: None,
            base_link: None,
            tip_link: None,
            tool_length: 0.1,
            default_acceleration_max: 5.0,
            default_jerk_max: 2500.0,
        }
    }
}

/// The control scheme around the OCP (Fig. 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SchemeConfig {
    /// Whether block (c) removes the PPFC's translation along n. Default `true`.
    pub project_normal_translation: bool,
    /// Fraction of each joint limit the final limit stage allows. Default 0.98. Valid: (0, 1].
    pub limit_margin: f64,
}

impl Default for SchemeConfig {
    fn default() -> Self {
        let controller = ControllerSettings::default();
        Self {
            project_normal_translation: controller.project_normal_translation,
            limit_margin: controller.limit_margin,
        }
    }
}

/// Run-level settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    /// A path CSV to follow instead of the generated raster (it is taken as the camera-estimated
    /// path, handed to the controller as is). Default `None`.
    pub path_csv: Option<PathBuf>,
    /// Longest simulated time before the run is stopped (s). Default 400 s. Valid: [0, 10⁶] s
    /// with at most [`ScenarioConfig::MAX_CYCLES`] control cycles, max_duration / dt.
    pub max_duration: f64,
    /// Lateral offset of the start (m): the robot starts this far from the first path point,
    /// along e₀ × n_d,0 (in the surface's tangent plane, across the first segment). Default 0.
    /// Valid: [−1, 1] m (the Panda reaches 0.855 m).
    pub start_offset: f64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            path_csv: None,
            max_duration: 400.0,
            start_offset: 0.0,
        }
    }
}

/// Every parameter of the experiment: controller (Table I), external controller, solver, robot,
/// plant, surface, print path, calibration error, sensor, reading gate, stop rule, faults and
/// run. `--print-config` writes the defaults as TOML.
///
/// Every numeric setting has a valid range, given in its documentation ("Valid: …") and checked
/// by [`ScenarioConfig::validate`], chosen so that a valid scenario runs in bounded memory and
/// time: a bad value is an error naming the section and the key, never a panic or an abort.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioConfig {
    /// The OCP's parameters (Table I).
    pub controller: PpfcParameters,
    /// The layer-height controller (22).
    pub layer_height: LayerHeightController,
    /// The solver.
    pub solver: SolverConfig,
    /// The control scheme.
    pub scheme: SchemeConfig,
    /// The robot.
    pub robot: RobotConfig,
    /// The simulated robot's dynamics and noise.
    pub plant: PlantConfig,
    /// The true skin surface.
    pub surface: SurfaceConfig,
    /// The raster print path.
    pub raster: RasterConfig,
    /// The camera calibration error.
    pub calibration: CalibrationError,
    /// The distance sensor.
    pub sensor: DistanceSensorConfig,
    /// Outlier rejection on the sensor's readings.
    pub reading_gate: ReadingGateSettings,
    /// When the run gives up and brakes to rest.
    pub stop_rule: StopRule,
    /// A sudden move of the true surface during the run (a fault), if any.
    pub surface_shift: Option<SurfaceShift>,
    /// When the nozzle is too close to, or inside, the skin (stops the run).
    pub contact: SurfaceContactRule,
    /// Plausibility checks on the measured joint positions (an implausible reading stops the run).
    pub measurement: MeasurementGuardSettings,
    /// Run-level settings.
    pub run: RunConfig,
}

impl ScenarioConfig {
    /// Largest scenario file read (bytes): 1 MiB, some 600 times the full `--print-config` output.
    pub const MAX_FILE_BYTES: u64 = 1 << 20;

    /// Reads a TOML scenario; missing fields take their defaults, unknown fields are errors.
    /// Only a regular file of at most [`Self::MAX_FILE_BYTES`] is read (never a device or a
    /// FIFO, never beyond the cap).
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] naming the file and the parser's message (line, field),
    /// or why the file was not read.
    pub fn from_toml_file(path: &Path) -> Result<Self, PpfcError> {
        let text = mpc_core::read_bounded_text(path, Self::MAX_FILE_BYTES, "scenario file")
            .map_err(|e| PpfcError::InvalidParameter {
                field: "config",
                reason: e.to_string(),
            })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses a TOML scenario (see [`ScenarioConfig::from_toml_file`]).
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] with the parser's message.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, PpfcError> {
        toml::from_str(text).map_err(|e| PpfcError::InvalidParameter {
            field: "config",
            reason: format!("{source_name}: {e}"),
        })
    }

    /// The scenario as TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// The solver kind named in the config.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[solver] name` for an unknown name (the message
    /// lists the valid ones).
    pub fn solver_kind(&self) -> Result<SolverKind, PpfcError> {
        self.solver
            .name
            .parse()
            .map_err(|e: mpc_solvers::UnknownSolverError| setting("solver", "name")(e.to_string()))
    }

    /// The controller settings the config describes.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] for a `[solver]` setting out of its range (see
    /// [`SolverConfig`]).
    pub fn controller_settings(&self) -> Result<ControllerSettings, PpfcError> {
        let s = &self.solver;
        s.validate()?;
        let time_limit = s
            .time_limit_ms
            .map(|ms| {
                Duration::try_from_secs_f64(ms * 1e-3)
                    .map_err(|e| setting("solver", "time_limit_ms")(e.to_string()))
            })
            .transpose()?;
        Ok(ControllerSettings {
            solver: SolverSettings::default()
                .with_tolerance(s.tolerance)
                .with_max_iterations(s.max_iterations)
                .with_time_limit(time_limit),
            mode_loop: ModeLoopSettings::default()
                .with_max_outer_iterations(s.max_outer_iterations)
                .with_step_tolerance(s.step_tolerance),
            limit_margin: self.scheme.limit_margin,
            project_normal_translation: self.scheme.project_normal_translation,
            reading_gate: self.reading_gate,
            // The simulated joints answer a command after the latency, through the lag.
            response_delay: self.plant.time_constant + self.plant.latency,
            measurement: self.measurement,
            real_time_iteration: self.solver_kind()?.is_real_time(),
            ..ControllerSettings::default()
        })
    }

    /// Most control cycles a run may have: the log keeps one record (≈ 0.3 kB for the Panda)
    /// per cycle, so 10⁶ cycles (2.8 h at ∆t = 10 ms; the default run has 21,577 of at most
    /// 40,000) hold ≈ 0.3 GB, and `log.csv` several times that.
    pub const MAX_CYCLES: usize = 1_000_000;

    /// The run's cycle budget, ⌈max_duration / ∆t⌉ (at most [`ScenarioConfig::MAX_CYCLES`] once
    /// [`ScenarioConfig::validate`] passed).
    pub fn max_cycles(&self) -> usize {
        (self.run.max_duration / self.controller.dt).ceil() as usize
    }

    /// Checks every setting against its documented range, and the products that size the run
    /// (cycles = max_duration / ∆t, the plant's delay line, the raster's points), so that a bad
    /// value is reported before any work.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming the section, the key, what would be valid and the
    /// value found (no file: see [`ScenarioConfig::validate_named`]).
    pub fn validate(&self) -> Result<(), PpfcError> {
        self.controller.validate()?;
        self.layer_height.validate()?;
        self.solver.validate()?;
        within(
            self.robot.tool_length,
            (0.0, 1.0),
            "m",
            setting("robot", "tool_length"),
        )?;
        above(
            self.robot.default_acceleration_max,
            (0.0, 1000.0),
            "rad/s²",
            setting("robot", "default_acceleration_max"),
        )?;
        above(
            self.robot.default_jerk_max,
            (0.0, 1e6),
            "rad/s³",
            setting("robot", "default_jerk_max"),
        )?;
        above(
            self.scheme.limit_margin,
            (0.0, 1.0),
            "",
            setting("scheme", "limit_margin"),
        )?;
        self.plant.validate()?;
        self.plant.validate_for_period(self.controller.dt)?;
        self.layer_height.validate_loop(
            self.controller.dt,
            self.plant.latency + self.plant.time_constant,
        )?;
        self.surface.validate().map_err(in_section("surface"))?;
        self.raster.validate().map_err(in_section("raster"))?;
        self.calibration
            .validate()
            .map_err(in_section("calibration"))?;
        self.sensor.validate().map_err(in_section("sensor"))?;
        self.reading_gate.validate()?;
        self.stop_rule.validate()?;
        self.contact.validate()?;
        self.measurement.validate()?;
        if let Some(shift) = &self.surface_shift {
            shift.validate()?;
        }
        within(
            self.run.max_duration,
            (0.0, 1e6),
            "s",
            setting("run", "max_duration"),
        )?;
        let cycles = self.run.max_duration / self.controller.dt;
        if cycles > Self::MAX_CYCLES as f64 {
            return Err(setting("run", "max_duration")(format!(
                "gives max_duration / dt = {} / {} = {:.0} control cycles, more than {}: \
                 must be at most {} s at this dt",
                shown(self.run.max_duration),
                shown(self.controller.dt),
                cycles.ceil(),
                Self::MAX_CYCLES,
                shown(Self::MAX_CYCLES as f64 * self.controller.dt)
            )));
        }
        within(
            self.run.start_offset,
            (-1.0, 1.0),
            "m",
            setting("run", "start_offset"),
        )
    }

    /// [`ScenarioConfig::validate`], naming `file` (the scenario file the config was read from)
    /// in the error.
    ///
    /// # Errors
    /// As [`ScenarioConfig::validate`], with the file named.
    pub fn validate_named(&self, file: &str) -> Result<(), PpfcError> {
        self.validate().map_err(|e| e.in_file(file))
    }
}

impl SolverConfig {
    /// Checks every field against its documented range, and the solver's name.
    ///
    /// # Errors
    /// [`PpfcError::InvalidSetting`] naming `[solver]`, the first bad key and its valid range.
    pub fn validate(&self) -> Result<(), PpfcError> {
        const SECTION: &str = "solver";
        self.name
            .parse::<SolverKind>()
            .map_err(|e| setting(SECTION, "name")(e.to_string()))?;
        within(
            self.tolerance,
            (1e-15, 1.0),
            "",
            setting(SECTION, "tolerance"),
        )?;
        count_within(
            self.max_iterations,
            1..=10_000,
            "iterations",
            setting(SECTION, "max_iterations"),
        )?;
        if let Some(time_limit_ms) = self.time_limit_ms {
            above(
                time_limit_ms,
                (0.0, 10_000.0),
                "ms",
                setting(SECTION, "time_limit_ms"),
            )?;
        }
        count_within(
            self.max_outer_iterations,
            1..=100,
            "passes",
            setting(SECTION, "max_outer_iterations"),
        )?;
        within(
            self.step_tolerance,
            (1e-15, 1e3),
            "rad/s²",
            setting(SECTION, "step_tolerance"),
        )
    }
}

/// Maps an experiment section's [`ExperimentError::InvalidParameter`] to
/// [`PpfcError::InvalidSetting`] under the scenario's name of the section.
fn in_section(section: &'static str) -> impl Fn(ExperimentError) -> PpfcError {
    move |e| match e {
        ExperimentError::InvalidParameter { field, reason, .. } => PpfcError::InvalidSetting {
            file: None,
            section,
            key: field,
            reason,
        },
        other => PpfcError::Experiment(other),
    }
}

/// The outcome of a run.
#[derive(Debug, Clone)]
pub struct ScenarioOutcome {
    /// The per-cycle log.
    pub log: ClosedLoopLog,
    /// Table II-style metrics.
    pub metrics: RunMetrics,
    /// The path handed to the controller (the camera estimate).
    pub path: Arc<DesiredPath>,
    /// The solver's name.
    pub solver: String,
    /// Where the robot's acceleration and jerk limits came from (URDF, a known robot's
    /// published table, the `[robot]` defaults), one line per table.
    pub rate_limit_sources: String,
    /// Wall time of the run (s).
    pub wall_time: f64,
}

/// Builds the experiment from `config` and runs it, calling `progress` with the fraction of the
/// path done.
///
/// # Errors
/// Any invalid parameter, robot, path or surface, named (see [`ScenarioConfig::validate`]); a
/// path file's errors name the file.
pub fn run_scenario(
    config: &ScenarioConfig,
    progress: &mut dyn FnMut(f64),
) -> Result<ScenarioOutcome, PpfcError> {
    run_scenario_reusing(config, progress, ClosedLoopLog::default())
}

/// [`run_scenario`] filling `log` (emptied first, its allocation kept; it comes back in the
/// outcome), so that repeated runs reuse one log's memory.
///
/// # Errors
/// As [`run_scenario`].
pub fn run_scenario_reusing(
    config: &ScenarioConfig,
    progress: &mut dyn FnMut(f64),
    log: ClosedLoopLog,
) -> Result<ScenarioOutcome, PpfcError> {
    let mut go_on = |fraction| {
        progress(fraction);
        ControlFlow::Continue(())
    };
    match run_scenario_until(config, &mut go_on, log)? {
        Some(outcome) => Ok(outcome),
        None => unreachable!("a progress that never breaks does not interrupt the run"),
    }
}

/// [`run_scenario_reusing`] whose `progress` may end the run early (an interrupted program,
/// [`crate::run_closed_loop_until`]): `None` when it returned [`ControlFlow::Break`], with no
/// metrics computed.
///
/// # Errors
/// As [`run_scenario`].
pub fn run_scenario_until(
    config: &ScenarioConfig,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    mut log: ClosedLoopLog,
) -> Result<Option<ScenarioOutcome>, PpfcError> {
    let started = Instant::now();
    let ExperimentSetup {
        chain,
        surface,
        path,
        start,
        ..
    } = ExperimentSetup::new(config)?;
    let kind = config.solver_kind()?;
    let settings = config.controller_settings()?;
    let skin = SharedSkin::new(surface);
    let problem = PpfcProblem::new(chain.clone(), path.clone(), config.controller)?;
    let mut controller = PpfcController::new(
        problem,
        AnySolver::new(kind),
        Box::new(config.layer_height),
        settings,
    )?
    // The guard's skin model: the simulated skin, moved by the loop with any surface shift.
    .with_skin_model(Box::new(skin.clone()));
    let dt = config.controller.dt;
    let mut robot = SimulatedRobot::new(config.plant, &start, dt)?;
    let mut sensor = DistanceSensor::new(&config.sensor)?;
    let max_cycles = config.max_cycles();
    let flow = run_closed_loop_until(
        &mut controller,
        Plant {
            robot: &mut robot,
            sensor: &mut sensor,
            surface: &surface,
            surface_shift: config.surface_shift,
            contact: config.contact,
            skin: Some(skin),
        },
        config.stop_rule,
        max_cycles,
        progress,
        &mut log,
    )?;
    if flow.is_break() {
        return Ok(None);
    }
    // The ideal tracker the positioning metric is floored by: on the desired path, held h_d
    // above the true skin (before any surface shift) along n when the external controller acts,
    // within its largest correction.
    let layer = &config.layer_height;
    let desired_height = layer.desired_height;
    let holds_height = layer.gain > 0.0 && layer.max_speed > 0.0;
    let floor = metric_floor(&path, |p, n| {
        holds_height
            .then(|| sensor.true_distance(&surface, p, n))
            .flatten()
            .map(|distance| {
                (distance - desired_height).clamp(-layer.max_correction, layer.max_correction)
            })
    })?;
    let metrics = evaluate_run(&log, &path, chain.limits(), desired_height, floor)?;
    Ok(Some(ScenarioOutcome {
        log,
        metrics,
        path,
        solver: kind.name().to_owned(),
        rate_limit_sources: chain.limit_sources().to_string(),
        wall_time: started.elapsed().as_secs_f64(),
    }))
}
