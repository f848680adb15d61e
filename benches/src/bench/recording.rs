//! Recording the OCP states along the closed-loop experiment.

use std::sync::Arc;

use mpc_core::Shift;
use mpc_kinematics::Chain;
use mpc_solvers::{AnySolver, SolverKind};

use crate::bench::OcpSnapshot;
use ppfc::experiment::DistanceSensor;
use ppfc::ProgressMonitor;
use ppfc::{
    ControllerSettings, DesiredPath, ExperimentSetup, PpfcController, PpfcError, PpfcParameters,
    PpfcProblem, ScenarioConfig, SimulatedRobot, StopReason,
};

/// The OCP data of every cycle of a closed-loop run of a scenario with PG-SQP, and what is needed
/// to rebuild its problem (at the scenario's horizon).
///
/// The run is the one [`ppfc::run_scenario`] performs (same set-up, same order of measurement,
/// control and plant update, same seeds, same stop rule; the braking after a stop is not
/// recorded) except that the solves have no wall-time budget, so the recorded states do not
/// depend on the machine's load. It is driven cycle by cycle so each
/// cycle's OCP data can be read off the controller: q₀ is the measured q, q̇₀ the controller's PPFC velocity before the
/// cycle, u₀ and the warm start the previous solution (its first stage, and shifted), k₀ the
/// segment the cycle tracked.
#[derive(Debug, Clone)]
pub struct StateRecording {
    chain: Chain,
    path: Arc<DesiredPath>,
    parameters: PpfcParameters,
    settings: ControllerSettings,
    snapshots: Vec<OcpSnapshot>,
    completed: bool,
    stop_reason: Option<StopReason>,
}

impl StateRecording {
    /// Runs the closed loop of `config` with PG-SQP (whatever solver the config names) for at most
    /// `max_cycles` cycles (default: until the path is completed, the stop rule stops the run or
    /// the scenario's `run.max_duration` ends), snapshotting every cycle.
    ///
    /// # Errors
    /// What setting up the scenario or a control cycle returns.
    pub fn record(config: &ScenarioConfig, max_cycles: Option<usize>) -> Result<Self, PpfcError> {
        let ExperimentSetup {
            chain,
            surface,
            path,
            start: q_start,
            ..
        } = ExperimentSetup::new(config)?;
        let mut settings = config.controller_settings()?;
        settings.solver.time_limit = None;
        // Recorded with PG-SQP to convergence, whatever the scenario's solver.
        settings.real_time_iteration = false;
        let parameters = config.controller;
        let problem = PpfcProblem::new(chain.clone(), path.clone(), parameters)?;
        let mut controller = PpfcController::new(
            problem,
            AnySolver::new(SolverKind::PgSqp),
            Box::new(config.layer_height),
            settings,
        )?;
        let dt = parameters.dt;
        let mut robot = SimulatedRobot::new(config.plant, &q_start, dt)?;
        let mut sensor = DistanceSensor::new(&config.sensor)?;
        let cycles = max_cycles.unwrap_or((config.run.max_duration / dt).ceil() as usize);

        let n = chain.dof();
        let mut measured = vec![0.0; n];
        let mut true_kinematics = chain.workspace();
        let mut snapshots = Vec::with_capacity(cycles.min(1 << 16));
        let mut completed = false;
        let mut stopped = None;
        let mut monitor = ProgressMonitor::new(config.stop_rule);
        for cycle in 0..cycles {
            robot.measure(&mut measured);
            chain
                .update(robot.positions(), &mut true_kinematics)
                .map_err(|e| PpfcError::InvalidState {
                    what: "robot joints",
                    reason: e.to_string(),
                })?;
            let nozzle = *true_kinematics.position();
            let axis = true_kinematics.tool_axis();
            let layer_height = sensor.measure(&surface, &nozzle, &axis);
            let qdot0 = controller.ppfc_velocity().to_vec();
            let mut warm_start = controller.solution().to_vec();
            let u0 = warm_start[..n].to_vec();
            controller.problem().shift(&mut warm_start);
            let report = controller.step(&measured, layer_height)?;
            snapshots.push(OcpSnapshot {
                cycle,
                q0: measured.clone(),
                qdot0,
                u0,
                k0: report.tracked_segment,
                warm_start,
                solution: controller.solution().to_vec(),
            });
            if report.completed {
                completed = true;
                break;
            }
            let arc_length = path.arc_length(report.tracked_segment, report.abscissa);
            stopped = monitor.update(
                cycle as f64 * dt,
                arc_length,
                report.lateral_distance,
                report.fallback,
            );
            if stopped.is_some() {
                break;
            }
            robot.advance(controller.command(), dt);
        }
        // Without a cycle cap, a loop that ran out ended at the scenario's max_duration.
        let stop_reason = match stopped {
            None if !completed && max_cycles.is_none() => Some(StopReason::MaxDuration),
            other => other,
        };
        Ok(Self {
            chain,
            path,
            parameters,
            settings,
            snapshots,
            completed,
            stop_reason,
        })
    }

    /// One snapshot per recorded cycle, in order.
    pub fn snapshots(&self) -> &[OcpSnapshot] {
        &self.snapshots
    }

    /// Whether the run completed the path.
    pub fn completed(&self) -> bool {
        self.completed
    }

