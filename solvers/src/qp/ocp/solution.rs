//! The stage-wise solution of an [`OcpQp`](super::OcpQp) (HPIPM's `ocp_qp_sol`).

use super::ocp_qp::OcpQpDimensions;

/// The primal and dual solution of an [`OcpQp`](super::OcpQp), stage by stage.
///
/// The multipliers follow the sign convention `∇ cost + Σ ν ∇(constraint) = 0`: a bound or row
/// multiplier is positive when its upper side is active, negative when its lower side is, and
/// the dynamics multiplier `π_{k+1}` is that of `A_k x_k + B_k u_k + b_k − x_{k+1} = 0`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OcpQpSolution {
    nx: usize,
    nu: usize,
    /// x_0 … x_N, (N + 1) · nx entries; x_0 is the QP's fixed initial state.
    pub states: Vec<f64>,
    /// u_0 … u_{N−1}, N · nu entries.
    pub inputs: Vec<f64>,
    /// π_1 … π_N, N · nx entries.
    pub dynamics_multipliers: Vec<f64>,
    /// The input bound multipliers of stages 0 … N−1, N · nu entries.
    pub input_bound_multipliers: Vec<f64>,
    /// The state bound multipliers of stages 0 … N, (N + 1) · nx entries (zero at stage 0).
    pub state_bound_multipliers: Vec<f64>,
    /// The general row multipliers of stages 0 … N, Σ_k ng_k entries in stage order.
    pub row_multipliers: Vec<f64>,
}

impl OcpQpSolution {
    /// A zero solution sized for `dimensions`.
    pub fn new(dimensions: &OcpQpDimensions) -> Self {
        let (n, nx, nu) = (dimensions.horizon, dimensions.state, dimensions.input);
        Self {
            nx,
            nu,
            states: vec![0.0; (n + 1) * nx],
            inputs: vec![0.0; n * nu],
            dynamics_multipliers: vec![0.0; n * nx],
            input_bound_multipliers: vec![0.0; n * nu],
            state_bound_multipliers: vec![0.0; (n + 1) * nx],
            row_multipliers: vec![0.0; dimensions.rows.iter().sum()],
        }
    }

    /// x_k (k = 0 … N).
    pub fn state(&self, k: usize) -> &[f64] {
        &self.states[k * self.nx..(k + 1) * self.nx]
    }

    /// u_k (k = 0 … N−1).
    pub fn input(&self, k: usize) -> &[f64] {
        &self.inputs[k * self.nu..(k + 1) * self.nu]
    }

    /// π_{k+1}, the multiplier of the dynamics of stage k (k = 0 … N−1).
    pub fn dynamics_multiplier(&self, k: usize) -> &[f64] {
        &self.dynamics_multipliers[k * self.nx..(k + 1) * self.nx]
    }
}
