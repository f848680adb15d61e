//! The overall control scheme of Fig. 4.

use std::time::{Duration, Instant};

use mpc_core::{
    CycleReport, DiscreteModes, ModeLoopReport, ModeLoopSettings, ModeLoopStop, Problem,
    RecedingHorizon, RunStatistics, SolveStatus, Solver, SolverSettings,
};
use mpc_kinematics::{JointLimits, KinematicsWorkspace};
use nalgebra::Vector3;

use crate::decoupling::{normal_translation, remove_normal_translation};
use crate::external_controller::ExternalController;
use crate::limit_stage::{LimitAction, LimitStage};
use crate::measurement_guard::{Implausible, MeasurementGuard, MeasurementGuardSettings};
use crate::reading_gate::{GateDecision, ReadingGate, ReadingGateSettings};
use crate::skin_guard::{SkinGuard, SkinModel};
use ppfc_ocp::PpfcError;
use ppfc_ocp::{PathProgress, PathProgressSettings};
use ppfc_ocp::{PpfcProblem, PpfcWorkspace};

/// Settings of the control scheme around the OCP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerSettings {
    /// Settings of each inner solve (its `time_limit` bounds the whole Algorithm 2 loop).
    pub solver: SolverSettings,
    /// Settings of the Algorithm 2 loop.
    pub mode_loop: ModeLoopSettings,
    /// Fraction of each joint limit the final limit stage allows. Default 0.98.
    pub limit_margin: f64,
    /// Delay (s) between a command and the joints' response that the limit stage's stopping
    /// curve allows for (a lag's time constant plus the latency). Default 0.
    pub response_delay: f64,
    /// Distance (rad) the limit stage keeps every joint inside its position range, for the noise
    /// of the measured positions. Default 1e-4 rad (50 times the default scenario's 2 µrad
    /// encoder noise).
    pub position_margin: f64,
    /// When the path counts as completed, which segments count as visited, and how far the
    /// tracked segment may move in one cycle.
    pub progress: PathProgressSettings,
    /// Plausibility checks on the measured joint positions.
    pub measurement: MeasurementGuardSettings,
    /// Whether block (c) removes the PPFC's tool translation along n. Default `true`; switch it
    /// off only to study its effect (without it the k_q̇ term lets the tool dive into the
    /// surface, see the errata's notes).
    pub project_normal_translation: bool,
    /// Outlier rejection on the external controller's feedback.
    pub reading_gate: ReadingGateSettings,
    /// Real-time iterations: block (a) takes one solver call per cycle without the Algorithm 2
    /// loop, on the modes of the prediction made in [`PpfcController::prepare_next`] (the
    /// preparation phase the caller runs after sending each command). Use it with a solver that
    /// has a preparation phase (`mpc_solvers::RealTimeIteration`, `[solver] name = "rti"`).
    /// Default `false`: every cycle is solved to convergence through Algorithm 2.
    pub real_time_iteration: bool,
}

impl Default for ControllerSettings {
    fn default() -> Self {
        Self {
            solver: SolverSettings::default()
                .with_tolerance(1e-6)
                .with_max_iterations(50)
                .with_time_limit(Some(Duration::from_millis(8))),
            mode_loop: ModeLoopSettings::default().with_step_tolerance(1e-6),
            limit_margin: 0.98,
            response_delay: 0.0,
            position_margin: 1e-4,
            progress: PathProgressSettings::default(),
            measurement: MeasurementGuardSettings::default(),
            project_normal_translation: true,
            reading_gate: ReadingGateSettings::default(),
            real_time_iteration: false,
        }
    }
}