    /// Why the run stopped before completing the path: the stop rule's reason, or
    /// [`StopReason::MaxDuration`] when the scenario's `run.max_duration` ran out; `None` when
    /// the path was completed or the `max_cycles` cap ended the recording.
    pub fn stop_reason(&self) -> Option<StopReason> {
        self.stop_reason
    }

    /// The robot chain (with the print head).
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The path handed to the controller.
    pub fn path(&self) -> &Arc<DesiredPath> {
        &self.path
    }

    /// The OCP parameters of the run (its horizon is the recorded one).
    pub fn parameters(&self) -> &PpfcParameters {
        &self.parameters
    }

    /// The controller settings of the run (without a wall-time budget).
    pub fn controller_settings(&self) -> &ControllerSettings {
        &self.settings
    }

    /// The run's OCP (the state is set per snapshot by the caller).
    ///
    /// # Errors
    /// What [`PpfcProblem::new`] returns (nothing for the parameters the run was recorded with).
    pub fn problem(&self) -> Result<PpfcProblem, PpfcError> {
        PpfcProblem::new(self.chain.clone(), self.path.clone(), self.parameters)
    }

    /// Sets `problem`'s state to snapshot `index`.
    ///
    /// # Errors
    /// [`PpfcError::InvalidState`] (cannot happen for a snapshot of this recording).
    pub fn set_state(&self, problem: &mut PpfcProblem, index: usize) -> Result<(), PpfcError> {
        let s = &self.snapshots[index];
        problem.set_state(&s.q0, &s.qdot0, &s.u0, s.k0)
    }

    /// `count` snapshot indices spread evenly over the run, skipping cycle 0 (whose warm start is
    /// all zeros and which has no previous cycle); every index when `count` is larger.
    pub fn select(&self, count: usize) -> Vec<usize> {
        spread(self.snapshots.len(), count)
    }
}

/// `count` indices spread evenly over `1..len` (all of them when there are fewer).
fn spread(len: usize, count: usize) -> Vec<usize> {
    let available = len.saturating_sub(1);
    if count >= available {
        return (1..len).collect();
    }
    (0..count).map(|i| 1 + i * available / count).collect()
}

#[cfg(test)]
mod tests {
    use mpc_core::{ModeLoop, Problem};

    use super::*;

    /// Solving a snapshot's OCP again from its warm start gives the controller's solution: the
    /// snapshot holds exactly the data the controller solved from.
    #[test]
    fn snapshots_replay_to_the_controllers_solutions() {
        let recording = StateRecording::record(&ScenarioConfig::default(), Some(40)).unwrap();
        assert_eq!(recording.snapshots().len(), 40);
        assert!(!recording.completed());
        let mut problem = recording.problem().unwrap();
        let mut workspace = problem.workspace();
        let settings = recording.controller_settings();
        assert_eq!(settings.solver.time_limit, None);
        let mut solver = AnySolver::new(SolverKind::PgSqp);
        let mut mode_loop = ModeLoop::new();
        for index in [1, 17, 39] {
            let snapshot = &recording.snapshots()[index];
            assert_eq!(snapshot.cycle, index);
            assert_eq!(snapshot.u0, recording.snapshots()[index - 1].solution[..7]);
            recording.set_state(&mut problem, index).unwrap();
            let mut mu = snapshot.warm_start.clone();
            mode_loop
                .run(
                    &mut problem,
                    &mut workspace,
                    &mut solver,
                    &mut mu,
                    &settings.solver,
                    &settings.mode_loop,
                )
                .unwrap();
            let gap = mu
                .iter()
                .zip(&snapshot.solution)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(gap < 1e-6, "cycle {index}: solutions differ by {gap}");
        }
    }

    #[test]
    fn recordings_are_reproducible_and_seeded() {
        let config = ScenarioConfig::default();
        let first = StateRecording::record(&config, Some(6)).unwrap();
        let again = StateRecording::record(&config, Some(6)).unwrap();
        assert_eq!(first.snapshots(), again.snapshots());
        let mut reseeded = config.clone();
        reseeded.plant.seed += 1;
        let other = StateRecording::record(&reseeded, Some(6)).unwrap();
        assert_ne!(first.snapshots()[1].q0, other.snapshots()[1].q0);
    }

    #[test]
    fn the_stop_rule_ends_a_recording_as_it_ends_the_run() {
        let mut config = ScenarioConfig::default();
        // Progress of 1 m is impossible: the rule stops the run at the first cycle 0.045 s or
        // more after cycle 0, cycle 5 (∆t = 10 ms), which is the last one recorded.
        config.stop_rule.min_progress = 1.0;
        config.stop_rule.no_progress_time = 0.045;
        let recording = StateRecording::record(&config, Some(100)).unwrap();
        assert_eq!(recording.stop_reason(), Some(StopReason::NoProgress));
        assert!(!recording.completed());
        assert_eq!(recording.snapshots().len(), 6);
        let unlimited = StateRecording::record(&ScenarioConfig::default(), Some(10)).unwrap();
        assert_eq!(unlimited.stop_reason(), None);
        assert_eq!(unlimited.snapshots().len(), 10);
    }

    #[test]
    fn spread_covers_the_run_without_cycle_zero() {
        assert_eq!(spread(5, 10), [1, 2, 3, 4]);
        assert_eq!(spread(11, 5), [1, 3, 5, 7, 9]);
        assert_eq!(spread(1, 3), Vec::<usize>::new());
    }
}
