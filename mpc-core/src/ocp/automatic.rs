//! Stage functions written once, generic over the scalar, differentiated automatically by
//! forward-mode dual numbers (feature `autodiff`, num-dual's `Dual64`).

use num_dual::{Dual64, DualNum};

use crate::ocp::{OcpDimensions, OcpModel, StageJacobians};
use crate::DenseMatrix;

/// The scalar a [`GenericOcp`]'s stage functions are written for: `f64` for values, a dual
/// number for derivatives. Arithmetic with `f64` constants works with the constant on the right
/// (`x * 2.0`, `x + 1.0`) or converted (`T::from(2.0) * x`), as do `sin`, `cos`, `sqrt`, `powi`, …
/// (num-dual's `DualNum`); `2.0 * x` does not compile for a generic `T` (a trait cannot make
/// `f64: Mul<T>` hold for every scalar).
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// An [`OcpModel`] without derivatives: each stage function is written once, generic over
/// [`Scalar`], and [`Automatic`] differentiates it — a researcher starts here and replaces the
/// hot functions by a hand-written [`OcpModel`] later (the derivative checker verifies both).
pub trait GenericOcp {
    /// The sizes.
    fn dimensions(&self) -> OcpDimensions;

    /// `x_{k+1} = f_k(x_k, u_k)` into `next`.
    fn dynamics<T: Scalar>(&self, stage: usize, state: &[T], input: &[T], next: &mut [T]);

    /// The residuals `r_k(x_k, u_k)` of stage k < N (cost `½‖r_k‖²`).
    fn stage_residuals<T: Scalar>(
        &self,
        stage: usize,
        state: &[T],
        input: &[T],
        residuals: &mut [T],
    );

    /// The terminal residuals `r_N(x_N)`. Default: none.
    fn terminal_residuals<T: Scalar>(&self, state: &[T], residuals: &mut [T]) {
        let _ = (state, residuals);
    }

    /// The path constraint values `h_k(x_k, u_k)`. Default: none.
    fn path_constraints<T: Scalar>(
        &self,
        stage: usize,
        state: &[T],
        input: &[T],
        values: &mut [T],
    ) {
        let _ = (stage, state, input, values);
    }

    /// As [`OcpModel::path_bounds`].
    fn path_bounds(&self) -> (&[f64], &[f64]) {
        (&[], &[])
    }

    /// As [`OcpModel::input_bounds`].
    fn input_bounds(&self) -> (&[f64], &[f64]);

    /// As [`OcpModel::state_bounds`].
    fn state_bounds(&self) -> (&[f64], &[f64]) {
        (&[], &[])
    }

    /// As [`OcpModel::linear_dynamics`].
    fn linear_dynamics(&self) -> bool {
        false
    }
}

/// A [`GenericOcp`] as an [`OcpModel`]: values by the `f64` instance, Jacobians by the `Dual64`
/// instance, one pass per state and input direction (nx + nu passes per Jacobian request).
///
/// # Example
/// ```
/// use mpc_core::ocp::{Automatic, GenericOcp, OcpDimensions, Scalar, ShootingProblem};
/// use mpc_core::Problem;
/// /// ẋ = u over steps of 0.1 s, cost ½Σ(x² + u²).
/// struct Integrator { bounds: ([f64; 1], [f64; 1]) }
/// impl GenericOcp for Integrator {
///     fn dimensions(&self) -> OcpDimensions {
///         OcpDimensions { horizon: 3, state: 1, input: 1, stage_residuals: 2, terminal_residuals: 0, path_constraints: 0 }
///     }
///     fn dynamics<T: Scalar>(&self, _: usize, x: &[T], u: &[T], next: &mut [T]) { next[0] = x[0] + u[0] * 0.1; }
///     fn stage_residuals<T: Scalar>(&self, _: usize, x: &[T], u: &[T], r: &mut [T]) { r[0] = x[0]; r[1] = u[0]; }
///     fn input_bounds(&self) -> (&[f64], &[f64]) { (&self.bounds.0, &self.bounds.1) }
/// }
/// let model = Automatic::new(Integrator { bounds: ([-1.0], [1.0]) });
/// let problem = ShootingProblem::new(model, &[1.0])?;
/// let mut gradient = [0.0; 3];
/// let cost = problem.cost_gradient(&mut problem.workspace(), &[0.0; 3], &mut gradient);
/// assert_eq!(cost, 1.5);
/// assert!((gradient[0] - 0.2).abs() < 1e-15); // u_0 moves x_1 and x_2 by 0.1 each
/// # Ok::<(), mpc_core::CoreError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Automatic<G>(G);

impl<G> Automatic<G> {
    /// Differentiates `model` automatically.
    pub fn new(model: G) -> Self {
        Self(model)
    }

    /// The generic model.
    pub fn model(&self) -> &G {
        &self.0
    }

    /// The generic model, to change its data between solves.
    pub fn model_mut(&mut self) -> &mut G {
        &mut self.0
    }
}

/// The dual-number buffers of an [`Automatic`] model.
#[derive(Debug, Clone)]
pub struct AutomaticWorkspace {
    state: Vec<Dual64>,
    input: Vec<Dual64>,
    output: Vec<Dual64>,
}

