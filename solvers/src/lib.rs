//! # mpc-solvers
//!
//! Interchangeable solvers for [`mpc_core::Problem`]s.
//!
//! ## SQP solvers and run-time selection
//!
//! - [`PgSqp`] (`"pg-sqp"`): SQP on the nonlinear gradient projection method with feasible
//!   iterates; each QP subproblem is solved exactly by an in-crate dense dual active-set method
//!   (Goldfarb–Idnani) on faer, with an Armijo line search on the cost. No allocation after the
//!   first solve of a given size.
//! - [`ClarabelSqp`] (`"clarabel-sqp"`): SQP whose QP subproblems are solved by Clarabel's
//!   interior-point method, with an ℓ1 merit line search; a converged iterate is polished onto
//!   the feasible set.
//!
//! Both take the curvature from the problem when it offers it ([`CurvatureSource`]: exact or
//! semidefinite curvature, then Gauss-Newton `JᵀJ`, then damped BFGS), and report their
//! first-order residual scaled by `max(1, ‖∇f(µ₀)‖∞)`. [`SolverKind`] names them and
//! [`AnySolver`] runs the chosen one through [`mpc_core::Solver`]. Any solver also runs on
//! finite-difference gradients by wrapping the problem in [`FiniteDifference`] (which offers no
//! curvature, so the solvers use BFGS):
//!
//! ```
//! use mpc_core::{Constraints, DenseMatrix, LinearConstraints, Problem, Solver, SolverSettings};
//! use mpc_solvers::{AnySolver, FiniteDifference, FiniteDifferenceScheme, SolverKind};
//!
//! /// f(µ) = (µ₀ − 1)² + (µ₁ − 2)² subject to 0 ≤ µ ≤ 3 and µ₀ + µ₁ ≤ 2.
//! struct Corner(Constraints);
//! impl Problem for Corner {
//!     type Workspace = ();
//!     fn dimension(&self) -> usize { 2 }
//!     fn workspace(&self) {}
//!     fn constraints(&self) -> &Constraints { &self.0 }
//!     fn cost(&self, _: &mut (), mu: &[f64]) -> f64 {
//!         (mu[0] - 1.0).powi(2) + (mu[1] - 2.0).powi(2)
//!     }
//!     fn cost_gradient(&self, w: &mut (), mu: &[f64], g: &mut [f64]) -> f64 {
//!         g[0] = 2.0 * (mu[0] - 1.0);
//!         g[1] = 2.0 * (mu[1] - 2.0);
//!         self.cost(w, mu)
//!     }
//! }
//! fn corner() -> Result<Corner, mpc_core::CoreError> {
//!     let row = LinearConstraints::new(
//!         DenseMatrix::from_rows(&[&[1.0, 1.0]], 2)?,
//!         vec![0.0],
//!         vec![f64::NEG_INFINITY],
//!         vec![2.0],
//!     )?;
//!     Ok(Corner(Constraints::with_bounds(vec![0.0; 2], vec![3.0; 2])?.with_linear(row)?))
//! }
//!
//! // Pick a solver by name, e.g. from a command line or a configuration file.
//! let kind: SolverKind = "pg-sqp".parse()?;
//! let mut solver = AnySolver::new(kind);
//! let problem = corner()?;
//! let mut mu = [0.0, 0.0];
//! let report = solver.solve(&problem, &mut problem.workspace(), &mut mu, &SolverSettings::default())?;
//! assert!(report.status.is_converged());
//! assert!((mu[0] - 0.5).abs() < 1e-8 && (mu[1] - 1.5).abs() < 1e-8);
//!
//! // Every solver on central-difference gradients of the same problem.
//! let numeric = FiniteDifference::new(corner()?, FiniteDifferenceScheme::Central);
//! let mut workspace = numeric.workspace();
//! for kind in SolverKind::ALL {
//!     let mut mu = [0.0, 0.0];
//!     let settings = SolverSettings::default().with_tolerance(1e-7);
//!     let report = AnySolver::new(kind).solve(&numeric, &mut workspace, &mut mu, &settings)?;
//!     assert!(report.status.is_converged(), "{kind}: {report:?}");
//!     assert!((mu[0] - 0.5).abs() < 1e-6 && (mu[1] - 1.5).abs() < 1e-6);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

// --- finite differences and gradient checking (owned by the finite-difference work) ---

mod check_support;
mod comparison;
mod constraint_check;
mod curvature_check;
mod derivative_suite;
mod difference_stencil;
mod finite_difference;
mod gauss_newton_check;
mod gradient_check;

pub use comparison::{ComponentError, Discrepancy, EntryError};
pub use constraint_check::{check_constraint_jacobian, ConstraintCheckReport};
pub use curvature_check::{check_curvature, CurvatureCheckReport};
pub use derivative_suite::{
    check_derivatives, check_derivatives_with_modes, check_point, sample_in_bounds, ComponentLabel,
    DerivativeSuite, SampleFailure, SuiteReport,
};
pub use finite_difference::{FiniteDifference, FiniteDifferenceScheme, FiniteDifferenceWorkspace};
pub use gauss_newton_check::{check_gauss_newton, GaussNewtonCheckReport};
pub use gradient_check::{
    check_gradient, DifferenceMethod, GradientCheckOptions, GradientCheckReport, TermCheck,
    TermSumCheck,
};

// --- SQP solvers and run-time selection (owned by the SQP work) ---

mod active_set_curvature;
mod bfgs;
mod cholesky;
mod clarabel_qp;
mod clarabel_sqp;
mod clarabel_sqp_settings;
mod curvature_model;
mod dual_active_set_qp;
mod lanes;
mod line_search;
mod linearized_constraints;
mod merit_sqp;
mod multiple_shooting;
mod multiplier_estimate;
mod pg_sqp;
mod pg_sqp_settings;
mod qp;
mod qp_form;
mod real_time_iteration;
mod riccati;
mod solver_kind;
mod sparse_columns;
mod sqp;
mod sqp_driver;
mod stage_step;
mod subproblem;
mod vectors;
mod violation_cache;

pub use clarabel_sqp::ClarabelSqp;
pub use clarabel_sqp_settings::ClarabelSqpSettings;
pub use curvature_model::{CurvatureChoice, CurvatureSettings, CurvatureSource};
pub use line_search::LineSearchSettings;
pub use multiplier_estimate::{MultiplierEstimate, Multipliers, DEFAULT_ACTIVITY_TOLERANCE};
pub use pg_sqp::PgSqp;
pub use pg_sqp_settings::PgSqpSettings;
pub use qp::ocp::{
    OcpQp, OcpQpDimensions, OcpQpIpm, OcpQpIpmSettings, OcpQpReport, OcpQpResiduals, OcpQpSolution,
    OcpQpStage, OcpQpStatus,
};
pub use qp_form::QpForm;
pub use real_time_iteration::{FeedbackPath, RealTimeIteration};
pub use riccati::Riccati;
pub use solver_kind::{AnySolver, SolverKind, UnknownSolverError};
pub use sqp::{MultipleShootingSqp, OcpSqpReport};
