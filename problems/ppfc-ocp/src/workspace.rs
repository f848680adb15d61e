//! Per-evaluation buffers of the PPFC problem.

use mpc_kinematics::KinematicsWorkspace;

use crate::position_cache::PositionCache;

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
    /// The predicted tool positions of the last evaluation (m, base frame).
    pub(crate) positions: PositionCache,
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
    /// ∂(n_iᵀ n_{d,t,i})/∂q_i of the tilt-cone rows, stage-major, and one row of their Jacobian
    /// with respect to µ.
    pub(crate) tilt_state_gradient: Vec<f64>,
    pub(crate) tilt_row: Vec<f64>,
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
            positions: PositionCache::new(horizon, stage),
            state_gradient_q: vec![0.0; stage],
            state_gradient_qdot: vec![0.0; stage],
            residual_jacobian_q: vec![0.0; stage * NONLINEAR_ROWS],
            residual_jacobian_qdot: vec![0.0; stage * NONLINEAR_ROWS],
            residual_values: vec![0.0; horizon * NONLINEAR_ROWS],
            suffix_sums: vec![0.0; 8 * dof * dof],
            tilt_state_gradient: vec![0.0; stage],
            tilt_row: vec![0.0; stage],
        }
    }

    /// Entry (a, b) of GᵀG, GᵀK and KᵀK for stage `stage`, G and K the Jacobians of its nonlinear
    /// residuals with respect to q and q̇ (of the last evaluation with residual blocks).
    #[inline]
    pub(crate) fn residual_products(
        &self,
        dof: usize,
        stage: usize,
        a: usize,
        b: usize,
    ) -> (f64, f64, f64) {
        let (gk, kk) = self.velocity_products(dof, stage, a, b);
        (self.position_product(dof, stage, a, b), gk, kk)
    }

    /// Entry (a, b) of GᵀG of [`PpfcWorkspace::residual_products`], summed in row order.
    #[inline]
    pub(crate) fn position_product(&self, dof: usize, stage: usize, a: usize, b: usize) -> f64 {
        let (ga, gb) = (
            residual_block(&self.residual_jacobian_q, stage * dof + a),
            residual_block(&self.residual_jacobian_q, stage * dof + b),
        );
        ga.iter().zip(gb).fold(0.0, |sum, (x, y)| sum + x * y)
    }

    /// Entries (a, b) of GᵀK and KᵀK of [`PpfcWorkspace::residual_products`]. K = ∂r/∂q̇ has one
    /// nonzero row, the tangential velocity's (the last: the stage evaluation zeroes the others),
    /// so each entry is one product.
    #[inline]
    pub(crate) fn velocity_products(
        &self,
        dof: usize,
        stage: usize,
        a: usize,
        b: usize,
    ) -> (f64, f64) {
        let last = NONLINEAR_ROWS - 1;
        let (a, b) = (stage * dof + a, stage * dof + b);
        let kb = residual_block(&self.residual_jacobian_qdot, b)[last];
        (
            residual_block(&self.residual_jacobian_q, a)[last] * kb,
            residual_block(&self.residual_jacobian_qdot, a)[last] * kb,
        )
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

/// The `NONLINEAR_ROWS` entries of residual-Jacobian column `column` (a stage's joint).
fn residual_block(jacobian: &[f64], column: usize) -> &[f64] {
    &jacobian[column * NONLINEAR_ROWS..(column + 1) * NONLINEAR_ROWS]
}
