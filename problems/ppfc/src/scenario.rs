//! The simulated bioprinting experiment of Section V, configured from one TOML file.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use mpc_core::{ModeLoopSettings, SolverSettings};
use mpc_kinematics::{PANDA_BASE_LINK, PANDA_TIP_LINK};
use mpc_solvers::{AnySolver, SolverKind};
use serde::{Deserialize, Serialize};

use crate::closed_loop::{run_closed_loop_into, ClosedLoopLog, Plant};
use crate::error::PpfcError;
use crate::experiment::{
    CalibrationError, DistanceSensor, DistanceSensorConfig, RasterConfig, SurfaceConfig,
};
use crate::experiment_setup::ExperimentSetup;
use crate::metrics::{evaluate_run, RunMetrics};
use crate::reading_gate::ReadingGateSettings;
use crate::stop_rule::StopRule;
use crate::surface_shift::SurfaceShift;
use crate::{
    ControllerSettings, DesiredPath, LayerHeightController, PlantConfig, PpfcController,
    PpfcParameters, PpfcProblem, SimulatedRobot,
};

/// The solver and its termination settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverConfig {
    /// Solver name: `pg-sqp` or `clarabel-sqp`. Default `pg-sqp`.
    pub name: String,
    /// Optimality tolerance of each inner solve. Default 1e-6.
    pub tolerance: f64,
    /// Iteration cap of each inner solve. Default 50.
    pub max_iterations: usize,
    /// Wall-time budget of one OCP solve, Algorithm 2 included (ms). Default 8 ms.
    pub time_limit_ms: f64,
    /// Outer iteration cap of Algorithm 2. Default 10.
    pub max_outer_iterations: usize,
    /// ε of Algorithm 2 (rad/s²). Default 1e-6.
    pub step_tolerance: f64,
}

impl Default for SolverConfig {
    fn default() -> Self {
        let controller = ControllerSettings::default();
        Self {
            name: SolverKind::PgSqp.name().to_owned(),
            tolerance: controller.solver.tolerance,
            max_iterations: controller.solver.max_iterations,
            time_limit_ms: controller
                .solver
                .time_limit
                .map_or(8.0, |t| t.as_secs_f64() * 1e3),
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
    /// Base link name. Default `panda_link0`.
    pub base_link: String,
    /// Tip link name. Default `panda_link8` (the flange).
    pub tip_link: String,
    /// Print-head length along the tip link's z axis, flange to nozzle (m). Default 0.1.
    pub tool_length: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            urdf: None,
            base_link: PANDA_BASE_LINK.to_owned(),
            tip_link: PANDA_TIP_LINK.to_owned(),
            tool_length: 0.1,
        }
    }
}

/// The control scheme around the OCP (Fig. 4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SchemeConfig {
    /// Whether block (c) removes the PPFC's translation along n. Default `true`.
    pub project_normal_translation: bool,
    /// Fraction of each joint limit the final limit stage allows. Default 0.98.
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
    /// Longest simulated time before the run is stopped (s). Default 400 s.
    pub max_duration: f64,
    /// Lateral offset of the start (m): the robot starts this far from the first path point,
    /// along e₀ × n_d,0 (in the surface's tangent plane, across the first segment). Default 0.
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
    /// Run-level settings.
    pub run: RunConfig,
}

