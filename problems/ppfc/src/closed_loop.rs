//! The simulated closed loop of Section V: controller, robot, distance sensor and surface.

use mpc_core::Solver;
use mpc_kinematics::KinematicsWorkspace;
use nalgebra::Vector3;

use crate::error::PpfcError;
use crate::experiment::{DistanceSensor, ForearmSurface};
use crate::{PpfcController, SimulatedRobot};

/// One control cycle of the closed loop, as logged (SI units, base frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleRecord {
    /// Time at the start of the cycle (s).
    pub time: f64,
    /// Tool (nozzle) position from the forward kinematics of the measured joints (m).
    pub tool_position: Vector3<f64>,
    /// Tool axis n from the measured joints (unit).
    pub tool_axis: Vector3<f64>,
    /// True nozzle position, from the true joints (m).
    pub true_position: Vector3<f64>,
    /// True signed nozzle-to-surface distance along n (m; negative inside the skin), `None` when
    /// no surface lies within the sensor's range.
    pub true_layer_height: Option<f64>,
    /// The sensor's reading (m), `None` on a dropout.
    pub measured_layer_height: Option<f64>,
    /// Segment k0 tracked by Algorithm 1.
    pub tracked_segment: usize,
    /// Arc length of the measured tool position along the path (m).
    pub arc_length: f64,
    /// Wall time of the OCP solve (µs).
    pub solve_time_us: f64,
    /// Inner solves of the Algorithm 2 loop.
    pub outer_iterations: usize,
    /// Solver iterations summed over the loop.
    pub iterations: usize,
    /// Whether the solve converged.
    pub converged: bool,
    /// Whether the fallback (shifted previous solution) was used.
    pub fallback: bool,
    /// Speed along n commanded by the external controller (m/s).
    pub normal_speed: f64,
    /// Whether the limit stage changed the command.
    pub limited: bool,
}

/// The log of a closed-loop run: one [`CycleRecord`] per cycle plus the joint data, flat.
#[derive(Debug, Clone, Default)]
pub struct ClosedLoopLog {
    /// Control period (s).
    pub dt: f64,
    /// Number of joints.
    pub dof: usize,
    /// One record per cycle.
    pub cycles: Vec<CycleRecord>,
    /// True joint positions per cycle, cycle-major (rad).
    pub joint_positions: Vec<f64>,
    /// Joint velocity commands per cycle, cycle-major (rad/s).
    pub joint_commands: Vec<f64>,
    /// Whether the path was completed.
    pub completed: bool,
}

/// Everything the closed loop needs besides the controller.
pub struct Plant<'a> {
    /// The simulated robot.
    pub robot: &'a mut SimulatedRobot,
    /// The distance sensor on the print head.
    pub sensor: &'a mut DistanceSensor,
    /// The true surface (the sensor measures it; the controller's path was built on an estimate).
    pub surface: &'a ForearmSurface,
}

/// Runs the closed loop until the path is completed or `max_cycles` cycles have run, calling
/// `progress` with the fraction of the path done after every cycle.
///
/// # Errors
/// What [`PpfcController::step`] returns.
pub fn run_closed_loop<S: Solver>(
    controller: &mut PpfcController<S>,
    plant: Plant<'_>,
    max_cycles: usize,
    progress: &mut dyn FnMut(f64),
) -> Result<ClosedLoopLog, PpfcError> {
    let chain = controller.problem().chain().clone();
    let path = controller.problem().path().clone();
    let dt = controller.problem().parameters().dt;
    let n = chain.dof();
    let mut measured = vec![0.0; n];
    let mut measured_kinematics: KinematicsWorkspace = chain.workspace();
    let mut true_kinematics: KinematicsWorkspace = chain.workspace();
    let mut log = ClosedLoopLog {
        dt,
        dof: n,
        cycles: Vec::with_capacity(max_cycles.min(1 << 20)),
        ..ClosedLoopLog::default()
    };
    for cycle in 0..max_cycles {
        plant.robot.measure(&mut measured);
        let kinematics_error = |e: mpc_kinematics::KinematicsError| PpfcError::InvalidState {
            what: "robot joints",
            reason: e.to_string(),
        };
        chain
            .update(plant.robot.positions(), &mut true_kinematics)
            .map_err(kinematics_error)?;
        chain
            .update(&measured, &mut measured_kinematics)
            .map_err(kinematics_error)?;
        let nozzle = *true_kinematics.position();
        let axis = true_kinematics.tool_axis();
        let true_layer_height = plant.sensor.true_distance(plant.surface, &nozzle, &axis);
        let measured_layer_height = plant.sensor.measure(plant.surface, &nozzle, &axis);
        let report = controller.step(&measured, measured_layer_height)?;
        let (outer_iterations, iterations, converged) =
            report.mode_loop.map_or((0, 0, false), |r| {
                (
                    r.outer_iterations,
                    r.total_iterations,
                    r.solve.status.is_converged(),
                )
            });
        log.cycles.push(CycleRecord {
            time: cycle as f64 * dt,
            tool_position: *measured_kinematics.position(),
            tool_axis: measured_kinematics.tool_axis(),
            true_position: nozzle,
            true_layer_height,
            measured_layer_height,
            tracked_segment: report.tracked_segment,
            arc_length: path.arc_length(report.tracked_segment, report.abscissa),
            solve_time_us: report.solve_time.as_secs_f64() * 1e6,
            outer_iterations,
            iterations,
            converged,
            fallback: report.fallback,
            normal_speed: report.normal_speed,
            limited: report.limit_action != crate::LimitAction::default(),
        });
        log.joint_positions
            .extend_from_slice(plant.robot.positions());
        log.joint_commands.extend_from_slice(controller.command());
        progress(path.arc_length(report.tracked_segment, report.abscissa) / path.length());
        if report.completed {
            log.completed = true;
            break;
        }
        plant.robot.advance(controller.command(), dt);
    }
    Ok(log)
}
