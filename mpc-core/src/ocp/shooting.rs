//! An [`OcpModel`] as a nonlinear program over its input sequence (single shooting).

use crate::constraints::check_interval;
use crate::ocp::jacobian_target::JacobianTarget;
use crate::ocp::matrix_product::multiply_slices;
use crate::ocp::{OcpDimensions, OcpModel, ShootingWorkspace, StageJacobians, StageModes};
use crate::{
    Constraints, CoreError, CostTerms, DenseMatrix, DiscreteModes, GaussNewton, JacobianPattern,
    LinearConstraints, NonlinearConstraints, Problem, Shift, StageLayout, StageModel,
    StageStructure, StateEntry,
};

/// The [`OcpModel`] `M` under single shooting: the decision is µ = [u_0; …; u_{N−1}], the
/// states are rolled out from the measured x_0, and the framework builds
///
/// - the cost `Σ ½‖r_k‖² + ½‖r_N‖²` and its gradient by the adjoint recursion
///   `λ_N = R_Nᵀ r_N`, `∇_{u_k} f = R_{u,k}ᵀ r_k + B_kᵀ λ_{k+1}`,
///   `λ_k = R_{x,k}ᵀ r_k + A_kᵀ λ_{k+1}` — O(N · (nx² + nx · nu));
/// - the Gauss-Newton residuals and their Jacobian ([`GaussNewton`]) through the input
///   sensitivities `Φ_{k,j} = ∂x_k/∂u_j` (`Φ_{j+1,j} = B_j`, `Φ_{k+1,j} = A_k Φ_{k,j}`);
/// - the input bounds as bounds on µ, and the path constraints and state bounds as
///   [`NonlinearConstraints`] rows (stage by stage: the path rows of stage k, k = 0 … N−1, then
///   the bounded state entries of x_k, k = 1 … N), with their Jacobian — except for a model with
///   [`OcpModel::linear_dynamics`], whose state bounds are linear rows (the bounded entries of
///   x_k, k = 1 … N, in that order) with a constant matrix and an offset that follows x_0.
///
/// The predicted states of the last evaluation are in [`ShootingWorkspace::states`].
#[derive(Debug, Clone)]
pub struct ShootingProblem<M> {
    model: M,
    dimensions: OcpDimensions,
    initial_state: Vec<f64>,
    constraints: Constraints,
    bounded_states: Vec<usize>,
    /// With [`OcpModel::linear_dynamics`]: the free response of the state rows as a map of x_0.
    linear_states: Option<FreeResponse>,
    row_lower: Vec<f64>,
    row_upper: Vec<f64>,
    row_names: Vec<String>,
    /// The block lower-triangular pattern of the rows' Jacobian: a row of stage k touches
    /// u_0 … u_k (a state row of x_k, u_0 … u_{k−1}).
    row_pattern: JacobianPattern,
    /// The constant `A`, `B` of [`StageStructure`], not read (the dynamics are time-varying).
    unused_dynamics: DenseMatrix,
    /// "stage k" for every stage, then "terminal": the cost terms.
    term_names: Vec<String>,
}

/// The states under zero inputs of affine dynamics, `x_k(0) = Ψ_k x_0 + d_k`, so the offsets of
/// linear state rows follow a new x_0 without evaluating the model.
#[derive(Debug, Clone)]
struct FreeResponse {
    /// `Ψ_k` (nx × nx) for k = 1 … N.
    transition: Vec<DenseMatrix>,
    /// `d_k` (nx) for k = 1 … N.
    drift: Vec<f64>,
    /// The offsets of the state rows, rebuilt by `set_initial_state`.
    offsets: Vec<f64>,
}

