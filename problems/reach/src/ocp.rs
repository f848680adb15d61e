//! The reach problem written stage by stage on the OCP layer ([`mpc_core::ocp`]): the same
//! optimum as the hand-written [`crate::ReachProblem`], with the prediction, the adjoint
//! gradient, the Gauss-Newton Jacobian and the state rows built by the framework.

use mpc_core::ocp::{OcpDimensions, OcpModel, ShootingProblem, StageJacobians, StageModes};
use mpc_core::{CoreError, DenseMatrix};

use crate::arm::{end_effector, end_effector_jacobian, nearest_goal};
use crate::config::check_goal_modes;
use crate::{ReachConfig, ReachError, Weights};

/// The reach OCP per stage: state `x = (q, q̇)` (rad, rad/s, N joints each), input `u = q̈`
/// (rad/s²); exact double-integrator dynamics `q⁺ = q + ∆t q̇ + ½∆t² u`, `q̇⁺ = q̇ + ∆t u`
/// (affine: the joint limits become linear rows); stage residuals `√(2w)` times the goal error
/// of x_k (k ≥ 1), the velocities of x_k (k ≥ 1) and u_k, terminal residuals the goal error and
/// velocities of x_N; modes: the goal of each x_k, k = 1 … N.
#[derive(Debug, Clone)]
pub struct ReachOcp {
    link_lengths: Vec<f64>,
    horizon: usize,
    dt: f64,
    weights: Weights,
    goals: Vec<[f64; 2]>,
    modes: Vec<usize>,
    input_bounds: (Vec<f64>, Vec<f64>),
    state_bounds: (Vec<f64>, Vec<f64>),
}

/// Scratch: the end-effector Jacobian rows `∂p_x/∂q`, `∂p_y/∂q`.
#[derive(Debug, Clone)]
pub struct ReachOcpWorkspace {
    jx: Vec<f64>,
    jy: Vec<f64>,
}

impl ReachOcp {
    /// Validates `config` and builds the model, every mode on the goal nearest to the arm at
    /// rest (as [`crate::ReachProblem::new`]).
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
        let rest = vec![0.0; link_lengths.len()];
        let mode = nearest_goal(&goals, end_effector(&link_lengths, &rest));
        let velocity_min: Vec<f64> = limits.velocity_max.iter().map(|v| -v).collect();
        Ok(Self {
            horizon,
            dt,
            weights,
            modes: vec![mode; horizon],
            goals,
            input_bounds: (
                limits.input_max.iter().map(|u| -u).collect(),
                limits.input_max.clone(),
            ),
            state_bounds: (
                [limits.position_min, velocity_min].concat(),
                [limits.position_max, limits.velocity_max].concat(),
            ),
            link_lengths,
        })
    }

    /// The single-shooting problem from the joint positions `position` (rad) and velocities
    /// `velocity` (rad/s).
    ///
    /// # Errors
    /// As [`ShootingProblem::new`].
    pub fn shooting(
        self,
        position: &[f64],
        velocity: &[f64],
    ) -> Result<ShootingProblem<Self>, CoreError> {
        let state = [position, velocity].concat();
        ShootingProblem::new(self, &state)
    }

    fn joints(&self) -> usize {
        self.link_lengths.len()
    }

    /// The goal residuals `√(2 w_goal) (p(q) − g)` of the goal `goal` into `r` and, with `jacobian`,
    /// their rows `√(2 w_goal) J(q)` into the state columns `0 … N`.
    fn goal_residuals(
        &self,
        scratch: &mut ReachOcpWorkspace,
        q: &[f64],
        goal: [f64; 2],
        r: &mut [f64],
        jacobian: Option<&mut DenseMatrix>,
    ) {
        let scale = (2.0 * self.weights.goal).sqrt();
        let p = match jacobian {
            Some(j) => {
                let p =
                    end_effector_jacobian(&self.link_lengths, q, &mut scratch.jx, &mut scratch.jy);
                for (col, (jx, jy)) in scratch.jx.iter().zip(&scratch.jy).enumerate() {
                    j.set(0, col, scale * jx);
                    j.set(1, col, scale * jy);
                }
                p
            }
            None => end_effector(&self.link_lengths, q),
        };
        r[0] = scale * (p[0] - goal[0]);
        r[1] = scale * (p[1] - goal[1]);
    }
}

