//! The classical fourth-order Runge–Kutta step with its sensitivities.

use crate::ocp::matrix_product::multiply;
use crate::ocp::{ContinuousDynamics, StageJacobians};
use crate::{CoreError, DenseMatrix};

/// Weights and nodes of the classical RK4 tableau.
const NODES: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
const WEIGHTS: [f64; 4] = [1.0 / 6.0, 2.0 / 6.0, 2.0 / 6.0, 1.0 / 6.0];

/// One explicit RK4 step of length `h` (s) of [`ContinuousDynamics`], `x⁺ = x + h Σ bᵢ kᵢ`, and
/// its exact sensitivities `∂x⁺/∂x`, `∂x⁺/∂u` by the chain rule through the four stages (the
/// derivative of the discrete map, not an approximation of the continuous one). Owns its buffers:
/// keep one in the model's workspace; a step allocates nothing.
///
/// # Example
/// ```
/// use mpc_core::ocp::{ContinuousDynamics, Rk4, StageJacobians};
/// use mpc_core::DenseMatrix;
/// /// ẋ = u: the step is exact, x⁺ = x + h u.
/// struct Integrator;
/// impl ContinuousDynamics for Integrator {
///     fn derivative(&self, _: &[f64], u: &[f64], dx: &mut [f64], j: Option<StageJacobians<'_>>) {
///         dx[0] = u[0];
///         if let Some(j) = j { j.state.set(0, 0, 0.0); j.input.set(0, 0, 1.0); }
///     }
/// }
/// let mut rk4 = Rk4::new(1, 1, 0.1)?;
/// let (mut next, mut a, mut b) = ([0.0], DenseMatrix::zeros(1, 1), DenseMatrix::zeros(1, 1));
/// rk4.step(&Integrator, &[1.0], &[2.0], &mut next, Some(StageJacobians { state: &mut a, input: &mut b }));
/// assert!((next[0] - 1.2).abs() < 1e-15 && (a.get(0, 0) - 1.0).abs() < 1e-15 && (b.get(0, 0) - 0.1).abs() < 1e-15);
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Rk4 {
    step: f64,
    slopes: [Vec<f64>; 4],
    point: Vec<f64>,
    state_jacobian: DenseMatrix,
    input_jacobian: DenseMatrix,
    slope_state: [DenseMatrix; 4],
    slope_input: [DenseMatrix; 4],
    point_state: DenseMatrix,
    point_input: DenseMatrix,
    product: DenseMatrix,
}

impl Rk4 {
    /// A stepper for `state_dimension` states and `input_dimension` inputs with step `step` (s).
    ///
    /// # Errors
    /// [`CoreError::InvalidSetting`] for a step that is not finite and positive.
    pub fn new(
        state_dimension: usize,
        input_dimension: usize,
        step: f64,
    ) -> Result<Self, CoreError> {
        if !(step.is_finite() && step > 0.0) {
            return Err(CoreError::InvalidSetting {
                field: "RK4 step",
                reason: format!("must be finite and positive, got {step} s"),
            });
        }
        let (nx, nu) = (state_dimension, input_dimension);
        let square = || DenseMatrix::zeros(nx, nx);
        let wide = || DenseMatrix::zeros(nx, nu);
        Ok(Self {
            step,
            slopes: std::array::from_fn(|_| vec![0.0; nx]),
            point: vec![0.0; nx],
            state_jacobian: square(),
            input_jacobian: wide(),
            slope_state: std::array::from_fn(|_| square()),
            slope_input: std::array::from_fn(|_| wide()),
            point_state: square(),
            point_input: wide(),
            product: wide(),
        })
    }

    /// The step length h (s).
    pub fn step_length(&self) -> f64 {
        self.step
    }

    /// The state and input dimensions (nx, nu) the stepper was built for.
    pub fn dimensions(&self) -> (usize, usize) {
        (self.point.len(), self.input_jacobian.cols())
    }