impl<M: OcpModel> ShootingProblem<M> {
    /// The shooting problem of `model` from the measured state `initial_state`.
    ///
    /// The model's bounds and sides are read here, once: change them by building a new problem.
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] for an initial state, bounds or path sides of the wrong
    /// size; [`CoreError::NonFinite`] for a non-finite initial state or a NaN (or wrongly
    /// infinite) side; [`CoreError::EmptyInterval`] for a lower side above an upper one;
    /// [`CoreError::InvalidSetting`] for a zero horizon, state or input dimension.
    pub fn new(model: M, initial_state: &[f64]) -> Result<Self, CoreError> {
        let dimensions = model.dimensions();
        let OcpDimensions {
            horizon: n,
            state: nx,
            input: nu,
            path_constraints: nh,
            ..
        } = dimensions;
        if n == 0 || nx == 0 || nu == 0 {
            return Err(CoreError::InvalidSetting {
                field: "OCP dimensions",
                reason: format!("horizon, state and input must be positive, got {dimensions:?}"),
            });
        }
        let (input_lower, input_upper) = model.input_bounds();
        check_interval("input bounds", input_lower, input_upper, nu)?;
        let constraints = Constraints::with_bounds(input_lower.repeat(n), input_upper.repeat(n))?;
        let (path_lower, path_upper) = model.path_bounds();
        check_interval("path constraint sides", path_lower, path_upper, nh)?;
        let (state_lower, state_upper) = model.state_bounds();
        let bounded_states: Vec<usize> = if state_lower.is_empty() && state_upper.is_empty() {
            Vec::new()
        } else {
            check_interval("state bounds", state_lower, state_upper, nx)?;
            (0..nx)
                .filter(|&i| state_lower[i].is_finite() || state_upper[i].is_finite())
                .collect()
        };
        let mut row_lower = Vec::new();
        let mut row_upper = Vec::new();
        let mut row_names = Vec::new();
        let mut row_widths = Vec::new();
        for k in 0..n {
            row_lower.extend_from_slice(path_lower);
            row_upper.extend_from_slice(path_upper);
            row_names.extend((0..nh).map(|j| format!("path constraint {j}, stage {k}")));
            row_widths.extend(std::iter::repeat_n((k + 1) * nu, nh));
        }
        let linear_states = model.linear_dynamics() && !bounded_states.is_empty();
        let state_sides = (state_lower.to_vec(), state_upper.to_vec());
        if !linear_states {
            for k in 1..=n {
                for &i in &bounded_states {
                    row_lower.push(state_lower[i]);
                    row_upper.push(state_upper[i]);
                    row_names.push(format!("state {i} bound, stage {k}"));
                    row_widths.push(k * nu);
                }
            }
        }
        let mut problem = Self {
            model,
            dimensions,
            initial_state: vec![0.0; nx],
            constraints,
            bounded_states,
            linear_states: None,
            row_lower,
            row_upper,
            row_names,
            row_pattern: JacobianPattern::new(
                n * nu,
                row_widths.into_iter().map(|w| (0..w).collect()).collect(),
            )?,
            unused_dynamics: DenseMatrix::zeros(0, 0),
            term_names: (0..n)
                .map(|k| format!("stage {k}"))
                .chain(std::iter::once("terminal".to_owned()))
                .collect(),
        };
        if linear_states {
            problem.build_linear_state_rows(&state_sides.0, &state_sides.1)?;
        }
        problem.set_initial_state(initial_state)?;
        Ok(problem)
    }

    /// With affine dynamics: the state rows `l ≤ Φ µ + x_k(0) ≤ u` as linear rows (`Φ` from one
    /// rollout with Jacobians, constant), and the free response map for their offsets.
    fn build_linear_state_rows(
        &mut self,
        state_lower: &[f64],
        state_upper: &[f64],
    ) -> Result<(), CoreError> {
        let OcpDimensions {
            horizon: n,
            state: nx,
            input: nu,
            ..
        } = self.dimensions;
        let mut workspace = ShootingWorkspace::new(self.dimensions, self.model.workspace());
        // x_0 is still zero here: the rollout gives the drift d_k.
        self.rollout_with(&mut workspace, &vec![0.0; n * nu], true);
        self.sensitivities(&mut workspace);
        let nb = self.bounded_states.len();
        let mut matrix = DenseMatrix::zeros(n * nb, n * nu);
        let (mut lower, mut upper) = (Vec::with_capacity(n * nb), Vec::with_capacity(n * nb));
        for k in 1..=n {
            for (t, &i) in self.bounded_states.iter().enumerate() {
                let row = (k - 1) * nb + t;
                for j in 0..k {
                    let sensitivity = self.sensitivity(&workspace, k, j);
                    for c in 0..nu {
                        matrix.set(row, j * nu + c, sensitivity[c * nx + i]);
                    }
                }
                lower.push(state_lower[i]);
                upper.push(state_upper[i]);
            }
        }
        let mut transition = vec![DenseMatrix::zeros(nx, nx); n];
        let mut identity = DenseMatrix::zeros(nx, nx);
        for i in 0..nx {
            identity.set(i, i, 1.0);
        }
        for k in 1..=n {
            let (earlier, later) = transition.split_at_mut(k - 1);
            let previous = earlier.last().unwrap_or(&identity);
            crate::ocp::matrix_product::multiply(
                &workspace.dynamics_state[k - 1],
                previous,
                &mut later[0],
            );
        }
        let drift = workspace.states[nx..].to_vec();
        let rows = LinearConstraints::new(matrix, vec![0.0; n * nb], lower, upper)?;
        self.constraints = self.constraints.clone().with_linear(rows)?;
        self.linear_states = Some(FreeResponse {
            transition,
            drift,
            offsets: vec![0.0; n * nb],
        });
        Ok(())
    }

    /// The model.
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The model, to change its data between solves (a reference, an obstacle). Its dimensions
    /// and bounds must not change, nor, with [`OcpModel::linear_dynamics`], its dynamics (the
    /// linear state rows were built from them by [`ShootingProblem::new`]).
    pub fn model_mut(&mut self) -> &mut M {
        &mut self.model
    }

    /// The sizes.
    pub fn dimensions(&self) -> OcpDimensions {
        self.dimensions
    }

    /// The measured state x_0.
    pub fn initial_state(&self) -> &[f64] {
        &self.initial_state
    }

    /// Sets the measured state x_0 (no allocation).
    ///
    /// # Errors
    /// [`CoreError::DimensionMismatch`] for a wrong length, [`CoreError::NonFinite`] for a
    /// non-finite entry.
    pub fn set_initial_state(&mut self, state: &[f64]) -> Result<(), CoreError> {
        if state.len() != self.dimensions.state {
            return Err(CoreError::DimensionMismatch {
                what: "initial state",
                expected: self.dimensions.state,
                found: state.len(),
            });
        }
        if let Some(index) = state.iter().position(|v| !v.is_finite()) {
            return Err(CoreError::NonFinite {
                what: "initial state",
                index,
                value: state[index],
            });
        }
        self.initial_state.copy_from_slice(state);
        if let Some(free) = &mut self.linear_states {
            let nx = self.dimensions.state;
            let nb = self.bounded_states.len();
            for (k, psi) in free.transition.iter().enumerate() {
                for (t, &i) in self.bounded_states.iter().enumerate() {
                    free.offsets[k * nb + t] = free.drift[k * nx + i] + psi.row_dot(i, state);
                }
            }
            if let Some(linear) = self.constraints.linear_mut() {
                linear.set_offset(&free.offsets)?;
            }
        }
        Ok(())
    }

    /// Rolls the states out from x_0 under the inputs `mu` into the workspace (and the dynamics
    /// Jacobians when `jacobians`); [`ShootingWorkspace::states`] then holds x_0 … x_N. With
    /// [`OcpModel::linear_dynamics`] the Jacobians are constant: the workspace holds them from
    /// [`Problem::workspace`] on, and a rollout does not evaluate them again.
    pub fn rollout(
        &self,
        workspace: &mut ShootingWorkspace<M::Workspace>,
        mu: &[f64],
        jacobians: bool,
    ) {
        self.rollout_with(workspace, mu, jacobians && !self.model.linear_dynamics());
    }

    /// [`ShootingProblem::rollout`], evaluating the dynamics Jacobians exactly when `jacobians`.
    fn rollout_with(
        &self,
        workspace: &mut ShootingWorkspace<M::Workspace>,
        mu: &[f64],
        jacobians: bool,
    ) {
        let (nx, nu) = (self.dimensions.state, self.dimensions.input);
        workspace.states[..nx].copy_from_slice(&self.initial_state);
        for k in 0..self.dimensions.horizon {
            let (done, next) = workspace.states.split_at_mut((k + 1) * nx);
            let jacobians = jacobians.then(|| StageJacobians {
                state: &mut workspace.dynamics_state[k],
                input: &mut workspace.dynamics_input[k],
            });
            self.model.dynamics(
                &mut workspace.model,
                k,
                &done[k * nx..],
                &mu[k * nu..(k + 1) * nu],
                &mut next[..nx],
                jacobians,
            );
        }
    }

    /// Evaluates every stage's residuals (and their Jacobians) at the rolled-out states; returns
    /// the cost.
    fn residuals_at_states(
        &self,
        workspace: &mut ShootingWorkspace<M::Workspace>,
        mu: &[f64],
        jacobians: bool,
    ) -> f64 {
        let OcpDimensions {
            horizon: n,
            state: nx,
            input: nu,
            stage_residuals: nr,
            terminal_residuals: nt,
            ..
        } = self.dimensions;
        let ws = workspace;
        for k in 0..n {
            let jacobians = jacobians.then(|| StageJacobians {
                state: &mut ws.residuals_state[k],
                input: &mut ws.residuals_input[k],
            });
            self.model.stage_residuals(
                &mut ws.model,
                k,
                &ws.states[k * nx..(k + 1) * nx],
                &mu[k * nu..(k + 1) * nu],
                &mut ws.residuals[k * nr..(k + 1) * nr],
                jacobians,
            );
        }
        if nt > 0 {
            self.model.terminal_residuals(
                &mut ws.model,
                &ws.states[n * nx..],
                &mut ws.terminal,
                jacobians.then_some(&mut ws.terminal_state),
            );
        }
        let squares = |r: &[f64]| r.iter().map(|v| v * v).sum::<f64>();
        0.5 * (squares(&ws.residuals) + squares(&ws.terminal))
    }

    /// Fills the sensitivities `Φ_{k,j}` from the dynamics Jacobians of the last rollout.
    fn sensitivities(&self, workspace: &mut ShootingWorkspace<M::Workspace>) {
        let OcpDimensions {
            horizon: n,
            state: nx,
            input: nu,
            ..
        } = self.dimensions;
        let block = nx * nu;
        let ws = workspace;
        for k in 1..=n {
            let row = (k - 1) * n;
            let b = ws.dynamics_input[k - 1].as_slice();
            ws.sensitivities[(row + k - 1) * block..(row + k) * block].copy_from_slice(b);
            if k >= 2 {
                let previous = (k - 2) * n;
                for j in 0..k - 1 {
                    let (earlier, later) = ws.sensitivities.split_at_mut(row * block);
                    multiply_slices(
                        &ws.dynamics_state[k - 1],
                        &earlier[(previous + j) * block..(previous + j + 1) * block],
                        nu,
                        &mut later[j * block..(j + 1) * block],
                    );
                }
            }
        }
    }

    /// `Φ_{k,j}` (nx × nu, column-major) for 1 ≤ k ≤ N, j < k.
    fn sensitivity<'w>(
        &self,
        workspace: &'w ShootingWorkspace<M::Workspace>,
        k: usize,
        j: usize,
    ) -> &'w [f64] {
        let block = self.dimensions.state * self.dimensions.input;
        let index = (k - 1) * self.dimensions.horizon + j;
        &workspace.sensitivities[index * block..(index + 1) * block]
    }

    /// Writes `∂(rows)/∂u_j = G Φ_{k,j}` of a row block with state Jacobian `g` (rows × nx)
    /// into `target` (a rows-high block of a column-major matrix with `stride` rows, starting at
    /// `row`, columns of u_j), using `block` as scratch.
    #[allow(clippy::too_many_arguments)]
    fn write_chained(
        &self,
        g: &DenseMatrix,
        sensitivity: &[f64],
        target: &mut JacobianTarget<'_>,
        row: usize,
        j: usize,
        block: &mut [f64],
    ) {
        let (rows, nu) = (g.rows(), self.dimensions.input);
        let block = &mut block[..rows * nu];
        multiply_slices(g, sensitivity, nu, block);
        for c in 0..nu {
            target.set_column_segment(row, j * nu + c, &block[c * rows..(c + 1) * rows]);
        }
    }
}

