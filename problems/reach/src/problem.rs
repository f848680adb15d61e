//! The NMPC problem: prediction, cost with its adjoint gradient, Gauss-Newton residuals,
//! constraints and discrete modes.

use mpc_core::{
    Constraints, CoreError, CostTerms, DenseMatrix, DiscreteModes, GaussNewton, LinearConstraints,
    Problem, Shift,
};

use crate::arm::{end_effector, end_effector_jacobian, nearest_goal};
use crate::config::{check_goal_modes, finite, validate_goals};
use crate::{ReachConfig, ReachError, Weights};

/// Names of the cost terms, in the order of [`CostTerms::term_name`].
pub const TERM_NAMES: [&str; 3] = ["goal distance", "joint velocity", "input"];

/// A planar N-link arm reaching for the nearest of several goals over a horizon (see the
/// [crate documentation](crate) for the formulation).
///
/// # Layout
/// - Decision vector `µ = [u₁; …; u_hp]`, `m = N·hp` entries, block `i` (0-based) holding the joint
///   accelerations `uᵢ₊₁` (rad/s²) applied during step `i + 1`.
/// - Linear constraint rows, `2N` per step: for step `i` (0-based) rows `2N·i … 2N·i + N − 1` are
///   the joint positions `qᵢ₊₁` (rad), the next `N` rows the joint velocities `q̇ᵢ₊₁` (rad/s).
/// - Gauss-Newton residuals, `2 + 2N` per step: the goal error (x, y), the `N` velocities, the
///   `N` inputs, each scaled by `√(2w)`.
/// - Modes: one per step, the index of the goal assigned to the predicted end-effector.
///
/// # Between solves
/// [`ReachProblem::set_state`] (the measured state, no allocation), [`ReachProblem::set_goals`],
/// and [`DiscreteModes::set_modes`] (usually left to [`mpc_core::ModeLoop`]).
#[derive(Debug, Clone)]
pub struct ReachProblem {
    link_lengths: Vec<f64>,
    horizon: usize,
    dt: f64,
    weights: Weights,
    goals: Vec<[f64; 2]>,
    /// Frozen goal index of every prediction step.
    modes: Vec<usize>,
    /// Current joint positions q₀ (rad).
    position: Vec<f64>,
    /// Current joint velocities q̇₀ (rad/s).
    velocity: Vec<f64>,
    constraints: Constraints,
    /// Scratch for the free response `c`, so `set_state` does not allocate.
    offset: Vec<f64>,
}

/// Scratch data of one [`ReachProblem`] evaluation, created by [`Problem::workspace`].
#[derive(Debug, Clone)]
pub struct ReachWorkspace {
    /// Predicted joint positions q₁ … q_hp (hp·N).
    positions: Vec<f64>,
    /// Predicted joint velocities q̇₁ … q̇_hp (hp·N).
    velocities: Vec<f64>,
    /// Goal errors p(qᵢ) − g_{kᵢ} (hp).
    errors: Vec<[f64; 2]>,
    /// End-effector Jacobian rows ∂p_x/∂q and ∂p_y/∂q at every step (hp·N each).
    jx: Vec<f64>,
    jy: Vec<f64>,
    /// Costates λ (positions) and ν (velocities) of the backward pass (N each).
    lambda: Vec<f64>,
    nu: Vec<f64>,
}

/// Prediction gain `∂qᵢ/∂uⱼ = ∆t² (i − j + ½)` for `j ≤ i` (0 otherwise); `∂q̇ᵢ/∂uⱼ = ∆t`.
fn position_gain(step: usize, input: usize, dt: f64) -> f64 {
    if input > step {
        0.0
    } else {
        dt * dt * ((step - input) as f64 + 0.5)
    }
}

fn squared_norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

