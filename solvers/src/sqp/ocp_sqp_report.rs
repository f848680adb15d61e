//! What one solve of [`MultipleShootingSqp`](super::MultipleShootingSqp) did.

use mpc_core::SolveStatus;

/// The outcome of [`MultipleShootingSqp::solve`](super::MultipleShootingSqp::solve).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OcpSqpReport {
    /// How the solve ended.
    pub status: SolveStatus,
    /// SQP iterations (each one linearisation and one QP).
    pub iterations: usize,
    /// Interior-point iterations over all QPs.
    pub qp_iterations: usize,
    /// `Σ_k ½‖r_k‖² + ½‖r_N‖²` at the returned iterate.
    pub cost: f64,
    /// The largest constraint violation at the returned iterate: shooting gaps
    /// `‖f(x_k, u_k) − x_{k+1}‖∞`, path rows and bounds.
    pub infeasibility: f64,
    /// `‖∇f + Jᵀλ‖∞` at the returned iterate with the last QP's multipliers, divided by
    /// `max(1, ‖∇f‖∞)` at the first iterate (as `SolverSettings::tolerance` is).
    pub stationarity: f64,
}