impl<M: OcpModel> Problem for ShootingProblem<M> {
    type Workspace = ShootingWorkspace<M::Workspace>;

    fn dimension(&self) -> usize {
        self.dimensions.horizon * self.dimensions.input
    }

    fn workspace(&self) -> Self::Workspace {
        let mut workspace = ShootingWorkspace::new(self.dimensions, self.model.workspace());
        if self.model.linear_dynamics() {
            // Constant A_k, B_k: evaluated once here, not at every rollout.
            self.rollout_with(&mut workspace, &vec![0.0; self.dimension()], true);
        }
        workspace
    }

    fn constraints(&self) -> &Constraints {
        &self.constraints
    }

    fn cost(&self, workspace: &mut Self::Workspace, mu: &[f64]) -> f64 {
        self.rollout(workspace, mu, false);
        self.residuals_at_states(workspace, mu, false)
    }

    fn cost_gradient(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        self.rollout(workspace, mu, true);
        let cost = self.residuals_at_states(workspace, mu, true);
        self.adjoint_gradient(workspace, gradient);
        cost
    }

    fn gauss_newton(&self) -> Option<&dyn GaussNewton<Workspace = Self::Workspace>> {
        Some(self)
    }

    fn stage_structure(&self) -> Option<&dyn StageStructure<Workspace = Self::Workspace>> {
        Some(self)
    }