    /// Writes `x⁺` of one step from `state` under the constant `input` into `next` and, when
    /// asked, `∂x⁺/∂x` (nx × nx) and `∂x⁺/∂u` (nx × nu).
    ///
    /// # Panics
    /// When a slice or matrix does not have the size of [`Rk4::dimensions`]: the sizes are the
    /// program's structure, fixed when the model is written (the shooting problem passes its own
    /// buffers of the declared sizes), not data; the message names the argument.
    pub fn step<F: ContinuousDynamics + ?Sized>(
        &mut self,
        dynamics: &F,
        state: &[f64],
        input: &[f64],
        next: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        let (nx, nu) = self.dimensions();
        for (what, found, expected) in [
            ("state", state.len(), nx),
            ("input", input.len(), nu),
            ("next state", next.len(), nx),
        ] {
            assert!(
                found == expected,
                "Rk4::step: the {what} has {found} entries, the stepper was built for {expected}"
            );
        }
        if let Some(j) = &jacobians {
            let sizes = [
                (j.state.rows(), j.state.cols()),
                (j.input.rows(), j.input.cols()),
            ];
            assert!(
                sizes == [(nx, nx), (nx, nu)],
                "Rk4::step: the Jacobians are {sizes:?}, the stepper was built for \
                 [({nx}, {nx}), ({nx}, {nu})]"
            );
        }
        let h = self.step;
        let with_jacobians = jacobians.is_some();
        for (s, node) in NODES.iter().enumerate() {
            let (before, rest) = self.slopes.split_at_mut(s);
            let offset = node * h;
            for (i, p) in self.point.iter_mut().enumerate() {
                *p = state[i] + before.last().map_or(0.0, |k| offset * k[i]);
            }
            if with_jacobians {
                self.point_state.fill_zero();
                self.point_input.fill_zero();
                for i in 0..state.len() {
                    self.point_state.set(i, i, 1.0);
                }
                if s > 0 {
                    let (kx, ku) = (&self.slope_state[s - 1], &self.slope_input[s - 1]);
                    for (p, k) in self
                        .point_state
                        .as_mut_slice()
                        .iter_mut()
                        .zip(kx.as_slice())
                    {
                        *p += offset * k;
                    }
                    for (p, k) in self
                        .point_input
                        .as_mut_slice()
                        .iter_mut()
                        .zip(ku.as_slice())
                    {
                        *p = offset * k;
                    }
                }
                dynamics.derivative(
                    &self.point,
                    input,
                    &mut rest[0],
                    Some(StageJacobians {
                        state: &mut self.state_jacobian,
                        input: &mut self.input_jacobian,
                    }),
                );
                multiply(
                    &self.state_jacobian,
                    &self.point_state,
                    &mut self.slope_state[s],
                );
                multiply(&self.state_jacobian, &self.point_input, &mut self.product);
                for ((k, p), f) in self.slope_input[s]
                    .as_mut_slice()
                    .iter_mut()
                    .zip(self.product.as_slice())
                    .zip(self.input_jacobian.as_slice())
                {
                    *k = p + f;
                }
            } else {
                dynamics.derivative(&self.point, input, &mut rest[0], None);
            }
        }
        for (i, x) in next.iter_mut().enumerate() {
            *x = state[i] + h * (0..4).map(|s| WEIGHTS[s] * self.slopes[s][i]).sum::<f64>();
        }
        if let Some(jacobians) = jacobians {
            let a = jacobians.state.as_mut_slice();
            for (e, entry) in a.iter_mut().enumerate() {
                *entry = h
                    * (0..4)
                        .map(|s| WEIGHTS[s] * self.slope_state[s].as_slice()[e])
                        .sum::<f64>();
            }
            for i in 0..state.len() {
                jacobians.state.add(i, i, 1.0);
            }
            for (e, entry) in jacobians.input.as_mut_slice().iter_mut().enumerate() {
                *entry = h
                    * (0..4)
                        .map(|s| WEIGHTS[s] * self.slope_input[s].as_slice()[e])
                        .sum::<f64>();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Rk4;
    use crate::ocp::{ContinuousDynamics, StageJacobians};

    struct Integrator;

    impl ContinuousDynamics for Integrator {
        fn derivative(&self, _: &[f64], u: &[f64], dx: &mut [f64], _: Option<StageJacobians<'_>>) {
            dx[0] = u[0];
        }
    }

    #[test]
    #[should_panic(expected = "the input has 2 entries, the stepper was built for 1")]
    fn a_wrong_size_is_named() {
        let mut rk4 = Rk4::new(1, 1, 0.1).unwrap();
        rk4.step(&Integrator, &[0.0], &[1.0, 2.0], &mut [0.0], None);
    }
}