impl OcpModel for ReachOcp {
    type Workspace = ReachOcpWorkspace;

    fn dimensions(&self) -> OcpDimensions {
        let n = self.joints();
        OcpDimensions {
            horizon: self.horizon,
            state: 2 * n,
            input: n,
            stage_residuals: 2 + 2 * n,
            terminal_residuals: 2 + n,
            path_constraints: 0,
        }
    }

    fn workspace(&self) -> ReachOcpWorkspace {
        ReachOcpWorkspace {
            jx: vec![0.0; self.joints()],
            jy: vec![0.0; self.joints()],
        }
    }

    fn dynamics(
        &self,
        _: &mut ReachOcpWorkspace,
        _: usize,
        x: &[f64],
        u: &[f64],
        next: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        let (n, dt) = (self.joints(), self.dt);
        for j in 0..n {
            next[j] = x[j] + dt * x[n + j] + 0.5 * dt * dt * u[j];
            next[n + j] = x[n + j] + dt * u[j];
        }
        if let Some(jac) = jacobians {
            jac.state.fill_zero();
            jac.input.fill_zero();
            for j in 0..n {
                jac.state.set(j, j, 1.0);
                jac.state.set(j, n + j, dt);
                jac.state.set(n + j, n + j, 1.0);
                jac.input.set(j, j, 0.5 * dt * dt);
                jac.input.set(n + j, j, dt);
            }
        }
    }

    fn stage_residuals(
        &self,
        scratch: &mut ReachOcpWorkspace,
        k: usize,
        x: &[f64],
        u: &[f64],
        r: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        let n = self.joints();
        let (velocity, input) = (
            (2.0 * self.weights.velocity).sqrt(),
            (2.0 * self.weights.input).sqrt(),
        );
        // x_0 is the measured state: its terms are constants, left out (as the hand-written
        // problem does), so stage 0 weighs the input only.
        let measured = k == 0;
        let mut jacobians = jacobians;
        if let Some(j) = jacobians.as_mut() {
            j.state.fill_zero();
            j.input.fill_zero();
            for i in 0..n {
                j.input.set(2 + n + i, i, input);
                if !measured {
                    j.state.set(2 + i, n + i, velocity);
                }
            }
        }
        if measured {
            r[..2 + n].fill(0.0);
        } else {
            let goal = self.goals[self.modes[k - 1]];
            let jacobian = jacobians.map(|j| j.state);
            self.goal_residuals(scratch, &x[..n], goal, &mut r[..2], jacobian);
            for i in 0..n {
                r[2 + i] = velocity * x[n + i];
            }
        }
        for i in 0..n {
            r[2 + n + i] = input * u[i];
        }
    }

    fn terminal_residuals(
        &self,
        scratch: &mut ReachOcpWorkspace,
        x: &[f64],
        r: &mut [f64],
        jacobian: Option<&mut DenseMatrix>,
    ) {
        let n = self.joints();
        let velocity = (2.0 * self.weights.velocity).sqrt();
        let goal = self.goals[self.modes[self.horizon - 1]];
        let mut jacobian = jacobian;
        if let Some(j) = jacobian.as_mut() {
            j.fill_zero();
            for i in 0..n {
                j.set(2 + i, n + i, velocity);
            }
        }
        self.goal_residuals(scratch, &x[..n], goal, &mut r[..2], jacobian);
        for i in 0..n {
            r[2 + i] = velocity * x[n + i];
        }
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        (&self.input_bounds.0, &self.input_bounds.1)
    }

    fn state_bounds(&self) -> (&[f64], &[f64]) {
        (&self.state_bounds.0, &self.state_bounds.1)
    }

    fn linear_dynamics(&self) -> bool {
        true
    }
}

impl StageModes for ReachOcp {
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

    fn modes_for_states(&self, states: &[f64], _: &[f64], modes: &mut [usize]) {
        let n = self.joints();
        for (k, mode) in modes.iter_mut().enumerate() {
            let q = &states[(k + 1) * 2 * n..(k + 1) * 2 * n + n];
            *mode = nearest_goal(&self.goals, end_effector(&self.link_lengths, q));
        }
    }
}