    fn cost_terms(&self) -> Option<&dyn CostTerms<Workspace = Self::Workspace>> {
        Some(self)
    }

    fn nonlinear_constraints(
        &self,
    ) -> Option<&dyn NonlinearConstraints<Workspace = Self::Workspace>> {
        (!self.row_lower.is_empty()).then_some(self as _)
    }
}

impl<M: OcpModel> ShootingProblem<M> {
    /// The gradient by the adjoint recursion from the stage Jacobians of the last rollout and
    /// residual evaluation (both with Jacobians).
    fn adjoint_gradient(
        &self,
        workspace: &mut ShootingWorkspace<M::Workspace>,
        gradient: &mut [f64],
    ) {
        let OcpDimensions {
            horizon: n,
            input: nu,
            stage_residuals: nr,
            terminal_residuals: nt,
            ..
        } = self.dimensions;
        let ws = workspace;
        if nt > 0 {
            ws.terminal_state
                .mul_transpose_vec(&ws.terminal, &mut ws.adjoint);
        } else {
            ws.adjoint.fill(0.0);
        }
        for k in (0..n).rev() {
            let r = &ws.residuals[k * nr..(k + 1) * nr];
            let g = &mut gradient[k * nu..(k + 1) * nu];
            ws.residuals_input[k].mul_transpose_vec(r, g);
            ws.dynamics_input[k].mul_transpose_vec(&ws.adjoint, &mut ws.input_scratch);
            for (gi, bi) in g.iter_mut().zip(&ws.input_scratch) {
                *gi += bi;
            }
            ws.residuals_state[k].mul_transpose_vec(r, &mut ws.adjoint_next);
            ws.dynamics_state[k].mul_transpose_vec(&ws.adjoint, &mut ws.state_scratch);
            for (a, (rx, ax)) in ws
                .adjoint
                .iter_mut()
                .zip(ws.adjoint_next.iter().zip(&ws.state_scratch))
            {
                *a = rx + ax;
            }
        }
    }
}