impl ScenarioConfig {
    /// Reads a TOML scenario; missing fields take their defaults, unknown fields are errors.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] naming the file and the parser's message (line, field).
    pub fn from_toml_file(path: &Path) -> Result<Self, PpfcError> {
        let text = std::fs::read_to_string(path).map_err(|e| PpfcError::InvalidParameter {
            field: "config",
            reason: format!("cannot read {}: {e}", path.display()),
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
    /// [`PpfcError::InvalidParameter`] for an unknown name (the message lists the valid ones).
    pub fn solver_kind(&self) -> Result<SolverKind, PpfcError> {
        self.solver
            .name
            .parse()
            .map_err(
                |e: mpc_solvers::UnknownSolverError| PpfcError::InvalidParameter {
                    field: "solver.name",
                    reason: e.to_string(),
                },
            )
    }

    /// The controller settings the config describes.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] for a non-positive time limit.
    pub fn controller_settings(&self) -> Result<ControllerSettings, PpfcError> {
        let s = &self.solver;
        if !(s.time_limit_ms.is_finite() && s.time_limit_ms > 0.0) {
            return Err(PpfcError::InvalidParameter {
                field: "solver.time_limit_ms",
                reason: format!("must be finite and > 0, got {}", s.time_limit_ms),
            });
        }
        Ok(ControllerSettings {
            solver: SolverSettings::default()
                .with_tolerance(s.tolerance)
                .with_max_iterations(s.max_iterations)
                .with_time_limit(Some(Duration::from_secs_f64(s.time_limit_ms * 1e-3))),
            mode_loop: ModeLoopSettings::default()
                .with_max_outer_iterations(s.max_outer_iterations)
                .with_step_tolerance(s.step_tolerance),
            limit_margin: self.scheme.limit_margin,
            project_normal_translation: self.scheme.project_normal_translation,
            reading_gate: self.reading_gate,
            ..ControllerSettings::default()
        })
    }

    /// Checks every section that can be checked without building the experiment, so that a bad
    /// value is reported before any work; the section is named in the message.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] or [`PpfcError::Experiment`] naming the first bad field.
    pub fn validate(&self) -> Result<(), PpfcError> {
        let in_section = |section: &'static str| {
            move |e: PpfcError| match e {
                PpfcError::InvalidParameter { field, reason } => PpfcError::InvalidParameter {
                    field,
                    reason: format!("{reason} (in [{section}])"),
                },
                other => other,
            }
        };
        self.controller
            .validate()
            .map_err(in_section("controller"))?;
        self.layer_height
            .validate()
            .map_err(in_section("layer_height"))?;
        self.solver_kind()?;
        self.controller_settings()?;
        self.reading_gate.validate()?;
        self.stop_rule.validate()?;
        if let Some(shift) = &self.surface_shift {
            shift.validate()?;
        }
        self.sensor.validate()?;
        if !(self.run.max_duration.is_finite() && self.run.max_duration >= 0.0) {
            return Err(PpfcError::InvalidParameter {
                field: "run.max_duration",
                reason: format!("must be finite and ≥ 0 s, got {}", self.run.max_duration),
            });
        }
        if !self.run.start_offset.is_finite() {
            return Err(PpfcError::InvalidParameter {
                field: "run.start_offset",
                reason: format!("must be finite (m), got {}", self.run.start_offset),
            });
        }
        Ok(())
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
    mut log: ClosedLoopLog,
) -> Result<ScenarioOutcome, PpfcError> {
    let started = Instant::now();
    let ExperimentSetup {
        chain,
        surface,
        path,
        start,
    } = ExperimentSetup::new(config)?;
    let kind = config.solver_kind()?;
    let settings = config.controller_settings()?;
    let problem = PpfcProblem::new(chain.clone(), path.clone(), config.controller)?;
    let mut controller = PpfcController::new(
        problem,
        AnySolver::new(kind),
        Box::new(config.layer_height),
        settings,
    )?;
    let dt = config.controller.dt;
    let mut robot = SimulatedRobot::new(config.plant, &start, dt)?;
    let mut sensor = DistanceSensor::new(&config.sensor)?;
    let max_cycles = (config.run.max_duration / dt).ceil() as usize;
    run_closed_loop_into(
        &mut controller,
        Plant {
            robot: &mut robot,
            sensor: &mut sensor,
            surface: &surface,
            surface_shift: config.surface_shift,
        },
        config.stop_rule,
        max_cycles,
        progress,
        &mut log,
    )?;
    let metrics = evaluate_run(
        &log,
        &path,
        chain.limits(),
        config.layer_height.desired_height,
    )?;
    Ok(ScenarioOutcome {
        log,
        metrics,
        path,
        solver: kind.name().to_owned(),
        wall_time: started.elapsed().as_secs_f64(),
    })
}
