//! The book's `ToGoal` unicycle (chapter "MPC in 100 lines"): drive from the origin to a goal
//! 2 m ahead around a disc that lies on the straight line, with bounded inputs.

use mpc_core::ocp::{ContinuousDynamics, OcpDimensions, OcpModel, Rk4, StageJacobians};
use mpc_core::DenseMatrix;

/// ẋ = (v cos θ, v sin θ, ω): state (p_x, p_y, θ) in m, m, rad; input (v, ω) in m/s, rad/s.
pub struct Kinematics;

impl ContinuousDynamics for Kinematics {
    fn derivative(&self, x: &[f64], u: &[f64], dx: &mut [f64], j: Option<StageJacobians<'_>>) {
        let (sin, cos) = x[2].sin_cos();
        dx.copy_from_slice(&[u[0] * cos, u[0] * sin, u[1]]);
        if let Some(j) = j {
            j.state.fill_zero();
            j.state.set(0, 2, -u[0] * sin);
            j.state.set(1, 2, u[0] * cos);
            j.input.fill_zero();
            j.input.set(0, 0, cos);
            j.input.set(1, 0, sin);
            j.input.set(2, 1, 1.0);
        }
    }
}

/// Drive to `goal` = (2, 0) m around the disc of centre (1, 0.05) m and radius 0.3 m in
/// `horizon` RK4 steps of 0.1 s: stage residuals (3 (p − g), 0.5 v, 0.5 ω), terminal residuals
/// 10 (p_N − g), path row ‖p_k − c‖² ≥ 0.09 m² at stages 0 … N−1, 0 ≤ v ≤ 1 m/s, |ω| ≤ 1.5 rad/s.
pub struct ToGoal {
    horizon: usize,
    goal: [f64; 2],
    centre: [f64; 2],
    sides: ([f64; 1], [f64; 1]),
    inputs: ([f64; 2], [f64; 2]),
}

impl ToGoal {
    /// The chapter's problem over `horizon` stages.
    pub fn new(horizon: usize) -> Self {
        let radius: f64 = 0.3;
        ToGoal {
            horizon,
            goal: [2.0, 0.0],
            centre: [1.0, 0.05],
            sides: ([radius * radius], [f64::INFINITY]),
            inputs: ([0.0, -1.5], [1.0, 1.5]),
        }
    }

    /// The chapter's initial guess: u_k = (0.5 m/s, 0.2 rad/s) at every stage.
    pub fn chapter_guess(&self) -> Vec<f64> {
        (0..self.horizon).flat_map(|_| [0.5, 0.2]).collect()
    }
}

impl OcpModel for ToGoal {
    type Workspace = Rk4;

    fn dimensions(&self) -> OcpDimensions {
        OcpDimensions {
            horizon: self.horizon,
            state: 3,
            input: 2,
            stage_residuals: 4,
            terminal_residuals: 2,
            path_constraints: 1,
        }
    }

    fn workspace(&self) -> Rk4 {
        Rk4::new(3, 2, 0.1).expect("a positive step")
    }

    fn dynamics(
        &self,
        rk4: &mut Rk4,
        _: usize,
        x: &[f64],
        u: &[f64],
        next: &mut [f64],
        j: Option<StageJacobians<'_>>,
    ) {
        rk4.step(&Kinematics, x, u, next, j);
    }

    fn stage_residuals(
        &self,
        _: &mut Rk4,
        _: usize,
        x: &[f64],
        u: &[f64],
        r: &mut [f64],
        j: Option<StageJacobians<'_>>,
    ) {
        r.copy_from_slice(&[
            3.0 * (x[0] - self.goal[0]),
            3.0 * (x[1] - self.goal[1]),
            0.5 * u[0],
            0.5 * u[1],
        ]);
        if let Some(j) = j {
            j.state.fill_zero();
            j.state.set(0, 0, 3.0);
            j.state.set(1, 1, 3.0);
            j.input.fill_zero();
            j.input.set(2, 0, 0.5);
            j.input.set(3, 1, 0.5);
        }
    }

    fn terminal_residuals(
        &self,
        _: &mut Rk4,
        x: &[f64],
        r: &mut [f64],
        j: Option<&mut DenseMatrix>,
    ) {
        r.copy_from_slice(&[10.0 * (x[0] - self.goal[0]), 10.0 * (x[1] - self.goal[1])]);
        if let Some(j) = j {
            j.fill_zero();
            j.set(0, 0, 10.0);
            j.set(1, 1, 10.0);
        }
    }

    fn path_constraints(
        &self,
        _: &mut Rk4,
        _: usize,
        x: &[f64],
        _: &[f64],
        h: &mut [f64],
        j: Option<StageJacobians<'_>>,
    ) {
        let (dx, dy) = (x[0] - self.centre[0], x[1] - self.centre[1]);
        h[0] = dx * dx + dy * dy;
        if let Some(j) = j {
            j.state.fill_zero();
            j.state.set(0, 0, 2.0 * dx);
            j.state.set(0, 1, 2.0 * dy);
            j.input.fill_zero();
        }
    }

    fn path_bounds(&self) -> (&[f64], &[f64]) {
        (&self.sides.0, &self.sides.1)
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        (&self.inputs.0, &self.inputs.1)
    }
}