impl<M: OcpModel> GaussNewton for ShootingProblem<M> {
    type Workspace = ShootingWorkspace<M::Workspace>;

    fn residual_count(&self) -> usize {
        self.dimensions.horizon * self.dimensions.stage_residuals
            + self.dimensions.terminal_residuals
    }

    fn cost_offset(&self) -> f64 {
        0.0
    }

    fn residuals(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        residuals: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        let OcpDimensions {
            horizon: n,
            input: nu,
            stage_residuals: nr,
            terminal_residuals: nt,
            ..
        } = self.dimensions;
        self.rollout(workspace, mu, true);
        self.residuals_at_states(workspace, mu, true);
        self.sensitivities(workspace);
        let ws = workspace;
        residuals[..n * nr].copy_from_slice(&ws.residuals);
        residuals[n * nr..].copy_from_slice(&ws.terminal);
        let mut jacobian = JacobianTarget::Dense(jacobian);
        jacobian.clear();
        let mut block = std::mem::take(&mut ws.block);
        for k in 0..n {
            let row = k * nr;
            for c in 0..nu {
                jacobian.set_column_segment(row, k * nu + c, ws.residuals_input[k].column(c));
            }
            for j in 0..k {
                self.write_chained(
                    &ws.residuals_state[k],
                    self.sensitivity(ws, k, j),
                    &mut jacobian,
                    row,
                    j,
                    &mut block,
                );
            }
        }
        if nt > 0 {
            for j in 0..n {
                self.write_chained(
                    &ws.terminal_state,
                    self.sensitivity(ws, n, j),
                    &mut jacobian,
                    n * nr,
                    j,
                    &mut block,
                );
            }
        }
        ws.block = block;
    }
}

