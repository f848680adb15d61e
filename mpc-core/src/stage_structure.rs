//! Optional capability: the stage structure of an optimal control problem, so that a solver can
//! factor its curvature by a Riccati recursion in O(N) instead of a dense O(N³) factorisation.

use crate::DenseMatrix;

/// Sizes of a problem in stage form: µ = [u_0; …; u_{N−1}] with N inputs of `input_dimension`
/// entries each, driving states x_1 … x_N of `state_dimension` entries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StageLayout {
    /// Number of stages N (inputs u_0 … u_{N−1}).
    pub stages: usize,
    /// Entries of each state x_k.
    pub state_dimension: usize,
    /// Entries of each input u_k.
    pub input_dimension: usize,
}

/// A quadratic model of the cost in stage form, around the point µ it was evaluated at: with the
/// deviations `δx_{k+1} = A δx_k + B δu_k`, `δx_0 = 0`,
///
/// `½ δµᵀ H δµ = Σ_{k<N} (½ δx_kᵀ Q_k δx_k + δu_kᵀ S_k δx_k + ½ δu_kᵀ R_k δu_k) + ½ δx_Nᵀ Q_N δx_N`.
///
/// `Q_k` (nx × nx), `S_k` (nu × nx) and `R_k` (nu × nu) are column-major; `Q_k` and `R_k` are
/// symmetric with both triangles filled. `Q_0` and `S_0` multiply `δx_0 = 0`: `Q_0` is not read,
/// `S_0` must be finite.
/// The block accessors panic for a stage index out of range (k > N for `Q_k`, k ≥ N otherwise).
///
/// # Example
/// ```
/// use mpc_core::{StageLayout, StageModel};
/// let layout = StageLayout { stages: 2, state_dimension: 2, input_dimension: 1 };
/// let mut model = StageModel::new(layout);
/// model.input_hessian_mut(1)[0] = 3.0;
/// assert_eq!(model.input_hessian(1), &[3.0]);
/// assert_eq!(model.state_hessian(2).len(), 4);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct StageModel {
    layout: StageLayout,
    state: Vec<f64>,
    cross: Vec<f64>,
    input: Vec<f64>,
    /// With time-varying dynamics: `A_k` (nx × nx) and `B_k` (nx × nu) of every stage k < N.
    dynamics: Option<(Vec<f64>, Vec<f64>)>,
}

impl StageModel {
    /// A zero model of `layout` (allocates the N + 1 state blocks and N cross and input blocks).
    pub fn new(layout: StageLayout) -> Self {
        let (nx, nu, n) = (
            layout.state_dimension,
            layout.input_dimension,
            layout.stages,
        );
        Self {
            layout,
            state: vec![0.0; (n + 1) * nx * nx],
            cross: vec![0.0; n * nu * nx],
            input: vec![0.0; n * nu * nu],
            dynamics: None,
        }
    }

    /// A zero model of `layout` that also holds the dynamics `A_k`, `B_k` of every stage
    /// (linearised around the point the model is evaluated at), for a problem whose
    /// [`StageStructure::time_varying`] holds.
    pub fn with_dynamics(layout: StageLayout) -> Self {
        let (nx, nu, n) = (
            layout.state_dimension,
            layout.input_dimension,
            layout.stages,
        );
        Self {
            dynamics: Some((vec![0.0; n * nx * nx], vec![0.0; n * nx * nu])),
            ..Self::new(layout)
        }
    }

    /// Whether the model holds per-stage dynamics ([`StageModel::with_dynamics`]).
    pub fn has_dynamics(&self) -> bool {
        self.dynamics.is_some()
    }

    /// `A_k` (column-major nx × nx), k ∈ 0..N, of a model with dynamics; `None` otherwise.
    pub fn state_transition(&self, k: usize) -> Option<&[f64]> {
        let size = self.layout.state_dimension.pow(2);
        self.dynamics
            .as_ref()
            .map(|(a, _)| &a[k * size..(k + 1) * size])
    }

    /// `A_k` for writing; `None` for a model without dynamics.
    pub fn state_transition_mut(&mut self, k: usize) -> Option<&mut [f64]> {
        let size = self.layout.state_dimension.pow(2);
        self.dynamics
            .as_mut()
            .map(|(a, _)| &mut a[k * size..(k + 1) * size])
    }

    /// `B_k` (column-major nx × nu), k ∈ 0..N, of a model with dynamics; `None` otherwise.
    pub fn input_matrix(&self, k: usize) -> Option<&[f64]> {
        let size = self.layout.state_dimension * self.layout.input_dimension;
        self.dynamics
            .as_ref()
            .map(|(_, b)| &b[k * size..(k + 1) * size])
    }

    /// `B_k` for writing; `None` for a model without dynamics.
    pub fn input_matrix_mut(&mut self, k: usize) -> Option<&mut [f64]> {
        let size = self.layout.state_dimension * self.layout.input_dimension;
        self.dynamics
            .as_mut()
            .map(|(_, b)| &mut b[k * size..(k + 1) * size])
    }

