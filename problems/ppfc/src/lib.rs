//! # ppfc
//!
//! The decoupled predictive path following controller (PPFC) of Santos, Cuau, Poignet and
//! Zemiti, "Decoupled Model Predictive Control for Path Following on Complex Surfaces": a
//! manipulator follows a path on a surface with 5 DoFs under MPC while an external controller
//! owns the translation along the tool axis n.
//!
//! This crate is the simulated bioprinting experiment of Section V ([`experiment`],
//! [`SimulatedRobot`], [`run_closed_loop`], [`run_scenario`], metrics, reports, plots, soak) on
//! top of the OCP (`ppfc-ocp`) and the Fig. 4 control scheme (`ppfc-control`), both re-exported
//! here:
//!
//! - [`DesiredPath`]: P_d, N_d with the per-segment data of eqs. (5)–(11) and Algorithm 1;
//! - [`PpfcProblem`]: the OCP (14) as an [`mpc_core::Problem`] with the analytic gradient of
//!   Section IV-B (corrected per the errata), Gauss-Newton residuals and curvature, named cost
//!   terms, and the segment indices K̂ as discrete modes for Algorithm 2
//!   ([`mpc_core::ModeLoop`]);
//! - [`PpfcParameters`]: Table I;
//! - [`PpfcController`]: one control cycle of Fig. 4.
//!
//! Units: SI (m, rad, s); every vector is in the robot's base frame.
//!
//! # Example
//! ```
//! use std::sync::Arc;
//! use mpc_core::Problem;
//! use mpc_kinematics::{Chain, PANDA_READY};
//! use nalgebra::Vector3;
//! use ppfc::{DesiredPath, PpfcParameters, PpfcProblem};
//!
//! let chain = Chain::panda();
//! let mut ws = chain.workspace();
//! chain.update(&PANDA_READY, &mut ws)?;
//! let start = *ws.position();
//! let normal = -ws.tool_axis();
//! let points = (0..20).map(|i| start + Vector3::new(0.0, 5e-4 * i as f64, 0.0)).collect();
//! let path = Arc::new(DesiredPath::new(points, vec![normal; 20])?);
//! let mut problem = PpfcProblem::new(chain, path, PpfcParameters::default())?;
//! problem.set_state(&PANDA_READY, &[0.0; 7], &[0.0; 7], 0)?;
//! let mut pws = problem.workspace();
//! let mut gradient = vec![0.0; problem.dimension()];
//! let cost = problem.cost_gradient(&mut pws, &vec![0.0; 56], &mut gradient);
//! assert!(cost.is_finite());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

/// The Fig. 4 control scheme ([`ppfc_control`]), re-exported: the controller, the decoupling,
/// the external controller, the limit stage, the measurement guard, the reading gate and the
/// stop rule.
pub use ppfc_control::{
    normal_translation, pseudo_inverse_apply, remove_normal_translation, ControllerSettings,
    ExternalController, GateDecision, Implausible, LayerHeightController, LimitAction, LimitStage,
    MeasurementGuard, MeasurementGuardSettings, PpfcController, ProgressMonitor, ReadingGate,
    ReadingGateSettings, SkinGuard, SkinModel, StepReport, StopReason, StopRule,
    MAX_CONTINUOUS_ANGLE,
};
/// The OCP of the paper ([`ppfc_ocp`]), re-exported: the path and Algorithm 1, the prediction,
/// `PpfcProblem`, Table I's parameters and the error types.
pub use ppfc_ocp::{
    check_joint_count, rotate, CostTerm, DesiredPath, PathError, PathProgress,
    PathProgressSettings, PathValidation, PpfcError, PpfcParameters, PpfcProblem, PpfcWorkspace,
    Prediction, ProgressUpdate, Segment, TermMask, DUPLICATE_DISTANCE, MAX_CSV_BYTES, MAX_JOINTS,
    MAX_VARIABLES,
};

pub mod cli_values;
mod closed_loop;
mod events;
mod exact_array;
mod experiment_setup;
mod initial_configuration;
mod metric_floor;
mod metrics;
mod plant;
mod plots;
mod report;
mod robot_chain;
mod run_outcome;
mod scenario;
mod shared_skin;
mod soak;
mod start_approach;
mod surface_contact;
mod surface_shift;

pub mod experiment;

pub use closed_loop::{
    run_closed_loop, run_closed_loop_into, run_closed_loop_until, ClosedLoopLog, CycleRecord, Plant,
};
pub use events::{Event, EventKind, EventLog};
pub use experiment_setup::ExperimentSetup;
pub use initial_configuration::{
    limit_margin, place_tool, place_tool_from_seeds, start_seeds, DRAWN_SEEDS,
};
pub use metric_floor::metric_floor;
pub use metrics::{
    evaluate_run, LimitViolations, RegistrationQuality, RunMetrics, SolveTimeStatistics,
};
pub use plant::{PlantConfig, SimulatedRobot};
pub use plots::{write_plots, PlotSeries};
pub use report::{
    events_csv, log_csv, paper, table_one, table_two, IterationBudget, RegistrationSummary, RmsMax,
    RmsStdMax, Summary, TiltCone,
};
pub use robot_chain::RobotChain;
pub use run_outcome::RunOutcome;
pub use scenario::{
    run_scenario, run_scenario_reusing, run_scenario_until, RobotConfig, RunConfig, ScenarioConfig,
    ScenarioOutcome, SchemeConfig, SolverConfig,
};
pub use shared_skin::SharedSkin;
pub use soak::{resident_memory_kib, run_soak, MemorySample, RunTiming, SoakReport};
pub use start_approach::{approach_from_above, MAX_START_LIFT};
pub use surface_contact::{Contact, SurfaceContactRule};
pub use surface_shift::SurfaceShift;