impl<M: OcpModel> ShootingProblem<M> {
    /// Writes every row's value (and, with `jacobian`, its Jacobian) at the rolled-out states.
    fn rows(
        &self,
        workspace: &mut ShootingWorkspace<M::Workspace>,
        mu: &[f64],
        values: &mut [f64],
        mut jacobian: Option<JacobianTarget<'_>>,
    ) {
        let OcpDimensions {
            horizon: n,
            state: nx,
            input: nu,
            path_constraints: nh,
            ..
        } = self.dimensions;
        let with_jacobian = jacobian.is_some();
        self.rollout(workspace, mu, with_jacobian);
        if with_jacobian {
            self.sensitivities(workspace);
        }
        if let Some(j) = jacobian.as_mut() {
            j.clear();
        }
        let ws = workspace;
        let mut block = std::mem::take(&mut ws.block);
        for k in 0..n {
            let jacobians = with_jacobian.then_some(StageJacobians {
                state: &mut ws.path_state,
                input: &mut ws.path_input,
            });
            if nh == 0 {
                break;
            }
            self.model.path_constraints(
                &mut ws.model,
                k,
                &ws.states[k * nx..(k + 1) * nx],
                &mu[k * nu..(k + 1) * nu],
                &mut ws.path,
                jacobians,
            );
            let row = k * nh;
            values[row..row + nh].copy_from_slice(&ws.path);
            if let Some(jacobian) = jacobian.as_mut() {
                for c in 0..nu {
                    jacobian.set_column_segment(row, k * nu + c, ws.path_input.column(c));
                }
                for j in 0..k {
                    self.write_chained(
                        &ws.path_state,
                        self.sensitivity(ws, k, j),
                        jacobian,
                        row,
                        j,
                        &mut block,
                    );
                }
            }
        }
        let nb = if self.linear_states.is_some() {
            0
        } else {
            self.bounded_states.len()
        };
        for k in 1..=n {
            for (t, &i) in self.bounded_states.iter().take(nb).enumerate() {
                let row = n * nh + (k - 1) * nb + t;
                values[row] = ws.states[k * nx + i];
                if let Some(jacobian) = jacobian.as_mut() {
                    for j in 0..k {
                        let sensitivity = self.sensitivity(ws, k, j);
                        for c in 0..nu {
                            jacobian.set(row, j * nu + c, sensitivity[c * nx + i]);
                        }
                    }
                }
            }
        }
        ws.block = block;
    }
}

