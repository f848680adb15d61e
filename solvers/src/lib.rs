//! # mpc-solvers
//!
//! Interchangeable solvers for [`mpc_core::Problem`]s.

// --- finite differences and gradient checking (owned by the finite-difference work) ---

// --- SQP solvers and run-time selection (owned by the SQP work) ---

mod bfgs;
mod cholesky;
mod clarabel_qp;
mod clarabel_sqp;
mod clarabel_sqp_settings;
mod curvature_model;
mod dual_active_set_qp;
mod line_search;
mod pg_sqp;
mod pg_sqp_settings;
#[cfg(test)]
mod test_problems;
mod vectors;

pub use clarabel_sqp::ClarabelSqp;
pub use clarabel_sqp_settings::ClarabelSqpSettings;
pub use curvature_model::{CurvatureChoice, CurvatureSettings, CurvatureSource};
pub use line_search::LineSearchSettings;
pub use pg_sqp::PgSqp;
pub use pg_sqp_settings::PgSqpSettings;
