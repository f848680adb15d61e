//! The buffers of a single-shooting evaluation.

use crate::ocp::OcpDimensions;
use crate::DenseMatrix;

/// What a [`crate::ocp::ShootingProblem`] evaluation writes: the model's own workspace, the
/// rolled-out states, the stage Jacobians, residuals, adjoints and input sensitivities. Sized
/// once from the [`OcpDimensions`]; evaluations allocate nothing.
#[derive(Debug, Clone)]
pub struct ShootingWorkspace<W> {
    /// The model's workspace.
    pub model: W,
    /// x_0 … x_N, nx entries each, of the last rollout.
    pub(crate) states: Vec<f64>,
    /// `A_k = ∂f_k/∂x` and `B_k = ∂f_k/∂u`, k < N.
    pub(crate) dynamics_state: Vec<DenseMatrix>,
    pub(crate) dynamics_input: Vec<DenseMatrix>,
    /// `r_k`, N · nr entries, and their Jacobians.
    pub(crate) residuals: Vec<f64>,
    pub(crate) residuals_state: Vec<DenseMatrix>,
    pub(crate) residuals_input: Vec<DenseMatrix>,
    /// `r_N` and `∂r_N/∂x`.
    pub(crate) terminal: Vec<f64>,
    pub(crate) terminal_state: DenseMatrix,
    /// Adjoint `λ_k` and scratch vectors.
    pub(crate) adjoint: Vec<f64>,
    pub(crate) adjoint_next: Vec<f64>,
    pub(crate) state_scratch: Vec<f64>,
    pub(crate) input_scratch: Vec<f64>,
    /// `Φ_{k,j} = ∂x_k/∂u_j` (nx × nu) for 1 ≤ k ≤ N, j < k, at index `(k − 1) · N + j`.
    pub(crate) sensitivities: Vec<f64>,
    /// `h_k` of one stage and its Jacobians.
    pub(crate) path: Vec<f64>,
    pub(crate) path_state: DenseMatrix,
    pub(crate) path_input: DenseMatrix,
    /// A (rows × nu) product block.
    pub(crate) block: Vec<f64>,
}

impl<W> ShootingWorkspace<W> {
    /// Buffers for `dimensions`, around the model's workspace `model`.
    pub(crate) fn new(dimensions: OcpDimensions, model: W) -> Self {
        let OcpDimensions {
            horizon: n,
            state: nx,
            input: nu,
            stage_residuals: nr,
            terminal_residuals: nt,
            path_constraints: nh,
        } = dimensions;
        let rows = nr.max(nt).max(nh).max(nx);
        Self {
            model,
            states: vec![0.0; (n + 1) * nx],
            dynamics_state: vec![DenseMatrix::zeros(nx, nx); n],
            dynamics_input: vec![DenseMatrix::zeros(nx, nu); n],
            residuals: vec![0.0; n * nr],
            residuals_state: vec![DenseMatrix::zeros(nr, nx); n],
            residuals_input: vec![DenseMatrix::zeros(nr, nu); n],
            terminal: vec![0.0; nt],
            terminal_state: DenseMatrix::zeros(nt, nx),
            adjoint: vec![0.0; nx],
            adjoint_next: vec![0.0; nx],
            state_scratch: vec![0.0; nx],
            input_scratch: vec![0.0; nu],
            sensitivities: vec![0.0; n * n * nx * nu],
            path: vec![0.0; nh],
            path_state: DenseMatrix::zeros(nh, nx),
            path_input: DenseMatrix::zeros(nh, nu),
            block: vec![0.0; rows * nu],
        }
    }

    /// The states x_0 … x_N of the last evaluation (nx entries each).
    pub fn states(&self) -> &[f64] {
        &self.states
    }
}