/// What one control cycle did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepReport {
    /// The Algorithm 2 report (`None` when the solve returned a set-up error, and with
    /// real-time iterations, which take no Algorithm 2 loop).
    pub mode_loop: Option<ModeLoopReport>,
    /// The runner's report of the solve (`None` when it returned a set-up error): status,
    /// iterations, cost, violation, whether it fell back.
    pub cycle: Option<CycleReport>,
    /// Wall time of the OCP solve, Algorithm 2 loop included.
    pub solve_time: Duration,
    /// Whether the shifted previous solution (projected onto the bounds) replaced the solve:
    /// a set-up error, a status that is not usable, a non-finite µ, or a constraint violation
    /// beyond the solver's `constraint_tolerance` larger than the fallback's (see
    /// [`RecedingHorizon`]).
    pub fallback: bool,
    /// Whether the solve ran out of its wall-time budget.
    pub time_limited: bool,
    /// What the reading gate did with the external controller's feedback.
    pub feedback: GateDecision,
    /// The segment k0 tracked after Algorithm 1 on the measured tool position.
    pub tracked_segment: usize,
    /// λ of the measured tool position on the tracked segment (m).
    pub abscissa: f64,
    /// Lateral distance (m) of the measured tool position to the tracked segment's plane Π_k.
    pub lateral_distance: f64,
    /// Whether Algorithm 1 was held back from moving the tracked point further than the tool
    /// could have travelled.
    pub jump_limited: bool,
    /// Whether the end of the path has been reached with every segment visited.
    pub completed: bool,
    /// Why the measured joint positions were refused (`None`: accepted). A refused reading is not
    /// solved on: the cycle brakes instead, as [`PpfcController::brake`] does.
    pub implausible: Option<Implausible>,
    /// The tool speed along n commanded by the external controller (m/s).
    pub normal_speed: f64,
    /// What the limit stage did.
    pub limit_action: LimitAction,
    /// Whether the [`SkinGuard`] cut the command's approach to the skin.
    pub skin_guarded: bool,
}

/// The scheme of Fig. 4 around a [`PpfcProblem`] and any [`Solver`]:
/// (a) the PPFC solved from the measured state through Algorithm 2, warm-started from the shifted
/// previous solution, by the generic [`RecedingHorizon`] runner (which falls back to the shifted
/// previous solution, projected onto the bounds, when a solve cannot be applied); (b) u₁
/// integrated into q̇′_f; (c) q̇′_f projected so that nᵀJ_p q̇_f = 0;
/// (d) an [`ExternalController`] moving the tool along n only, its feedback passed through a
/// [`ReadingGate`] that rejects outliers; then, with a skin model
/// ([`PpfcController::with_skin_model`]), the [`SkinGuard`], and the final [`LimitStage`].
/// [`PpfcController::brake`] replaces a cycle by one of a controlled stop.
///
/// The OCP's initial state is x₀ = [q_measured; q̇_f,prev]: the measured joint positions and the
/// velocity the PPFC itself last commanded (the integrator state of block (b)); the external
/// controller's velocity is not the PPFC's to compensate, and the joint velocity measurement is
/// neither needed nor noise-free.
///
/// # Allocation
/// Buffers of the problem's size at construction; [`PpfcController::step`] does not allocate
/// (solvers allocate only on their first solve of a size).
pub struct PpfcController<S: Solver> {
    problem: PpfcProblem,
    workspace: PpfcWorkspace,
    runner: RecedingHorizon<S>,
    settings: ControllerSettings,
    external: Box<dyn ExternalController + Send>,
    limit_stage: LimitStage,
    gate: ReadingGate,
    guard: MeasurementGuard,
    skin_guard: Option<SkinGuard>,
    progress: PathProgress,
    brake_positions: Vec<f64>,
    kinematics: KinematicsWorkspace,
    ppfc_velocity: Vec<f64>,
    previous_input: Vec<f64>,
    /// The joint positions of the last cycle that solved (rad), for the predicted next state.
    last_measured: Vec<f64>,
    /// The predicted next joint positions of the preparation (rad).
    predicted: Vec<f64>,
    /// The modes of the last preparation and whether it is waiting for its cycle.
    prepared_modes: Vec<usize>,
    prepared: bool,
    /// Whether the last cycle solved the OCP (a preparation follows only such a cycle).
    solved_last: bool,
    external_velocity: Vec<f64>,
    scratch: Vec<f64>,
    command: Vec<f64>,
}