impl ReachProblem {
    /// Validates `config` and builds the problem with the arm at rest at `q = 0`; every mode is
    /// the goal nearest to that pose.
    ///
    /// # Errors
    /// As [`ReachConfig::validate`].
    pub fn new(config: ReachConfig) -> Result<Self, ReachError> {
        config.validate()?;
        let ReachConfig {
            link_lengths,
            horizon,
            dt,
            weights,
            limits,
            goals,
        } = config;
        let joints = link_lengths.len();
        let m = joints * horizon;

        // Inputs: −u_max ≤ uᵢ ≤ u_max, the same at every step.
        let input_upper: Vec<f64> = limits.input_max.repeat(horizon);
        let input_lower: Vec<f64> = input_upper.iter().map(|u| -u).collect();

        // States: l ≤ A µ + c ≤ u with A the prediction map, c the free response.
        let rows = 2 * joints * horizon;
        let mut matrix = DenseMatrix::zeros(rows, m);
        let mut lower = Vec::with_capacity(rows);
        let mut upper = Vec::with_capacity(rows);
        for step in 0..horizon {
            let row = 2 * joints * step;
            for input in 0..=step {
                for joint in 0..joints {
                    let col = input * joints + joint;
                    matrix.set(row + joint, col, position_gain(step, input, dt));
                    matrix.set(row + joints + joint, col, dt);
                }
            }
            lower.extend_from_slice(&limits.position_min);
            upper.extend_from_slice(&limits.position_max);
            lower.extend(limits.velocity_max.iter().map(|v| -v));
            upper.extend_from_slice(&limits.velocity_max);
        }
        let linear = LinearConstraints::new(matrix, vec![0.0; rows], lower, upper)?;
        let constraints =
            Constraints::with_bounds(input_lower, input_upper)?.with_linear(linear)?;

        let rest = vec![0.0; joints];
        let mode = nearest_goal(&goals, end_effector(&link_lengths, &rest));
        Ok(Self {
            link_lengths,
            horizon,
            dt,
            weights,
            goals,
            modes: vec![mode; horizon],
            position: rest.clone(),
            velocity: rest,
            constraints,
            offset: vec![0.0; rows],
        })
    }

    /// Number of joints `N`.
    pub fn joints(&self) -> usize {
        self.link_lengths.len()
    }

    /// Prediction horizon `hp` (steps).
    pub fn horizon(&self) -> usize {
        self.horizon
    }

    /// Sampling period `∆t` (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Link lengths (m), base to tip.
    pub fn link_lengths(&self) -> &[f64] {
        &self.link_lengths
    }

    /// Cost weights.
    pub fn weights(&self) -> &Weights {
        &self.weights
    }

    /// Candidate goals in the base frame (m).
    pub fn goals(&self) -> &[[f64; 2]] {
        &self.goals
    }

    /// Current joint positions `q₀` (rad).
    pub fn position(&self) -> &[f64] {
        &self.position
    }

    /// Current joint velocities `q̇₀` (rad/s).
    pub fn velocity(&self) -> &[f64] {
        &self.velocity
    }

    /// Sets the measured state `q₀` (rad), `q̇₀` (rad/s) and with it the free response `c` of the
    /// state constraints. The modes are left as they are (the mode loop recomputes them).
    /// No allocation.
    ///
    /// # Errors
    /// [`ReachError::WrongLength`] or [`ReachError::NonFinite`]; the problem is unchanged then.
    pub fn set_state(&mut self, position: &[f64], velocity: &[f64]) -> Result<(), ReachError> {
        let joints = self.joints();
        for (field, values) in [("state position", position), ("state velocity", velocity)] {
            if values.len() != joints {
                return Err(ReachError::WrongLength {
                    field,
                    expected: joints,
                    found: values.len(),
                });
            }
            for (joint, &value) in values.iter().enumerate() {
                finite(|| format!("{field}[{joint}]"), value)?;
            }
        }
        self.position.copy_from_slice(position);
        self.velocity.copy_from_slice(velocity);
        // Free response (µ = 0): qᵢ = q₀ + i ∆t q̇₀, q̇ᵢ = q̇₀.
        for (step, rows) in self.offset.chunks_exact_mut(2 * joints).enumerate() {
            let t = (step + 1) as f64 * self.dt;
            let (q, qd) = rows.split_at_mut(joints);
            for joint in 0..joints {
                q[joint] = position[joint] + t * velocity[joint];
                qd[joint] = velocity[joint];
            }
        }
        if let Some(linear) = self.constraints.linear_mut() {
            linear.set_offset(&self.offset)?;
        }
        Ok(())
    }