impl<M: OcpModel> NonlinearConstraints for ShootingProblem<M> {
    type Workspace = ShootingWorkspace<M::Workspace>;

    fn constraint_count(&self) -> usize {
        self.row_lower.len()
    }

    fn lower(&self) -> &[f64] {
        &self.row_lower
    }

    fn upper(&self) -> &[f64] {
        &self.row_upper
    }

    fn row_name(&self, row: usize) -> Option<&str> {
        self.row_names.get(row).map(String::as_str)
    }

    fn values(&self, workspace: &mut Self::Workspace, mu: &[f64], values: &mut [f64]) {
        self.rows(workspace, mu, values, None);
    }

    fn values_jacobian(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        values: &mut [f64],
        jacobian: &mut DenseMatrix,
    ) {
        self.rows(workspace, mu, values, Some(JacobianTarget::Dense(jacobian)));
    }

    fn jacobian_pattern(&self) -> Option<&JacobianPattern> {
        Some(&self.row_pattern)
    }

    fn values_sparse_jacobian(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        values: &mut [f64],
        jacobian_values: &mut [f64],
    ) -> bool {
        let target = JacobianTarget::Prefix {
            pattern: &self.row_pattern,
            values: jacobian_values,
        };
        self.rows(workspace, mu, values, Some(target));
        true
    }
}

/// µ is the input sequence: the runner applies u_0 and shifts by one stage (the last input
/// repeated).
impl<M: OcpModel> Shift for ShootingProblem<M> {
    fn input_dimension(&self) -> usize {
        self.dimensions.input
    }
}

/// The model's stage modes, recomputed from the rollout of µ.
impl<M: StageModes> DiscreteModes for ShootingProblem<M> {
    fn mode_count(&self) -> usize {
        self.model.mode_count()
    }

    fn modes(&self) -> &[usize] {
        self.model.modes()
    }

    fn set_modes(&mut self, modes: &[usize]) -> Result<(), CoreError> {
        self.model.set_modes(modes)
    }

    fn modes_for(&self, workspace: &mut Self::Workspace, mu: &[f64], modes: &mut [usize]) {
        self.rollout(workspace, mu, false);
        self.model.modes_for_states(&workspace.states, mu, modes);
    }
}

/// The Gauss-Newton curvature in stage form, with the dynamics linearised around the rollout of
/// µ (`A_k`, `B_k` change with µ: time-varying), so PG-SQP can take Riccati steps.
impl<M: OcpModel> StageStructure for ShootingProblem<M> {
    type Workspace = ShootingWorkspace<M::Workspace>;

    fn stage_layout(&self) -> StageLayout {
        StageLayout {
            stages: self.dimensions.horizon,
            state_dimension: self.dimensions.state,
            input_dimension: self.dimensions.input,
        }
    }

    fn state_transition(&self) -> &DenseMatrix {
        &self.unused_dynamics
    }

    fn input_matrix(&self) -> &DenseMatrix {
        &self.unused_dynamics
    }

    fn time_varying(&self) -> bool {
        true
    }

    /// With linear dynamics, linear row (k − 1)·n_b + t bounds x_k at the t-th bounded state.
    fn state_row(&self, row: usize) -> Option<StateEntry> {
        self.linear_states.as_ref()?;
        let nb = self.bounded_states.len();
        let stage = row / nb + 1;
        (stage <= self.dimensions.horizon).then(|| StateEntry {
            stage,
            component: self.bounded_states[row % nb],
        })
    }