impl<S: Solver> PpfcController<S> {
    /// Builds the scheme. The robot starts at rest on segment 0.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] for a limit margin outside (0, 1], a response delay that
    /// is negative or not finite, bad solver, reading-gate, measurement or progress settings.
    pub fn new(
        problem: PpfcProblem,
        solver: S,
        external: Box<dyn ExternalController + Send>,
        settings: ControllerSettings,
    ) -> Result<Self, PpfcError> {
        settings.solver.validate()?;
        settings.mode_loop.validate()?;
        settings.reading_gate.validate()?;
        settings.measurement.validate()?;
        let p = &settings.progress;
        for (field, value) in [
            ("progress.completion_tolerance", p.completion_tolerance),
            ("progress.visit_tolerance", p.visit_tolerance),
            ("progress.jump_allowance", p.jump_allowance),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PpfcError::InvalidParameter {
                    field,
                    reason: format!("must be finite and ≥ 0 m, got {value}"),
                });
            }
        }
        let (n, horizon) = (problem.dof(), problem.horizon());
        // The scheme's own stop rule judges progress along the path (a stalled or lost tool,
        // repeated fallbacks), so the runner's idle limit is off.
        let mut runner = RecedingHorizon::new(solver, settings.solver)
            .with_mode_loop(settings.mode_loop)
            .with_idle_limit(None);
        runner.set_warm_start(&vec![0.0; problem.dimension()])?;
        let limits = problem.chain().limits().clone();
        let dt = problem.parameters().dt;
        Ok(Self {
            workspace: problem.workspace(),
            kinematics: problem.chain().workspace(),
            limit_stage: LimitStage::new(limits.clone(), settings.limit_margin)?
                .with_response_delay(settings.response_delay, dt)?
                .with_position_margin(settings.position_margin)?,
            guard: MeasurementGuard::new(limits, settings.measurement),
            skin_guard: None,
            progress: PathProgress::new(settings.progress),
            brake_positions: vec![0.0; n],
            gate: ReadingGate::new(settings.reading_gate),
            problem,
            runner,
            settings,
            external,
            ppfc_velocity: vec![0.0; n],
            previous_input: vec![0.0; n],
            last_measured: vec![0.0; n],
            predicted: vec![0.0; n],
            prepared_modes: vec![0; horizon],
            prepared: false,
            solved_last: false,
            external_velocity: vec![0.0; n],
            scratch: vec![0.0; n],
            command: vec![0.0; n],
        })
    }

    /// The scheme with a [`SkinGuard`] on `model`: from the next [`PpfcController::step`] on,
    /// every command whose tool velocity approaches the skin faster than the barrier allows is
    /// corrected before the limit stage (its rate from ∆t and the settings' `response_delay`).
    /// A set-up call.
    pub fn with_skin_model(mut self, model: Box<dyn SkinModel + Send>) -> Self {
        let dt = self.problem.parameters().dt;
        self.skin_guard = Some(SkinGuard::new(model, dt, self.settings.response_delay));
        self
    }

    /// Replaces the joint limits everywhere the controller uses them, without rebuilding the
    /// chain: the OCP's bounds ([`PpfcProblem::set_joint_limits`]), the limit stage every command
    /// passes (velocity, acceleration and jerk, and the stopping curve at the position limits)
    /// and the plausibility checks on the readings. Positions in rad (±∞ for a continuous
    /// joint), velocities rad/s, accelerations rad/s², jerks rad/s³. A set-up call: it
    /// allocates.
    ///
    /// # Errors
    /// [`PpfcError::InvalidParameter`] naming the table and joint (see
    /// [`PpfcProblem::set_joint_limits`] and [`LimitStage::new`]); nothing changes then.
    pub fn set_joint_limits(&mut self, limits: &JointLimits) -> Result<(), PpfcError> {
        let dt = self.problem.parameters().dt;
        let limit_stage = LimitStage::new(limits.clone(), self.settings.limit_margin)?
            .with_response_delay(self.settings.response_delay, dt)?
            .with_position_margin(self.settings.position_margin)?;
        self.problem.set_joint_limits(limits)?;
        self.limit_stage = limit_stage;
        self.guard.set_limits(limits.clone());
        Ok(())
    }

    /// The OCP.
    pub fn problem(&self) -> &PpfcProblem {
        &self.problem
    }

    /// The solver.
    pub fn solver(&self) -> &S {
        self.runner.solver()
    }

    /// Totals of the OCP solves so far (cycles solved, converged, fallbacks, iterations, solve
    /// times); cycles that braked or retracted without solving, and solves that returned a
    /// set-up error (reported as a fallback in their [`StepReport`]), are not counted.
    pub fn statistics(&self) -> &RunStatistics {
        self.runner.statistics()
    }

    /// The joint velocity command of the last step (rad/s).
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// The PPFC's part q̇_f of the last command, after block (c) (rad/s).
    pub fn ppfc_velocity(&self) -> &[f64] {
        &self.ppfc_velocity
    }

    /// The last solution µ* (rad/s²).
    pub fn solution(&self) -> &[f64] {
        self.runner.solution()
    }

    /// One control cycle from the measured joint positions `q` (rad) and the external
    /// controller's feedback (here the measured layer height h_m in m, `None` on a dropout).
    /// The command to send is [`PpfcController::command`]: always finite and within the
    /// robot's velocity, acceleration and jerk limits (see [`LimitStage`]).
    ///
    /// A reading that is not finite, lies beyond a joint's range by more than the tolerance, or
    /// moved more than the joint can since the last accepted one ([`MeasurementGuard`]) is not
    /// solved on: the cycle brakes as [`PpfcController::brake`] does with a refused reading, and
    /// the report names the reason ([`StepReport::implausible`]).
    ///
    /// # Errors
    /// [`PpfcError::InvalidState`] when `q` does not have one entry per joint; the previous
    /// command is then kept.
    pub fn step(&mut self, q: &[f64], feedback: Option<f64>) -> Result<StepReport, PpfcError> {
        let dt = self.problem.parameters().dt;
        self.check_length(q)?;
        if let Err(reason) = self.guard.check(q, dt) {
            let limit_action = self.brake_blind()?;
            return Ok(StepReport {
                mode_loop: None,
                cycle: None,
                solve_time: Duration::ZERO,
                fallback: false,
                time_limited: false,
                feedback: GateDecision::Missing,
                tracked_segment: self.progress.segment(),
                abscissa: 0.0,
                lateral_distance: 0.0,
                jump_limited: false,
                completed: false,
                normal_speed: 0.0,
                limit_action,
                implausible: Some(reason),
                skin_guarded: false,
            });
        }
        let chain = self.problem.chain();
        chain
            .update(q, &mut self.kinematics)
            .map_err(|e| PpfcError::InvalidState {
                what: "measured q",
                reason: e.to_string(),
            })?;
        let position = *self.kinematics.position();
        let axis = self.kinematics.tool_axis();
        let progress = self.progress.update(self.problem.path(), &position);
        let k0 = progress.segment;

        // (a) the OCP from x0 = [q; q̇_f,prev], warm-started from the shifted solution.
        self.problem
            .set_state(q, &self.ppfc_velocity, &self.previous_input, k0)?;
        let start = Instant::now();
        let cycle = if self.settings.real_time_iteration {
            // One solver call on the modes of the preparation (set_state froze them at k0).
            // Valid by construction (the problem's own modes of the preparation); were they not,
            // the modes would stay frozen at k0.
            if std::mem::replace(&mut self.prepared, false) {
                self.problem.set_modes(&self.prepared_modes).ok();
            }
            self.runner.step(&self.problem, &mut self.workspace)
        } else {
            self.runner
                .step_with_modes(&mut self.problem, &mut self.workspace)
        }
        .ok();
        let solve_time = start.elapsed();
        self.last_measured.copy_from_slice(q);
        self.solved_last = true;
        let mode_loop = cycle.and_then(|c| c.mode_loop);
        let time_limited = matches!(&mode_loop, Some(r) if r.stop == ModeLoopStop::TimeLimit
            || r.solve.status == SolveStatus::TimeLimit)
            || matches!(&cycle, Some(c) if c.status == SolveStatus::TimeLimit);
        let fallback = cycle.is_none_or(|c| c.fell_back);
        let n = self.command.len();
        // (b) integrate u₁, (c) remove the translation along n.
        let input = self.runner.input();
        self.previous_input.copy_from_slice(&input[..n]);
        for (velocity, u) in self.ppfc_velocity.iter_mut().zip(input) {
            *velocity += u * dt;
        }
        let decoupled = !self.settings.project_normal_translation
            || remove_normal_translation(
                &self.kinematics,
                &axis,
                &mut self.ppfc_velocity,
                &mut self.scratch,
            );
        // (d) the external controller, along n only.
        let (gated, feedback) = self.gate.filter(feedback);
        let normal_speed = self.external.normal_speed(gated, dt);
        let normal_speed = if normal_speed.is_finite() {
            normal_speed
        } else {
            0.0
        };
        let resolved = normal_translation(
            &self.kinematics,
            &axis,
            normal_speed,
            &mut self.external_velocity,
        );
        let finite = self
            .ppfc_velocity
            .iter()
            .chain(&self.external_velocity)
            .all(|v| v.is_finite());
        if !(decoupled && resolved && finite) {
            self.ppfc_velocity.fill(0.0);
            self.external_velocity.fill(0.0);
        }
        for l in 0..n {
            self.command[l] = self.ppfc_velocity[l] + self.external_velocity[l];
        }
        let skin_guarded = self
            .skin_guard
            .as_ref()
            .is_some_and(|g| g.limit(&self.kinematics, &mut self.command, &mut self.scratch));
        let limit_action = self.limit_stage.apply(q, dt, &mut self.command)?;
        if skin_guarded || limit_action != LimitAction::default() {
            // Anti-windup: the integrator follows what was really sent.
            for l in 0..n {
                self.ppfc_velocity[l] = self.command[l] - self.external_velocity[l];
            }
        }
        Ok(StepReport {
            mode_loop,
            cycle,
            solve_time,
            fallback,
            time_limited,
            feedback,
            tracked_segment: k0,
            abscissa: progress.abscissa,
            lateral_distance: progress.lateral_distance,
            jump_limited: progress.jump_limited,
            completed: progress.completed,
            normal_speed,
            limit_action,
            implausible: None,
            skin_guarded,
        })
    }

    /// One cycle of a controlled stop from the measured joint positions `q` (rad): the command is
    /// driven towards zero through the limit stage, which scales the change uniformly, so every
    /// joint decelerates within its velocity, acceleration and jerk limits while the tool keeps
    /// its direction of motion along the path. The OCP is not solved and the external controller
    /// is not used. A reading the [`MeasurementGuard`] refuses counts as unknown positions: every
    /// joint brakes to rest as hard as its limits allow. Repeat until
    /// [`PpfcController::at_rest`].
    ///
    /// # Errors
    /// [`PpfcError::InvalidState`] when `q` does not have one entry per joint; the previous
    /// command is then kept.
    pub fn brake(&mut self, q: &[f64]) -> Result<LimitAction, PpfcError> {
        self.check_length(q)?;
        let dt = self.problem.parameters().dt;
        if self.guard.check(q, dt).is_ok() {
            self.brake_positions.copy_from_slice(q);
        } else {
            self.brake_positions.fill(f64::NAN);
        }
        self.brake_at_positions()
    }

    /// One cycle moving the tool away from the skin at `speed` (m/s) along `away`, the skin's
    /// outward unit normal at the nozzle (base frame; from the cell's surface model), through the
    /// limit stage (so within every joint limit), with no angular velocity: the controlled stop
    /// after the nozzle came too close to the skin, until it is clear (then
    /// [`PpfcController::brake`]). The OCP is not solved. The tool axis n plays no part: it may
    /// point anywhere (a badly calibrated path, a tilted tool), and −n may lead into the skin.
    ///
    /// The target motion is J⁺[s·away; 0], whose tool velocity has a non-negative component along
    /// `away` at any configuration (JJ⁺ is positive semi-definite), reached within the joints'
    /// acceleration and jerk limits. A reading the [`MeasurementGuard`] refuses, and an `away`
    /// that is not finite or not of unit length (within 1e-6), brake instead.
    ///
    /// # Errors
    /// [`PpfcError::InvalidState`] when `q` does not have one entry per joint; the previous
    /// command is then kept.
    pub fn retract(
        &mut self,
        q: &[f64],
        speed: f64,
        away: &Vector3<f64>,
    ) -> Result<LimitAction, PpfcError> {
        self.check_length(q)?;
        let dt = self.problem.parameters().dt;
        let unit = away.iter().all(|v| v.is_finite()) && (away.norm() - 1.0).abs() <= 1e-6;
        if !unit {
            return self.brake(q);
        }
        if self.guard.check(q, dt).is_err() {
            return self.brake_blind();
        }
        let resolved = self.problem.chain().update(q, &mut self.kinematics).is_ok() && {
            let speed = if speed.is_finite() { speed.abs() } else { 0.0 };
            normal_translation(&self.kinematics, away, speed, &mut self.external_velocity)
        };
        if !(resolved && self.external_velocity.iter().all(|v| v.is_finite())) {
            self.external_velocity.fill(0.0);
        }
        self.command.copy_from_slice(&self.external_velocity);
        let action = self.limit_stage.apply(q, dt, &mut self.command)?;
        self.end_solving();
        Ok(action)
    }

    /// One braking cycle with the joint positions unknown (the reading was refused): the limit
    /// stage drives every joint to rest at the hardest braking its limits allow, ignoring the
    /// position limits it can no longer judge.
    fn brake_blind(&mut self) -> Result<LimitAction, PpfcError> {
        self.brake_positions.fill(f64::NAN);
        self.brake_at_positions()
    }

    /// One braking cycle from the joint positions in `brake_positions` (NaN: unknown).
    fn brake_at_positions(&mut self) -> Result<LimitAction, PpfcError> {
        let dt = self.problem.parameters().dt;
        self.command.fill(0.0);
        let action = self
            .limit_stage
            .apply(&self.brake_positions, dt, &mut self.command)?;
        self.end_solving();
        Ok(action)
    }

    /// After a cycle that sent a stopping command without solving the OCP: the integrator of
    /// block (b) follows what was sent, and the OCP's inputs and warm start restart from zero.
    fn end_solving(&mut self) {
        self.ppfc_velocity.copy_from_slice(&self.command);
        self.external_velocity.fill(0.0);
        self.previous_input.fill(0.0);
        self.runner.restart();
        self.prepared = false;
        self.solved_last = false;
    }

    /// The preparation phase of real-time iterations ([`ControllerSettings::real_time_iteration`];
    /// without them it does nothing and returns `None`): run it after sending the command of a
    /// [`PpfcController::step`] and before the next measurement. It predicts the next measured
    /// joint positions as the last ones moved by the command over ∆t, sets the OCP to that state
    /// (the PPFC's own velocity and input are known), shifts the solution, takes the modes K̂ of
    /// its prediction (Algorithm 1 chained along it) and lets the solver prepare its iteration
    /// (for `RealTimeIteration`, the Gauss-Newton stage model and its Riccati factors). Returns
    /// the phase's wall time. Nothing is prepared (`None`) after a cycle that did not solve the
    /// OCP (a brake, a retract, a refused reading); a preparation that cannot be made (the
    /// predicted state refused) leaves the next cycle to prepare itself. No allocation.
    pub fn prepare_next(&mut self) -> Option<Duration> {
        if !(self.settings.real_time_iteration && self.solved_last) {
            return None;
        }
        let start = Instant::now();
        let dt = self.problem.parameters().dt;
        for ((p, q), command) in self
            .predicted
            .iter_mut()
            .zip(&self.last_measured)
            .zip(&self.command)
        {
            *p = q + command * dt;
        }
        let k0 = self.progress.segment();
        self.prepared = self
            .problem
            .set_state(
                &self.predicted,
                &self.ppfc_velocity,
                &self.previous_input,
                k0,
            )
            .is_ok()
            && self
                .runner
                .prepare_next_with_modes(&mut self.problem, &mut self.workspace)
                .is_ok();
        if self.prepared {
            self.prepared_modes.copy_from_slice(self.problem.modes());
        }
        Some(start.elapsed())
    }

    /// Whether the last command was exactly zero (the robot is commanded to rest).
    pub fn at_rest(&self) -> bool {
        self.command.iter().all(|c| *c == 0.0)
    }

    fn check_length(&self, q: &[f64]) -> Result<(), PpfcError> {
        let dof = self.problem.chain().dof();
        if q.len() != dof {
            return Err(PpfcError::InvalidState {
                what: "measured q",
                reason: format!("expected {dof} entries, got {}", q.len()),
            });
        }
        Ok(())
    }
}
