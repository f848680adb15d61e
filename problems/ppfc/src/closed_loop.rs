//! The simulated closed loop of Section V: controller, robot, distance sensor and surface, with
//! the stop rule, controlled stops and the event log.

use std::ops::ControlFlow;
use std::time::Instant;

use mpc_core::Solver;
use mpc_kinematics::KinematicsWorkspace;
use nalgebra::{Translation3, Vector3};

use crate::events::{EventKind, EventLog};
use crate::experiment::{DistanceSensor, ForearmSurface};
use crate::shared_skin::SharedSkin;
use crate::surface_contact::{Contact, SurfaceContactRule};
use crate::surface_shift::SurfaceShift;
use crate::{PpfcController, SimulatedRobot};
use ppfc_control::GateDecision;
use ppfc_control::LimitAction;
use ppfc_control::{ProgressMonitor, StopReason, StopRule};
use ppfc_ocp::PpfcError;

/// Longest controlled stop (s) before the run ends anyway (`stopped_safely` stays false); braking
/// from the Panda's top speed within its acceleration limits takes well under a second.
const MAX_BRAKING_TIME: f64 = 5.0;

/// Largest joint speed (rad/s) of the simulated robot that counts as at rest.
const REST_SPEED: f64 = 1e-6;

/// Speed (m/s) at which the nozzle backs away from the skin after a contact: the layer-height
/// controller's default largest speed.
const RETRACT_SPEED: f64 = 0.02;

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
    /// How deep the true nozzle is inside the skin (m, 0 outside), by the surface's implicit
    /// function (≈ the radial distance).
    pub penetration: f64,
    /// Lateral distance (m) of the measured tool position to the tracked segment's plane Π_k.
    pub lateral_distance: f64,
    /// Whether the measured joint positions were refused as implausible (the cycle braked).
    pub implausible: bool,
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
    /// Whether the cycle was one of a controlled stop (no OCP solved).
    pub braking: bool,
    /// Wall time of the whole cycle: sensing, control, simulation and, with real-time
    /// iterations, the preparation of the next cycle (µs).
    pub cycle_time_us: f64,
    /// Wall time of the preparation phase run after this cycle's command was sent, with
    /// real-time iterations (µs; 0 without them or in a braking cycle).
    pub preparation_time_us: f64,
}

/// The log of a closed-loop run: one [`CycleRecord`] per cycle plus the joint data, flat.
///
/// # Allocation
/// Grows with the run (O(cycles · n)); [`run_closed_loop_into`] reuses a log's allocation, so
/// runs no longer than an earlier one allocate nothing for it.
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
    /// Why the stop rule stopped the run (`None` when the path was completed).
    pub stop_reason: Option<StopReason>,
    /// Whether a controlled stop after the stop rule brought the robot to rest.
    pub stopped_safely: bool,
    /// Whether the robot was at rest when the run ended: a zero command and every simulated
    /// joint slower than 1e-6 rad/s (after a completed path the controller brakes to rest too,
    /// so that the command stream ends at zero velocity).
    pub at_rest: bool,
    /// The run's events.
    pub events: EventLog,
}

impl ClosedLoopLog {
    /// Ends the run with a controlled stop for `reason` at `cycle` (time `time`, s): the reason
    /// and its event are recorded; the loop then brakes to rest.
    fn stop(&mut self, cycle: usize, time: f64, reason: StopReason) {
        self.stop_reason = Some(reason);
        self.events
            .record(cycle, time, EventKind::ControlledStop, reason.name());
    }

    /// Solve times (µs) of the cycles that solved the OCP, in cycle order: braking cycles (a
    /// controlled stop, or the stop after the last segment) solve none.
    pub fn solve_times_us(&self) -> Vec<f64> {
        self.cycles
            .iter()
            .filter(|c| !c.braking)
            .map(|c| c.solve_time_us)
            .collect()
    }
}

