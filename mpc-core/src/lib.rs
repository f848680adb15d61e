//! # mpc-core
//!
//! The vocabulary every crate of the framework speaks, with no robot and no solver algorithm in it:
//!
//! - [`Problem`]: a nonlinear program in µ ∈ Rᵐ with cost and analytic gradient written into
//!   caller-provided buffers, its [`Constraints`] (`lo ≤ µ ≤ hi`, `l ≤ A µ + c ≤ u`), and optional
//!   capabilities: [`GaussNewton`] residuals, a [`Curvature`] matrix, named [`CostTerms`], the
//!   [`StageStructure`] of an optimal control problem for Riccati solvers, and
//!   [`NonlinearConstraints`] `l ≤ g(µ) ≤ u` (with a [`JacobianPattern`] for sparse rows);
//! - [`DiscreteModes`]: integers frozen during a solve and recomputed between solves, driven by
//!   [`ModeLoop`], the paper's Algorithm 2 with a cycle guard;
//! - [`Solver`]: `solve(problem, warm start, settings) → report`, with [`SolveStatus`],
//!   [`SolveReport`] and [`SolverSettings`];
//! - [`CoreError`]: typed set-up errors naming what is wrong;
//! - [`read_bounded_text`]: a user's input file read as text, a regular file only and never
//!   beyond a cap.
//!
//! Units are whatever the problem defines; the robot problems of this workspace use SI units in the
//! robot's base frame.

#![warn(missing_docs)]

mod bounded_file;
mod capabilities;
mod constraint_row;
mod constraints;
mod cycle_report;
mod dense_matrix;
mod error;
mod jacobian_pattern;
mod mode_loop;
mod modes;
mod nonlinear_constraints;
pub mod ocp;
mod problem;
mod receding_horizon;
mod report;
mod settings;
mod shift;
mod soft_row;
mod softened;
mod solver;
mod stage_structure;
mod status;
mod term_selection;

pub use bounded_file::{read_bounded_text, BoundedFileError};
pub use capabilities::{CostTerms, Curvature, CurvatureKind, GaussNewton};
pub use constraint_row::{ConstraintKind, ConstraintRow};
pub use constraints::{interval_violation, Constraints, LinearConstraints};
pub use cycle_report::{CycleReport, RunStatistics};
pub use dense_matrix::DenseMatrix;
pub use error::CoreError;
pub use jacobian_pattern::JacobianPattern;
pub use mode_loop::{ModeLoop, ModeLoopReport, ModeLoopSettings, ModeLoopStop};
pub use modes::DiscreteModes;
pub use nonlinear_constraints::NonlinearConstraints;
pub use problem::Problem;
pub use receding_horizon::RecedingHorizon;
pub use report::SolveReport;
pub use settings::{positive, SolverSettings};
pub use shift::Shift;
pub use soft_row::SoftRow;
pub use softened::{Softened, SoftenedWorkspace};
pub use solver::{check_solve_arguments, Solver};
pub use stage_structure::{StageLayout, StageModel, StageStructure, StateEntry};
pub use status::SolveStatus;
pub use term_selection::TermSelection;