    /// Replaces the candidate goals (m, base frame). Modes that no longer name a goal are reset
    /// to 0. Allocates only when there are more goals than before.
    ///
    /// # Errors
    /// [`ReachError::NoGoals`] or [`ReachError::NonFinite`]; the problem is unchanged then.
    pub fn set_goals(&mut self, goals: &[[f64; 2]]) -> Result<(), ReachError> {
        validate_goals(goals)?;
        self.goals.clear();
        self.goals.extend_from_slice(goals);
        for mode in &mut self.modes {
            if *mode >= goals.len() {
                *mode = 0;
            }
        }
        Ok(())
    }

    /// End-effector position `p(q)` in the base frame (m) for joint angles `q` (rad).
    ///
    /// # Panics
    /// When `q` does not have [`ReachProblem::joints`] entries.
    pub fn end_effector(&self, q: &[f64]) -> [f64; 2] {
        assert_eq!(q.len(), self.joints(), "q needs one angle per joint");
        end_effector(&self.link_lengths, q)
    }

    /// Predicts the joint positions `q₁ … q_hp` (rad) and velocities `q̇₁ … q̇_hp` (rad/s) from the
    /// current state under the inputs `µ`, step by step:
    /// `qᵢ = qᵢ₋₁ + ∆t q̇ᵢ₋₁ + ½∆t² uᵢ`, `q̇ᵢ = q̇ᵢ₋₁ + ∆t uᵢ`. No allocation.
    ///
    /// # Panics
    /// When a slice does not have `N·hp` entries.
    pub fn predict(&self, mu: &[f64], positions: &mut [f64], velocities: &mut [f64]) {
        let (joints, m, dt) = (self.joints(), self.dimension(), self.dt);
        assert!(
            mu.len() == m && positions.len() == m && velocities.len() == m,
            "µ, positions and velocities need N·hp = {m} entries"
        );
        // Entry k is joint k mod N at step k / N; entry k − N is the same joint one step earlier.
        for k in 0..m {
            let (q, qd) = if k < joints {
                (self.position[k], self.velocity[k])
            } else {
                (positions[k - joints], velocities[k - joints])
            };
            positions[k] = q + dt * qd + 0.5 * dt * dt * mu[k];
            velocities[k] = qd + dt * mu[k];
        }
    }

    /// Shifts a previous solution by one step for the next warm start: `[u₂; …; u_hp; u_hp]`.
    ///
    /// # Panics
    /// When `mu` does not have `N·hp` entries.
    pub fn shift_warm_start(&self, mu: &mut [f64]) {
        assert_eq!(mu.len(), self.dimension(), "µ needs N·hp entries");
        // The last block keeps its value, so it ends up repeated.
        mu.copy_within(self.joints().., 0);
    }

