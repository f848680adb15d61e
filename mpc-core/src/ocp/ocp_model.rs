//! The stage functions of an optimal control problem, written once per stage.

use crate::DenseMatrix;

/// The sizes of an [`OcpModel`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OcpDimensions {
    /// Stages N: inputs u_0 … u_{N−1}, states x_0 (measured) … x_N.
    pub horizon: usize,
    /// Entries of each state x_k.
    pub state: usize,
    /// Entries of each input u_k.
    pub input: usize,
    /// Gauss-Newton residuals `r_k(x_k, u_k)` of each stage k < N.
    pub stage_residuals: usize,
    /// Gauss-Newton residuals `r_N(x_N)` of the terminal cost.
    pub terminal_residuals: usize,
    /// Path constraint rows `h_k(x_k, u_k)` of each stage k < N.
    pub path_constraints: usize,
}

/// The Jacobians of a stage function with respect to the state and the input, written by the
/// model: `state` is (rows × nx), `input` (rows × nu), both column-major, every entry written.
#[derive(Debug)]
pub struct StageJacobians<'a> {
    /// `∂·/∂x`.
    pub state: &'a mut DenseMatrix,
    /// `∂·/∂u`.
    pub input: &'a mut DenseMatrix,
}

/// An optimal control problem stage by stage, as acados or Crocoddyl state one:
///
/// `min Σ_{k<N} ½‖r_k(x_k, u_k)‖² + ½‖r_N(x_N)‖²` subject to `x_{k+1} = f_k(x_k, u_k)` from the
/// measured `x_0`, input bounds `u_lo ≤ u_k ≤ u_hi`, state bounds `x_lo ≤ x_k ≤ x_hi`
/// (k = 1 … N) and path constraints `h_lo ≤ h_k(x_k, u_k) ≤ h_hi` (k = 0 … N−1).
///
/// Every function writes into caller buffers and receives the model's own workspace (scratch
/// such as an [`crate::ocp::Rk4`] stepper); the Jacobians are requested only when needed. Data
/// that change between solves (a reference, an obstacle) are the model's own, changed through
/// [`crate::ocp::ShootingProblem::model_mut`]; the measured state through
/// [`crate::ocp::ShootingProblem::set_initial_state`].
pub trait OcpModel {
    /// Scratch the stage functions use (e.g. an integrator's buffers).
    type Workspace;

    /// The sizes.
    fn dimensions(&self) -> OcpDimensions;

    /// A fresh workspace.
    fn workspace(&self) -> Self::Workspace;

    /// Writes `x_{k+1} = f_k(x_k, u_k)` into `next` and, when asked, `∂f/∂x` (nx × nx) and
    /// `∂f/∂u` (nx × nu).
    fn dynamics(
        &self,
        workspace: &mut Self::Workspace,
        stage: usize,
        state: &[f64],
        input: &[f64],
        next: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    );

    /// Writes the residuals `r_k(x_k, u_k)` of stage k < N (cost `½‖r_k‖²`) and, when asked,
    /// their Jacobians.
    fn stage_residuals(
        &self,
        workspace: &mut Self::Workspace,
        stage: usize,
        state: &[f64],
        input: &[f64],
        residuals: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    );

    /// Writes the terminal residuals `r_N(x_N)` (cost `½‖r_N‖²`) and, when asked, `∂r_N/∂x`.
    /// Default: none (`terminal_residuals = 0`).
    fn terminal_residuals(
        &self,
        workspace: &mut Self::Workspace,
        state: &[f64],
        residuals: &mut [f64],
        jacobian: Option<&mut DenseMatrix>,
    ) {
        let _ = (workspace, state, residuals, jacobian);
    }

    /// Writes the path constraint values `h_k(x_k, u_k)` of stage k < N and, when asked, their
    /// Jacobians. Default: none (`path_constraints = 0`).
    fn path_constraints(
        &self,
        workspace: &mut Self::Workspace,
        stage: usize,
        state: &[f64],
        input: &[f64],
        values: &mut [f64],
        jacobians: Option<StageJacobians<'_>>,
    ) {
        let _ = (workspace, stage, state, input, values, jacobians);
    }

    /// The sides `(h_lo, h_hi)` of the path constraints (`path_constraints` entries each; `±∞`
    /// frees a side), the same at every stage.
    fn path_bounds(&self) -> (&[f64], &[f64]) {
        (&[], &[])
    }

    /// The input bounds `(u_lo, u_hi)` (nu entries each; `±∞` frees a side).
    fn input_bounds(&self) -> (&[f64], &[f64]);

    /// The state bounds `(x_lo, x_hi)` on x_1 … x_N (nx entries each, `±∞` frees a side), or
    /// empty slices for none. Under single shooting they are rows in the inputs: nonlinear rows,
    /// or linear rows when [`OcpModel::linear_dynamics`] holds.
    fn state_bounds(&self) -> (&[f64], &[f64]) {
        (&[], &[])
    }

    /// Whether the dynamics are affine with constant Jacobians, `f_k(x, u) = A_k x + B_k u + c_k`
    /// (default `false`). Then the state bounds become linear rows `l ≤ Φ µ + c(x_0) ≤ u` whose
    /// matrix is built once and whose offset follows the measured state, as a hand-written
    /// problem would state them; a model that claims it wrongly gets wrong rows.
    fn linear_dynamics(&self) -> bool {
        false
    }
}
