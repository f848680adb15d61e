//! Per-evaluation buffers of the PPFC problem.

use mpc_kinematics::KinematicsWorkspace;

/// Rows of the nonlinear Gauss-Newton residuals per stage: plane distance (1), alignment
/// n × n_{d,t} (3), tangential velocity (1).
pub(crate) const NONLINEAR_ROWS: usize = 5;

/// Scratch data for evaluating a [`crate::PpfcProblem`], created once by
/// [`mpc_core::Problem::workspace`]; evaluations never allocate.
///
/// # Allocation
/// O(h_p · n) for the predicted states and stage derivatives plus eight n × n matrices for the
/// structured Gauss-Newton matrix.
#[derive(Debug, Clone)]
pub struct PpfcWorkspace {
    pub(crate) kinematics: KinematicsWorkspace,
    /// Predicted q_i, stage-major (rad).
    pub(crate) q: Vec<f64>,
    /// Predicted q̇_i, stage-major (rad/s).
    pub(crate) qdot: Vec<f64>,
    /// ∂ℓ/∂q_i per stage.
    pub(crate) state_gradient_q: Vec<f64>,
    /// ∂ℓ/∂q̇_i per stage.
    pub(crate) state_gradient_qdot: Vec<f64>,
    /// Jacobian of the nonlinear residuals with respect to q_i, per stage (5 × n, column-major).
    pub(crate) residual_jacobian_q: Vec<f64>,
    /// Jacobian of the nonlinear residuals with respect to q̇_i, per stage (5 × n, column-major).
    pub(crate) residual_jacobian_qdot: Vec<f64>,
    /// Nonlinear residual values per stage (5).
    pub(crate) residual_values: Vec<f64>,
    /// Suffix sums of the stage Gauss-Newton blocks (six n × n matrices), then the two n × n
    /// combinations every block of a row of blocks is made of.
    pub(crate) suffix_sums: Vec<f64>,
}

impl PpfcWorkspace {
    pub(crate) fn new(kinematics: KinematicsWorkspace, horizon: usize, dof: usize) -> Self {
        let stage = horizon * dof;
        Self {
            kinematics,
            q: vec![0.0; stage],
            qdot: vec![0.0; stage],
            state_gradient_q: vec![0.0; stage],
            state_gradient_qdot: vec![0.0; stage],
            residual_jacobian_q: vec![0.0; stage * NONLINEAR_ROWS],
            residual_jacobian_qdot: vec![0.0; stage * NONLINEAR_ROWS],
            residual_values: vec![0.0; horizon * NONLINEAR_ROWS],
            suffix_sums: vec![0.0; 8 * dof * dof],
        }
    }

    /// Predicted joint positions of the last evaluation, stage-major (h_p · n, rad).
    pub fn predicted_positions(&self) -> &[f64] {
        &self.q
    }

    /// Predicted joint velocities of the last evaluation, stage-major (h_p · n, rad/s).
    pub fn predicted_velocities(&self) -> &[f64] {
        &self.qdot
    }
}