    /// Cost under `weights` with the frozen modes; with `gradient`, also its gradient.
    ///
    /// Forward pass: predict, then accumulate the cost of every step. Backward pass (the adjoint
    /// of the prediction), from the last step to the first, with `λ`, `ν` the sensitivities of
    /// the remaining cost to `qᵢ`, `q̇ᵢ`:
    /// `νᵢ = νᵢ₊₁ + ∆t λᵢ₊₁ + 2w_vel q̇ᵢ`, `λᵢ = λᵢ₊₁ + 2w_goal J(qᵢ)ᵀ eᵢ`,
    /// `∂f/∂uᵢ = ½∆t² λᵢ + ∆t νᵢ + 2w_input uᵢ`. O(hp·N), no allocation.
    fn evaluate(
        &self,
        ws: &mut ReachWorkspace,
        mu: &[f64],
        weights: Weights,
        gradient: Option<&mut [f64]>,
    ) -> f64 {
        let (joints, dt) = (self.joints(), self.dt);
        debug_assert_eq!(mu.len(), self.dimension());
        self.predict(mu, &mut ws.positions, &mut ws.velocities);

        let mut cost = 0.0;
        for step in 0..self.horizon {
            let block = step * joints..(step + 1) * joints;
            if weights.goal != 0.0 {
                let q = &ws.positions[block.clone()];
                let p = if gradient.is_some() {
                    let (jx, jy) = (&mut ws.jx[block.clone()], &mut ws.jy[block.clone()]);
                    end_effector_jacobian(&self.link_lengths, q, jx, jy)
                } else {
                    end_effector(&self.link_lengths, q)
                };
                let goal = self.goals[self.modes[step]];
                let error = [p[0] - goal[0], p[1] - goal[1]];
                ws.errors[step] = error;
                cost += weights.goal * squared_norm(&error);
            }
            cost += weights.velocity * squared_norm(&ws.velocities[block.clone()]);
            cost += weights.input * squared_norm(&mu[block]);
        }

        let Some(gradient) = gradient else {
            return cost;
        };
        ws.lambda.fill(0.0);
        ws.nu.fill(0.0);
        for step in (0..self.horizon).rev() {
            let error = ws.errors[step];
            for joint in 0..joints {
                let k = step * joints + joint;
                // ν first: it needs λᵢ₊₁.
                ws.nu[joint] += dt * ws.lambda[joint] + 2.0 * weights.velocity * ws.velocities[k];
                if weights.goal != 0.0 {
                    let jt_e = ws.jx[k] * error[0] + ws.jy[k] * error[1];
                    ws.lambda[joint] += 2.0 * weights.goal * jt_e;
                }
                gradient[k] = 0.5 * dt * dt * ws.lambda[joint]
                    + dt * ws.nu[joint]
                    + 2.0 * weights.input * mu[k];
            }
        }
        cost
    }

    /// The weights with every term but `term` set to zero.
    fn term_weights(&self, term: usize) -> Weights {
        let w = self.weights;
        let keep = |t: usize, value: f64| if t == term { value } else { 0.0 };
        Weights {
            goal: keep(0, w.goal),
            velocity: keep(1, w.velocity),
            input: keep(2, w.input),
        }
    }
}

impl Problem for ReachProblem {
    type Workspace = ReachWorkspace;

    fn dimension(&self) -> usize {
        self.joints() * self.horizon
    }

    fn workspace(&self) -> ReachWorkspace {
        let (joints, m) = (self.joints(), self.dimension());
        ReachWorkspace {
            positions: vec![0.0; m],
            velocities: vec![0.0; m],
            errors: vec![[0.0; 2]; self.horizon],
            jx: vec![0.0; m],
            jy: vec![0.0; m],
            lambda: vec![0.0; joints],
            nu: vec![0.0; joints],
        }
    }

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    fn cost(&self, ws: &mut ReachWorkspace, mu: &[f64]) -> f64 {
        self.evaluate(ws, mu, self.weights, None)
    }

    fn cost_gradient(&self, ws: &mut ReachWorkspace, mu: &[f64], gradient: &mut [f64]) -> f64 {
        self.evaluate(ws, mu, self.weights, Some(gradient))
    }

    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = ReachWorkspace>> {
        Some(self)
    }

    fn cost_terms(&self) -> Option<&dyn CostTerms<Workspace = ReachWorkspace>> {
        Some(self)
    }
}

impl CostTerms for ReachProblem {
    type Workspace = ReachWorkspace;

    fn term_count(&self) -> usize {
        TERM_NAMES.len()
    }