/// Everything the closed loop needs besides the controller.
pub struct Plant<'a> {
    /// The simulated robot.
    pub robot: &'a mut SimulatedRobot,
    /// The distance sensor on the print head.
    pub sensor: &'a mut DistanceSensor,
    /// The true surface (the sensor measures it; the controller's path was built on an estimate).
    pub surface: &'a ForearmSurface,
    /// A sudden move of the true surface during the run, if any.
    pub surface_shift: Option<SurfaceShift>,
    /// When the nozzle is too close to, or inside, the true surface.
    pub contact: SurfaceContactRule,
    /// The skin model of the controller's skin guard, if it has one: moved with the surface
    /// shift, so that the guard sees the true skin.
    pub skin: Option<SharedSkin>,
}

/// Runs the closed loop until the path is completed or the run is stopped, and the robot then
/// brought to rest, calling `progress` with the fraction of the path done after every cycle.
///
/// The `stop_rule` is checked after every cycle, and `max_cycles` cycles end the run as
/// [`StopReason::MaxDuration`]: either way the controller then brakes to rest
/// ([`PpfcController::brake`]) and the log reports `stopped_safely` once the command is zero.
/// After the last segment is reached the controller brakes the same way (no stop reason), so
/// every run ends with a zero command ([`ClosedLoopLog::at_rest`]).
/// An implausible joint reading ([`crate::MeasurementGuard`]) and a violation of the
/// [`SurfaceContactRule`] (the nozzle inside the skin, or closer to it than the minimum layer
/// height) stop the run the same way ([`StopReason::ImplausibleMeasurement`],
/// [`StopReason::SurfaceContact`]).
/// Every fallback, time limit, limit-stage action, sensor dropout, rejected outlier, surface
/// shift, implausible reading, contact and stop is counted in [`ClosedLoopLog::events`].
///
/// # Errors
/// What [`PpfcController::step`] returns.
pub fn run_closed_loop<S: Solver>(
    controller: &mut PpfcController<S>,
    plant: Plant<'_>,
    stop_rule: StopRule,
    max_cycles: usize,
    progress: &mut dyn FnMut(f64),
) -> Result<ClosedLoopLog, PpfcError> {
    let mut log = ClosedLoopLog::default();
    run_closed_loop_into(controller, plant, stop_rule, max_cycles, progress, &mut log)?;
    Ok(log)
}

/// [`run_closed_loop`] writing into `log`, which is emptied first with its allocation kept (a
/// soak reuses one log over many runs).
///
/// # Errors
/// What [`PpfcController::step`] returns; `log` then holds the cycles before the error.
pub fn run_closed_loop_into<S: Solver>(
    controller: &mut PpfcController<S>,
    plant: Plant<'_>,
    stop_rule: StopRule,
    max_cycles: usize,
    progress: &mut dyn FnMut(f64),
    log: &mut ClosedLoopLog,
) -> Result<(), PpfcError> {
    let mut go_on = |fraction| {
        progress(fraction);
        ControlFlow::Continue(())
    };
    // `go_on` never breaks, so the run is never interrupted: its flow is always `Continue`.
    let _always_continued =
        run_closed_loop_until(controller, plant, stop_rule, max_cycles, &mut go_on, log)?;
    Ok(())
}

