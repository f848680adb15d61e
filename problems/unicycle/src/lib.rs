//! A kinematic unicycle that tracks a circle while keeping out of a circular obstacle, written
//! stage by stage on the OCP layer ([`mpc_core::ocp`]): RK4 dynamics, Gauss-Newton tracking
//! residuals, input bounds and a nonlinear path constraint. [`Unicycle::shooting`] gives the
//! [`mpc_core::Problem`] any solver takes.
//!
//! State `x = (p_x, p_y, θ)` (m, m, rad, base frame), input `u = (v, ω)` (m/s, rad/s):
//! `ṗ_x = v cos θ`, `ṗ_y = v sin θ`, `θ̇ = ω`.

use mpc_core::ocp::{
    ContinuousDynamics, GenericOcp, OcpDimensions, OcpModel, Rk4, Scalar, ShootingProblem,
    StageJacobians,
};
use mpc_core::{CoreError, DenseMatrix};

/// The continuous kinematics `ẋ = (v cos θ, v sin θ, ω)`.
#[derive(Debug, Clone, Copy)]
pub struct Kinematics;

impl ContinuousDynamics for Kinematics {
    fn derivative(
        &self,
        x: &[f64],
        u: &[f64],
        derivative: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        let (sin, cos) = x[2].sin_cos();
        derivative.copy_from_slice(&[u[0] * cos, u[0] * sin, u[1]]);
        if let Some(j) = jacobians {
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

/// Weights of the tracking cost (square roots of the quadratic weights).
const POSITION_WEIGHT: f64 = 10.0;
const SPEED_WEIGHT: f64 = 1.0;
const TURN_WEIGHT: f64 = 0.3;

/// The unicycle OCP: follow the circle of radius `radius` (m) about the origin at `speed` (m/s)
/// from angle 0 at time 0, with `0 ≤ v ≤ 1.5` m/s, `|ω| ≤ 2` rad/s, and the predicted positions
/// outside the obstacle disc. Stage residuals `(10 (p − p_ref,k), v − speed, 0.3 ω)`, terminal
/// residual `10 (p_N − p_ref,N)`.
#[derive(Debug, Clone)]
pub struct Unicycle {
    horizon: usize,
    step: f64,
    radius: f64,
    speed: f64,
    /// The reference positions of x_0 … x_N (m).
    reference: Vec<[f64; 2]>,
    obstacle: [f64; 2],
    obstacle_radius: f64,
    input_lower: [f64; 2],
    input_upper: [f64; 2],
    path_lower: [f64; 1],
    path_upper: [f64; 1],
    /// The integrator every workspace starts from.
    integrator: Rk4,
}

impl Unicycle {
    /// The OCP over `horizon` steps of `step` seconds, with the obstacle of radius 0.2 m on the
    /// circle (radius 1 m, speed 0.5 m/s) at angle π/2, so that the reference runs through it.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] for a zero horizon or a step that is not finite and positive.
    pub fn new(horizon: usize, step: f64) -> Result<Self, CoreError> {
        if horizon == 0 || !(step.is_finite() && step > 0.0) {
            return Err(CoreError::InvalidSetting {
                field: "unicycle horizon and step",
                reason: format!("need a positive horizon and step, got {horizon} and {step} s"),
            });
        }
        let obstacle_radius = 0.2;
        let mut unicycle = Self {
            horizon,
            step,
            radius: 1.0,
            speed: 0.5,
            reference: vec![[0.0; 2]; horizon + 1],
            obstacle: [0.0, 1.0],
            obstacle_radius,
            input_lower: [0.0, -2.0],
            input_upper: [1.5, 2.0],
            path_lower: [obstacle_radius * obstacle_radius],
            path_upper: [f64::INFINITY],
            integrator: Rk4::new(3, 2, step)?,
        };
        unicycle.set_time(0.0);
        Ok(unicycle)
    }

    /// The reference position at time `t` (s): `radius (cos(speed t / radius), sin(…))`.
    pub fn reference_at(&self, t: f64) -> [f64; 2] {
        let angle = self.speed * t / self.radius;
        [self.radius * angle.cos(), self.radius * angle.sin()]
    }

    /// Sets the time of x_0 (s): the reference of stage k is the circle's point at `t + k h`
    /// (no allocation).
    pub fn set_time(&mut self, t: f64) {
        for k in 0..=self.horizon {
            self.reference[k] = self.reference_at(t + k as f64 * self.step);
        }
    }

    /// The obstacle's centre (m) and radius (m).
    pub fn obstacle(&self) -> ([f64; 2], f64) {
        (self.obstacle, self.obstacle_radius)
    }

    /// The step h (s).
    pub fn step(&self) -> f64 {
        self.step
    }

    /// The single-shooting problem from the state `x0` = (p_x, p_y, θ).
    ///
    /// # Errors
    /// As [`ShootingProblem::new`].
    pub fn shooting(self, x0: &[f64]) -> Result<ShootingProblem<Self>, CoreError> {
        ShootingProblem::new(self, x0)
    }
}

impl OcpModel for Unicycle {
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
        self.integrator.clone()
    }

    fn dynamics(
        &self,
        rk4: &mut Rk4,
        _: usize,
        x: &[f64],
        u: &[f64],
        next: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        rk4.step(&Kinematics, x, u, next, jacobians);
    }

    fn stage_residuals(
        &self,
        _: &mut Rk4,
        k: usize,
        x: &[f64],
        u: &[f64],
        r: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        let reference = self.reference[k];
        r[0] = POSITION_WEIGHT * (x[0] - reference[0]);
        r[1] = POSITION_WEIGHT * (x[1] - reference[1]);
        r[2] = SPEED_WEIGHT * (u[0] - self.speed);
        r[3] = TURN_WEIGHT * u[1];
        if let Some(j) = jacobians {
            j.state.fill_zero();
            j.state.set(0, 0, POSITION_WEIGHT);
            j.state.set(1, 1, POSITION_WEIGHT);
            j.input.fill_zero();
            j.input.set(2, 0, SPEED_WEIGHT);
            j.input.set(3, 1, TURN_WEIGHT);
        }
    }

    fn terminal_residuals(
        &self,
        _: &mut Rk4,
        x: &[f64],
        r: &mut [f64],
        jacobian: Option<&mut DenseMatrix>,
    ) {
        let reference = self.reference[self.horizon];
        r[0] = POSITION_WEIGHT * (x[0] - reference[0]);
        r[1] = POSITION_WEIGHT * (x[1] - reference[1]);
        if let Some(j) = jacobian {
            j.fill_zero();
            j.set(0, 0, POSITION_WEIGHT);
            j.set(1, 1, POSITION_WEIGHT);
        }
    }

    fn path_constraints(
        &self,
        _: &mut Rk4,
        _: usize,
        x: &[f64],
        _: &[f64],
        h: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        let (dx, dy) = (x[0] - self.obstacle[0], x[1] - self.obstacle[1]);
        h[0] = dx * dx + dy * dy;
        if let Some(j) = jacobians {
            j.state.fill_zero();
            j.state.set(0, 0, 2.0 * dx);
            j.state.set(0, 1, 2.0 * dy);
            j.input.fill_zero();
        }
    }

    fn path_bounds(&self) -> (&[f64], &[f64]) {
        (&self.path_lower, &self.path_upper)
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        (&self.input_lower, &self.input_upper)
    }
}

/// The same OCP written once, generic over the scalar, for automatic derivatives
/// ([`mpc_core::ocp::Automatic`]): RK4 of [`Kinematics`] spelled out, the same residuals and
/// obstacle row. `Automatic::new(GenericUnicycle(unicycle))` is an [`OcpModel`] equal to
/// `unicycle` to round-off; the hand-written one is what the tests and benches compare it with.
#[derive(Debug, Clone)]
pub struct GenericUnicycle(pub Unicycle);

impl GenericUnicycle {
    /// `ẋ = (v cos θ, v sin θ, ω)`.
    fn derivative<T: Scalar>(x: &[T], u: &[T]) -> [T; 3] {
        let (sin, cos) = x[2].sin_cos();
        [u[0] * cos, u[0] * sin, u[1]]
    }
}

impl GenericOcp for GenericUnicycle {
    fn dimensions(&self) -> OcpDimensions {
        self.0.dimensions()
    }

    fn dynamics<T: Scalar>(&self, _: usize, x: &[T], u: &[T], next: &mut [T]) {
        let h = self.0.step;
        let k1 = Self::derivative(x, u);
        let at = |k: &[T; 3], c: f64| [x[0] + k[0] * c, x[1] + k[1] * c, x[2] + k[2] * c];
        let k2 = Self::derivative(&at(&k1, 0.5 * h), u);
        let k3 = Self::derivative(&at(&k2, 0.5 * h), u);
        let k4 = Self::derivative(&at(&k3, h), u);
        for i in 0..3 {
            next[i] = x[i] + (k1[i] + k2[i] * 2.0 + k3[i] * 2.0 + k4[i]) * (h / 6.0);
        }
    }

    fn stage_residuals<T: Scalar>(&self, k: usize, x: &[T], u: &[T], r: &mut [T]) {
        let reference = self.0.reference[k];
        r[0] = (x[0] - reference[0]) * POSITION_WEIGHT;
        r[1] = (x[1] - reference[1]) * POSITION_WEIGHT;
        r[2] = (u[0] - self.0.speed) * SPEED_WEIGHT;
        r[3] = u[1] * TURN_WEIGHT;
    }

    fn terminal_residuals<T: Scalar>(&self, x: &[T], r: &mut [T]) {
        let reference = self.0.reference[self.0.horizon];
        r[0] = (x[0] - reference[0]) * POSITION_WEIGHT;
        r[1] = (x[1] - reference[1]) * POSITION_WEIGHT;
    }

    fn path_constraints<T: Scalar>(&self, _: usize, x: &[T], _: &[T], h: &mut [T]) {
        let (dx, dy) = (x[0] - self.0.obstacle[0], x[1] - self.0.obstacle[1]);
        h[0] = dx * dx + dy * dy;
    }

    fn path_bounds(&self) -> (&[f64], &[f64]) {
        self.0.path_bounds()
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        self.0.input_bounds()
    }
}
