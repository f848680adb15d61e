//! A cart-pole swung up from hanging to upright and balanced there, on the OCP layer
//! ([`mpc_core::ocp`]): nonlinear continuous dynamics discretised by RK4, Gauss-Newton
//! residuals, a force bound and a cart-position bound (a nonlinear state constraint under single
//! shooting).
//!
//! State `x = (p, θ, ṗ, θ̇)` (m, rad, m/s, rad/s; θ = 0 hanging, π upright), input the force
//! `F` (N) on the cart. A point mass m on a massless rod of length l on a cart of mass M:
//! `p̈ = (F + m sin θ (g cos θ + l θ̇²)) / (M + m sin²θ)`, `θ̈ = −(p̈ cos θ + g sin θ) / l`.

use mpc_core::ocp::{
    ContinuousDynamics, OcpDimensions, OcpModel, Rk4, ShootingProblem, StageJacobians,
};
use mpc_core::{CoreError, DenseMatrix};

/// Cart mass M (kg), pole mass m (kg), rod length l (m), gravity g (m/s²).
const CART_MASS: f64 = 1.0;
const POLE_MASS: f64 = 0.1;
const ROD_LENGTH: f64 = 0.5;
const GRAVITY: f64 = 9.81;

/// The cart-pole's continuous dynamics.
#[derive(Debug, Clone, Copy)]
pub struct CartPoleDynamics;

impl ContinuousDynamics for CartPoleDynamics {
    fn derivative(
        &self,
        x: &[f64],
        u: &[f64],
        derivative: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        let (m, l, g) = (POLE_MASS, ROD_LENGTH, GRAVITY);
        let (s, c) = x[1].sin_cos();
        let w = x[3];
        let denominator = CART_MASS + m * s * s;
        let numerator = u[0] + m * s * (g * c + l * w * w);
        let cart = numerator / denominator;
        let pole = -(cart * c + g * s) / l;
        derivative.copy_from_slice(&[x[2], x[3], cart, pole]);
        if let Some(j) = jacobians {
            let numerator_angle = m * (g * (c * c - s * s) + l * w * w * c);
            let denominator_angle = 2.0 * m * s * c;
            let cart_angle = (numerator_angle * denominator - numerator * denominator_angle)
                / (denominator * denominator);
            let cart_rate = 2.0 * m * s * l * w / denominator;
            let cart_force = 1.0 / denominator;
            j.state.fill_zero();
            j.state.set(0, 2, 1.0);
            j.state.set(1, 3, 1.0);
            j.state.set(2, 1, cart_angle);
            j.state.set(2, 3, cart_rate);
            j.state.set(3, 1, -(cart_angle * c - cart * s + g * c) / l);
            j.state.set(3, 3, -cart_rate * c / l);
            j.input.fill_zero();
            j.input.set(2, 0, cart_force);
            j.input.set(3, 0, -cart_force * c / l);
        }
    }
}

/// Square roots of the stage weights on `(p, θ − π, ṗ, θ̇, F)` and of the terminal weights on
/// `(p, θ − π, ṗ, θ̇)`.
const STAGE_WEIGHTS: [f64; 5] = [1.0, 3.0, 0.3, 0.3, 0.05];
const TERMINAL_WEIGHTS: [f64; 4] = [5.0, 20.0, 3.0, 3.0];

/// The swing-up OCP: reach and hold `(0, π, 0, 0)` with `|F| ≤ 10` N and `|p| ≤ 1` m at every
/// predicted state.
#[derive(Debug, Clone)]
pub struct CartPole {
    horizon: usize,
    integrator: Rk4,
    force_bounds: ([f64; 1], [f64; 1]),
    state_bounds: ([f64; 4], [f64; 4]),
}

impl CartPole {
    /// The OCP over `horizon` steps of `step` seconds.
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] for a zero horizon or a step that is not finite and positive.
    pub fn new(horizon: usize, step: f64) -> Result<Self, CoreError> {
        if horizon == 0 {
            return Err(CoreError::InvalidSetting {
                field: "cart-pole horizon",
                reason: "must be positive".into(),
            });
        }
        let free = f64::INFINITY;
        Ok(Self {
            horizon,
            integrator: Rk4::new(4, 1, step)?,
            force_bounds: ([-10.0], [10.0]),
            state_bounds: ([-1.0, -free, -free, -free], [1.0, free, free, free]),
        })
    }

    /// The bound on the cart position |p| (m).
    pub fn cart_limit(&self) -> f64 {
        self.state_bounds.1[0]
    }

    /// The step h (s).
    pub fn step(&self) -> f64 {
        self.integrator.step_length()
    }

    /// The single-shooting problem from the state `x0` = (p, θ, ṗ, θ̇).
    ///
    /// # Errors
    /// As [`ShootingProblem::new`].
    pub fn shooting(self, x0: &[f64]) -> Result<ShootingProblem<Self>, CoreError> {
        ShootingProblem::new(self, x0)
    }
}

impl OcpModel for CartPole {
    type Workspace = Rk4;

    fn dimensions(&self) -> OcpDimensions {
        OcpDimensions {
            horizon: self.horizon,
            state: 4,
            input: 1,
            stage_residuals: 5,
            terminal_residuals: 4,
            path_constraints: 0,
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
        rk4.step(&CartPoleDynamics, x, u, next, jacobians);
    }

    fn stage_residuals(
        &self,
        _: &mut Rk4,
        _: usize,
        x: &[f64],
        u: &[f64],
        r: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        let error = [x[0], x[1] - std::f64::consts::PI, x[2], x[3], u[0]];
        for (i, (r, e)) in r.iter_mut().zip(error).enumerate() {
            *r = STAGE_WEIGHTS[i] * e;
        }
        if let Some(j) = jacobians {
            j.state.fill_zero();
            for (i, &weight) in STAGE_WEIGHTS[..4].iter().enumerate() {
                j.state.set(i, i, weight);
            }
            j.input.fill_zero();
            j.input.set(4, 0, STAGE_WEIGHTS[4]);
        }
    }

    fn terminal_residuals(
        &self,
        _: &mut Rk4,
        x: &[f64],
        r: &mut [f64],
        jacobian: Option<&mut DenseMatrix>,
    ) {
        let error = [x[0], x[1] - std::f64::consts::PI, x[2], x[3]];
        for (i, (r, e)) in r.iter_mut().zip(error).enumerate() {
            *r = TERMINAL_WEIGHTS[i] * e;
        }
        if let Some(j) = jacobian {
            j.fill_zero();
            for (i, &weight) in TERMINAL_WEIGHTS.iter().enumerate() {
                j.set(i, i, weight);
            }
        }
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        (&self.force_bounds.0, &self.force_bounds.1)
    }

    fn state_bounds(&self) -> (&[f64], &[f64]) {
        (&self.state_bounds.0, &self.state_bounds.1)
    }
}