    fn term_name(&self, term: usize) -> &str {
        TERM_NAMES[term]
    }

    fn term_cost_gradient(
        &self,
        ws: &mut ReachWorkspace,
        term: usize,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        self.evaluate(ws, mu, self.term_weights(term), Some(gradient))
    }
}

impl GaussNewton for ReachProblem {
    type Workspace = ReachWorkspace;

    fn residual_count(&self) -> usize {
        (2 + 2 * self.joints()) * self.horizon
    }

    fn cost_offset(&self) -> f64 {
        0.0
    }

    /// `r = [√(2w_goal) eᵢ; √(2w_vel) q̇ᵢ; √(2w_input) uᵢ]` per step, with its Jacobian from the
    /// prediction gains (the Jacobian is dense lower block-triangular, O(hp²·N²) to fill).
    fn residuals(
        &self,
        ws: &mut ReachWorkspace,
        mu: &[f64],
        residuals: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        let (joints, dt) = (self.joints(), self.dt);
        debug_assert_eq!(residuals.len(), self.residual_count());
        debug_assert_eq!(jacobian.rows(), self.residual_count());
        debug_assert_eq!(jacobian.cols(), self.dimension());
        let s_goal = (2.0 * self.weights.goal).sqrt();
        let s_vel = (2.0 * self.weights.velocity).sqrt();
        let s_input = (2.0 * self.weights.input).sqrt();

        self.predict(mu, &mut ws.positions, &mut ws.velocities);
        jacobian.fill_zero();
        for step in 0..self.horizon {
            let row = (2 + 2 * joints) * step;
            let block = step * joints..(step + 1) * joints;
            let (jx, jy) = (&mut ws.jx[block.clone()], &mut ws.jy[block.clone()]);
            let p = end_effector_jacobian(&self.link_lengths, &ws.positions[block.clone()], jx, jy);
            let goal = self.goals[self.modes[step]];
            residuals[row] = s_goal * (p[0] - goal[0]);
            residuals[row + 1] = s_goal * (p[1] - goal[1]);
            for joint in 0..joints {
                let k = block.start + joint;
                residuals[row + 2 + joint] = s_vel * ws.velocities[k];
                residuals[row + 2 + joints + joint] = s_input * mu[k];
                jacobian.set(row + 2 + joints + joint, k, s_input);
            }
            for input in 0..=step {
                let gain = s_goal * position_gain(step, input, dt);
                for joint in 0..joints {
                    let col = input * joints + joint;
                    jacobian.set(row, col, gain * jx[joint]);
                    jacobian.set(row + 1, col, gain * jy[joint]);
                    jacobian.set(row + 2 + joint, col, s_vel * dt);
                }
            }
        }
    }
}

/// The runner applies `u₁` (one acceleration per joint) and shifts as
/// [`ReachProblem::shift_warm_start`] does.
impl Shift for ReachProblem {
    fn input_dimension(&self) -> usize {
        self.joints()
    }

    fn shift(&self, mu: &mut [f64]) {
        self.shift_warm_start(mu);
    }
}

impl DiscreteModes for ReachProblem {
    fn mode_count(&self) -> usize {
        self.horizon
    }

    fn modes(&self) -> &[usize] {
        &self.modes
    }

    fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError> {
        check_goal_modes(modes, self.horizon, self.goals.len())?;
        self.modes.copy_from_slice(modes);
        Ok(())
    }

    /// The goal nearest to each predicted end-effector position (lowest index on ties).
    fn modes_for(&self, ws: &mut ReachWorkspace, mu: &[f64], modes: &mut [usize]) {
        self.predict(mu, &mut ws.positions, &mut ws.velocities);
        let joints = self.joints();
        for (mode, q) in modes.iter_mut().zip(ws.positions.chunks_exact(joints)) {
            *mode = nearest_goal(&self.goals, end_effector(&self.link_lengths, q));
        }
    }
}