/// Evaluates `function` on duals seeded along each of the nx + nu directions: the values into
/// `values` and column d of `[∂/∂x ∂/∂u]` from pass d.
fn differentiate(
    ws: &mut AutomaticWorkspace,
    state: &[f64],
    input: &[f64],
    values: &mut [f64],
    state_jacobian: &mut DenseMatrix,
    input_jacobian: Option<&mut DenseMatrix>,
    mut function: impl FnMut(&[Dual64], &[Dual64], &mut [Dual64]),
) {
    let (nx, rows) = (state.len(), values.len());
    let mut input_jacobian = input_jacobian;
    let directions = nx + input_jacobian.as_ref().map_or(0, |_| input.len());
    ws.output.resize(rows, Dual64::from_re(0.0));
    for direction in 0..directions {
        for (i, (d, &x)) in ws.state.iter_mut().zip(state).enumerate() {
            *d = Dual64::new(x, if i == direction { 1.0 } else { 0.0 });
        }
        for (i, (d, &u)) in ws.input.iter_mut().zip(input).enumerate() {
            *d = Dual64::new(u, if nx + i == direction { 1.0 } else { 0.0 });
        }
        function(&ws.state, &ws.input, &mut ws.output[..rows]);
        let column = if direction < nx {
            state_jacobian.column_mut(direction)
        } else {
            match input_jacobian.as_deref_mut() {
                Some(j) => j.column_mut(direction - nx),
                None => continue,
            }
        };
        for (c, o) in column.iter_mut().zip(&ws.output[..rows]) {
            *c = o.eps;
        }
    }
    if directions == 0 {
        for (d, &x) in ws.state.iter_mut().zip(state) {
            *d = Dual64::from_re(x);
        }
        for (d, &u) in ws.input.iter_mut().zip(input) {
            *d = Dual64::from_re(u);
        }
        function(&ws.state, &ws.input, &mut ws.output[..rows]);
    }
    for (v, o) in values.iter_mut().zip(&ws.output[..rows]) {
        *v = o.re;
    }
}

impl<G: GenericOcp> OcpModel for Automatic<G> {
    type Workspace = AutomaticWorkspace;

    fn dimensions(&self) -> OcpDimensions {
        self.0.dimensions()
    }

    fn workspace(&self) -> AutomaticWorkspace {
        let d = self.0.dimensions();
        let rows = d
            .state
            .max(d.stage_residuals)
            .max(d.terminal_residuals)
            .max(d.path_constraints);
        AutomaticWorkspace {
            state: vec![Dual64::from_re(0.0); d.state],
            input: vec![Dual64::from_re(0.0); d.input],
            output: Vec::with_capacity(rows),
        }
    }

    fn dynamics(
        &self,
        ws: &mut AutomaticWorkspace,
        stage: usize,
        state: &[f64],
        input: &[f64],
        next: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        match jacobians {
            None => self.0.dynamics::<f64>(stage, state, input, next),
            Some(j) => differentiate(
                ws,
                state,
                input,
                next,
                j.state,
                Some(j.input),
                |x, u, out| {
                    self.0.dynamics(stage, x, u, out);
                },
            ),
        }
    }

    fn stage_residuals(
        &self,
        ws: &mut AutomaticWorkspace,
        stage: usize,
        state: &[f64],
        input: &[f64],
        residuals: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        match jacobians {
            None => self
                .0
                .stage_residuals::<f64>(stage, state, input, residuals),
            Some(j) => differentiate(
                ws,
                state,
                input,
                residuals,
                j.state,
                Some(j.input),
                |x, u, out| {
                    self.0.stage_residuals(stage, x, u, out);
                },
            ),
        }
    }

    fn terminal_residuals(
        &self,
        ws: &mut AutomaticWorkspace,
        state: &[f64],
        residuals: &mut [f64],
        jacobian: Option<&mut DenseMatrix>,
    ) {
        match jacobian {
            None => self.0.terminal_residuals::<f64>(state, residuals),
            Some(j) => differentiate(ws, state, &[], residuals, j, None, |x, _, out| {
                self.0.terminal_residuals(x, out);
            }),
        }
    }

    fn path_constraints(
        &self,
        ws: &mut AutomaticWorkspace,
        stage: usize,
        state: &[f64],
        input: &[f64],
        values: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        match jacobians {
            None => self.0.path_constraints::<f64>(stage, state, input, values),
            Some(j) => differentiate(
                ws,
                state,
                input,
                values,
                j.state,
                Some(j.input),
                |x, u, out| {
                    self.0.path_constraints(stage, x, u, out);
                },
            ),
        }
    }

    fn path_bounds(&self) -> (&[f64], &[f64]) {
        self.0.path_bounds()
    }

    fn input_bounds(&self) -> (&[f64], &[f64]) {
        self.0.input_bounds()
    }

    fn state_bounds(&self) -> (&[f64], &[f64]) {
        self.0.state_bounds()
    }

    fn linear_dynamics(&self) -> bool {
        self.0.linear_dynamics()
    }
}
