//! # mpc-solvers
//!
//! Interchangeable solvers for [`mpc_core::Problem`]s.

// --- finite differences and gradient checking (owned by the finite-difference work) ---

mod check_support;
#[cfg(test)]
mod check_test_problem;
mod comparison;
mod curvature_check;
mod difference_stencil;
mod finite_difference;
mod gauss_newton_check;
mod gradient_check;

pub use comparison::{ComponentError, Discrepancy, EntryError};
pub use curvature_check::{check_curvature, CurvatureCheckReport};
pub use finite_difference::{FiniteDifference, FiniteDifferenceScheme, FiniteDifferenceWorkspace};
pub use gauss_newton_check::{check_gauss_newton, GaussNewtonCheckReport};
pub use gradient_check::{
    check_gradient, DifferenceMethod, GradientCheckOptions, GradientCheckReport, TermCheck,
    TermSumCheck,
};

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