    fn cost_gradient_stage_model(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
        model: &mut StageModel,
    ) -> f64 {
        self.rollout(workspace, mu, true);
        let cost = self.residuals_at_states(workspace, mu, true);
        self.adjoint_gradient(workspace, gradient);
        let ws = workspace;
        for k in 0..self.dimensions.horizon {
            gram(
                &ws.residuals_state[k],
                &ws.residuals_state[k],
                model.state_hessian_mut(k),
            );
            gram(
                &ws.residuals_input[k],
                &ws.residuals_state[k],
                model.cross_hessian_mut(k),
            );
            gram(
                &ws.residuals_input[k],
                &ws.residuals_input[k],
                model.input_hessian_mut(k),
            );
            if let Some(a) = model.state_transition_mut(k) {
                a.copy_from_slice(ws.dynamics_state[k].as_slice());
            }
            if let Some(b) = model.input_matrix_mut(k) {
                b.copy_from_slice(ws.dynamics_input[k].as_slice());
            }
        }
        let terminal = model.state_hessian_mut(self.dimensions.horizon);
        if self.dimensions.terminal_residuals > 0 {
            gram(&ws.terminal_state, &ws.terminal_state, terminal);
        } else {
            terminal.fill(0.0);
        }
        cost
    }
}

/// `out = aᵀ b` (column-major, `a` r × p, `b` r × q, `out` p × q).
fn gram(a: &DenseMatrix, b: &DenseMatrix, out: &mut [f64]) {
    let p = a.cols();
    for j in 0..b.cols() {
        for i in 0..p {
            out[j * p + i] = a
                .column(i)
                .iter()
                .zip(b.column(j))
                .map(|(x, y)| x * y)
                .sum();
        }
    }
}

/// One term per stage, `½‖r_k(x_k, u_k)‖²` ("stage k"), and the terminal cost `½‖r_N(x_N)‖²`
/// ("terminal"), so a gradient check names the stage whose derivatives are wrong, at any
/// horizon (a [`crate::TermSelection`] can name the first
/// [`crate::TermSelection::MAX_TERMS`] of them).
impl<M: OcpModel> CostTerms for ShootingProblem<M> {
    type Workspace = ShootingWorkspace<M::Workspace>;

    fn term_count(&self) -> usize {
        self.term_names.len()
    }

    fn term_name(&self, term: usize) -> &str {
        &self.term_names[term]
    }

    fn term_cost_gradient(
        &self,
        workspace: &mut Self::Workspace,
        term: usize,
        mu: &[f64],
        gradient: &mut [f64],
    ) -> f64 {
        let OcpDimensions {
            horizon: n,
            input: nu,
            stage_residuals: nr,
            ..
        } = self.dimensions;
        self.rollout(workspace, mu, true);
        self.residuals_at_states(workspace, mu, true);
        let ws = workspace;
        gradient.fill(0.0);
        // The adjoint of one term: λ at its stage, then back through the dynamics only.
        let value = if term < n {
            let r = &ws.residuals[term * nr..(term + 1) * nr];
            ws.residuals_input[term]
                .mul_transpose_vec(r, &mut gradient[term * nu..(term + 1) * nu]);
            ws.residuals_state[term].mul_transpose_vec(r, &mut ws.adjoint);
            0.5 * r.iter().map(|v| v * v).sum::<f64>()
        } else {
            ws.terminal_state
                .mul_transpose_vec(&ws.terminal, &mut ws.adjoint);
            0.5 * ws.terminal.iter().map(|v| v * v).sum::<f64>()
        };
        for k in (0..term.min(n)).rev() {
            ws.dynamics_input[k]
                .mul_transpose_vec(&ws.adjoint, &mut gradient[k * nu..(k + 1) * nu]);
            ws.dynamics_state[k].mul_transpose_vec(&ws.adjoint, &mut ws.adjoint_next);
            std::mem::swap(&mut ws.adjoint, &mut ws.adjoint_next);
        }
        value
    }
}