    /// The layout the model was made for.
    pub fn layout(&self) -> StageLayout {
        self.layout
    }

    /// Sets every block to zero (no allocation).
    pub fn clear(&mut self) {
        self.state.fill(0.0);
        self.cross.fill(0.0);
        self.input.fill(0.0);
        if let Some((a, b)) = &mut self.dynamics {
            a.fill(0.0);
            b.fill(0.0);
        }
    }

    /// `Q_k`, k ∈ 0..=N.
    pub fn state_hessian(&self, k: usize) -> &[f64] {
        let size = self.layout.state_dimension * self.layout.state_dimension;
        &self.state[k * size..(k + 1) * size]
    }

    /// `Q_k` for writing, k ∈ 0..=N.
    pub fn state_hessian_mut(&mut self, k: usize) -> &mut [f64] {
        let size = self.layout.state_dimension * self.layout.state_dimension;
        &mut self.state[k * size..(k + 1) * size]
    }

    /// `S_k`, k ∈ 0..N.
    pub fn cross_hessian(&self, k: usize) -> &[f64] {
        let size = self.layout.input_dimension * self.layout.state_dimension;
        &self.cross[k * size..(k + 1) * size]
    }

    /// `S_k` for writing, k ∈ 0..N.
    pub fn cross_hessian_mut(&mut self, k: usize) -> &mut [f64] {
        let size = self.layout.input_dimension * self.layout.state_dimension;
        &mut self.cross[k * size..(k + 1) * size]
    }

    /// `R_k`, k ∈ 0..N.
    pub fn input_hessian(&self, k: usize) -> &[f64] {
        let size = self.layout.input_dimension * self.layout.input_dimension;
        &self.input[k * size..(k + 1) * size]
    }

    /// `R_k` for writing, k ∈ 0..N.
    pub fn input_hessian_mut(&mut self, k: usize) -> &mut [f64] {
        let size = self.layout.input_dimension * self.layout.input_dimension;
        &mut self.input[k * size..(k + 1) * size]
    }
}

/// One entry `x_k[i]` of the predicted state: `stage` k ∈ 1..=N, `component` i < nx.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateEntry {
    /// The stage k ∈ 1..=N of the state x_k.
    pub stage: usize,
    /// The component i < nx of x_k.
    pub component: usize,
}

/// The stage structure of a problem whose decision is the input sequence µ = [u_0; …; u_{N−1}]
/// of linear dynamics `x_{k+1} = A x_k + B u_k + c_k` from a fixed x_0 (or, with
/// [`StageStructure::time_varying`], dynamics linearised stage by stage, `δx_{k+1} = A_k δx_k +
/// B_k δu_k`), and whose cost curvature is a sum of stage blocks ([`StageModel`]).
///
/// A solver condenses nothing: it factors the model by a Riccati recursion, O(N · nx³), where
/// the condensed m × m matrix (m = N · nu) costs O(N³ · nu³). The model must be the positive
/// semidefinite curvature the problem's [`crate::Curvature`] would give in condensed form (when
/// the problem offers both), e.g. the Gauss-Newton matrix.
pub trait StageStructure {
    /// The problem's workspace type.
    type Workspace;

    /// The sizes; `stages · input_dimension` equals the problem's dimension.
    fn stage_layout(&self) -> StageLayout;

    /// `A` (nx × nx) of the dynamics, the same at every stage (not read when
    /// [`StageStructure::time_varying`] holds).
    fn state_transition(&self) -> &DenseMatrix;

    /// `B` (nx × nu) of the dynamics, the same at every stage (not read when
    /// [`StageStructure::time_varying`] holds).
    fn input_matrix(&self) -> &DenseMatrix;

    /// Whether the dynamics are time-varying (or linearised around µ): then the solver passes a
    /// [`StageModel::with_dynamics`] and [`StageStructure::cost_gradient_stage_model`] writes
    /// every stage's `A_k`, `B_k` into it. Default `false`.
    fn time_varying(&self) -> bool {
        false
    }

    /// The state entry that linear row `row` of the problem's constraints bounds, if it is one:
    /// `Some(e)` when the row's coefficients are `∂x_k[i]/∂µ` of the dynamics (a state bound
    /// written on the inputs, as a condensed problem writes it), so that a solver that keeps the
    /// states as variables (multiple shooting) can put the row on the one variable `x_k[i]`
    /// instead of a dense row of inputs. Solvers check the claim against the dynamics and treat
    /// a row that does not match as an ordinary row. Default: no row is.
    fn state_row(&self, row: usize) -> Option<StateEntry> {
        let _ = row;
        None
    }

    /// Writes `∇f(µ)` into `gradient` and the stage model of the curvature at µ into `model`
    /// (every block overwritten); returns `f(µ)`. No allocation.
    fn cost_gradient_stage_model(
        &self,
        workspace: &mut Self::Workspace,
        mu: &[f64],
        gradient: &mut [f64],
        model: &mut StageModel,
    ) -> f64;
}