/// [`run_closed_loop_into`] whose `progress` may end the run early (an interrupted program):
/// when it returns [`ControlFlow::Break`] after a cycle, the run ends there, with the cycles so far
/// in `log` and the simulated robot not brought to rest, and `Break` is returned.
///
/// # Errors
/// As [`run_closed_loop_into`].
pub fn run_closed_loop_until<S: Solver>(
    controller: &mut PpfcController<S>,
    plant: Plant<'_>,
    stop_rule: StopRule,
    max_cycles: usize,
    progress: &mut dyn FnMut(f64) -> ControlFlow<()>,
    log: &mut ClosedLoopLog,
) -> Result<ControlFlow<()>, PpfcError> {
    let chain = controller.problem().chain().clone();
    let path = controller.problem().path().clone();
    let dt = controller.problem().parameters().dt;
    let n = chain.dof();
    let mut measured = vec![0.0; n];
    let mut measured_kinematics: KinematicsWorkspace = chain.workspace();
    let mut true_kinematics: KinematicsWorkspace = chain.workspace();
    log.dt = dt;
    log.dof = n;
    log.cycles.clear();
    log.joint_positions.clear();
    log.joint_commands.clear();
    log.completed = false;
    log.stop_reason = None;
    log.stopped_safely = false;
    log.at_rest = false;
    log.events.clear();
    let mut monitor = ProgressMonitor::new(stop_rule);
    let mut shifted = false;
    let mut skin_offset = Vector3::zeros();
    let mut segment = 0;
    let max_braking_cycles = (MAX_BRAKING_TIME / dt).ceil() as usize;
    let mut braking_cycles = 0;
    for cycle in 0.. {
        let started = Instant::now();
        let time = cycle as f64 * dt;
        if log.stop_reason.is_none() && !log.completed && cycle >= max_cycles {
            log.stop(cycle, time, StopReason::MaxDuration);
        }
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
        // A translated surface seen from the nozzle is the original seen from nozzle − offset.
        let offset = plant
            .surface_shift
            .map_or_else(Vector3::zeros, |s| s.offset_at(time));
        if !shifted && offset != Vector3::zeros() {
            shifted = true;
            log.events.record(cycle, time, EventKind::SurfaceShift, "");
        }
        if offset != skin_offset {
            skin_offset = offset;
            if let Some(skin) = &plant.skin {
                skin.set(
                    plant
                        .surface
                        .transformed(&Translation3::from(offset).into()),
                );
            }
        }
        let sensed = nozzle - offset;
        let true_layer_height = plant.sensor.true_distance(plant.surface, &sensed, &axis);
        let measured_layer_height = plant.sensor.measure(plant.surface, &sensed, &axis);
        match (true_layer_height, measured_layer_height) {
            (None, _) => log
                .events
                .record(cycle, time, EventKind::SensorOutOfRange, ""),
            (Some(_), None) => log.events.record(cycle, time, EventKind::SensorDropout, ""),
            (Some(_), Some(_)) => {}
        }
        let depth = SurfaceContactRule::depth(plant.surface.implicit(&sensed));
        let contact = plant
            .contact
            .violation(time, true_layer_height, depth > 0.0);
        match contact {
            Some(Contact::Penetration) => {
                log.events
                    .record(cycle, time, EventKind::SurfacePenetration, "")
            }
            Some(Contact::TooClose) => {
                log.events
                    .record(cycle, time, EventKind::SurfaceContact, "")
            }
            None => {}
        }
        if contact.is_some() && log.stop_reason.is_none() && !log.completed {
            log.stop(cycle, time, StopReason::SurfaceContact);
        }
        let mut record = CycleRecord {
            time,
            tool_position: *measured_kinematics.position(),
            tool_axis: measured_kinematics.tool_axis(),
            true_position: nozzle,
            true_layer_height,
            measured_layer_height,
            penetration: depth,
            lateral_distance: 0.0,
            implausible: false,
            tracked_segment: segment,
            arc_length: 0.0,
            solve_time_us: 0.0,
            outer_iterations: 0,
            iterations: 0,
            converged: false,
            fallback: false,
            normal_speed: 0.0,
            limited: false,
            braking: false,
            cycle_time_us: 0.0,
            preparation_time_us: 0.0,
        };
        let limit_action = if log.stop_reason.is_some() || log.completed {
            // After a contact, the nozzle first backs away from the skin until it is clear by
            // twice the minimum layer height, then brakes: clear by its distance to the skin
            // (the implicit function) as well as along the tool axis, which may not point at the
            // skin at all.
            let clear = 2.0 * plant.contact.min_layer_height;
            let too_close = plant.surface.implicit(&sensed) < clear
                || true_layer_height.is_some_and(|h| h < clear);
            // Away from the skin: its outward normal under the nozzle, from the surface model
            // (the true surface, as the cell's registered model stands for it), never −n.
            let away = plant.surface.outward_normal_near(&sensed);
            let action = match away {
                Some(away) if log.stop_reason == Some(StopReason::SurfaceContact) && too_close => {
                    controller.retract(&measured, RETRACT_SPEED, &away)?
                }
                _ => controller.brake(&measured)?,
            };
            braking_cycles += 1;
            let (k, lambda) = path.closest_segment(&record.tool_position, segment);
            segment = k;
            record.tracked_segment = k;
            record.arc_length = path.arc_length(k, lambda);
            record.braking = true;
            action
        } else {
            let report = controller.step(&measured, measured_layer_height)?;
            if let Some(r) = report.mode_loop {
                record.outer_iterations = r.outer_iterations;
                record.iterations = r.total_iterations;
                record.converged = r.solve.status.is_converged();
            } else if let Some(c) = report.cycle {
                // A real-time iteration: one solver call, no Algorithm 2 loop.
                record.outer_iterations = 1;
                record.iterations = c.iterations;
                record.converged = c.status.is_converged();
            }
            segment = report.tracked_segment;
            record.tracked_segment = segment;
            record.lateral_distance = report.lateral_distance;
            if let Some(reason) = report.implausible {
                record.implausible = true;
                log.events.record(
                    cycle,
                    time,
                    EventKind::ImplausibleMeasurement,
                    reason.name(),
                );
                log.stop(cycle, time, StopReason::ImplausibleMeasurement);
            }
            record.arc_length = path.arc_length(segment, report.abscissa);
            record.solve_time_us = report.solve_time.as_secs_f64() * 1e6;
            record.fallback = report.fallback;
            record.normal_speed = report.normal_speed;
            if report.fallback {
                log.events
                    .record(cycle, time, EventKind::SolverFallback, "");
            }
            if report.skin_guarded {
                log.events.record(cycle, time, EventKind::SkinGuard, "");
            }
            if report.time_limited {
                log.events
                    .record(cycle, time, EventKind::SolverTimeLimit, "");
            }
            match report.feedback {
                GateDecision::Rejected => {
                    log.events
                        .record(cycle, time, EventKind::OutlierRejected, "")
                }
                GateDecision::Reacquired => {
                    log.events
                        .record(cycle, time, EventKind::ReadingReacquired, "")
                }
                GateDecision::Accepted | GateDecision::Missing => {}
            }
            log.completed = report.completed;
            if !log.completed && log.stop_reason.is_none() {
                if let Some(reason) = monitor.update(
                    time,
                    record.arc_length,
                    report.lateral_distance,
                    report.fallback,
                ) {
                    log.stop(cycle, time, reason);
                }
            }
            report.limit_action
        };
        record.limited = limit_action != LimitAction::default();
        for (happened, kind) in [
            (limit_action.scaled, EventKind::LimitScaled),
            (limit_action.clamped, EventKind::LimitClamped),
            (limit_action.non_finite, EventKind::LimitNonFinite),
        ] {
            if happened {
                log.events.record(cycle, time, kind, "");
            }
        }
        log.joint_positions
            .extend_from_slice(plant.robot.positions());
        log.joint_commands.extend_from_slice(controller.command());
        let flow = progress(record.arc_length / path.length());
        // At rest: a zero command, and the simulated joints, which follow it through a lag, no
        // longer moving either.
        let at_rest = record.braking
            && controller.at_rest()
            && plant
                .robot
                .velocities()
                .iter()
                .all(|v| v.abs() <= REST_SPEED);
        if at_rest {
            log.at_rest = true;
            log.stopped_safely = log.stop_reason.is_some();
            log.events.record(cycle, time, EventKind::StoppedAtRest, "");
        }
        plant.robot.advance(controller.command(), dt);
        // The command is sent: the preparation of the next real-time iteration runs now.
        if !record.braking {
            if let Some(preparation) = controller.prepare_next() {
                record.preparation_time_us = preparation.as_secs_f64() * 1e6;
            }
        }
        record.cycle_time_us = started.elapsed().as_secs_f64() * 1e6;
        log.cycles.push(record);
        if flow.is_break() {
            return Ok(ControlFlow::Break(()));
        }
        if at_rest || braking_cycles >= max_braking_cycles {
            break;
        }
    }
    Ok(ControlFlow::Continue(()))
}
