//! Cross-crate test suites of the framework.

pub mod corridor;
pub mod gradient_suite;
pub mod ppfc_cases;
pub mod ppfc_gradient_case;

/// The Hock–Schittkowski problems and the chained Rosenbrock function live in
/// `mpc-test-problems` (their one home); re-exported here for the integration tests and the book.
pub use mpc_test_problems::{hock_schittkowski, rosenbrock};

/// The book (`book/src/`): every Rust block of its chapters runs as a doctest of this crate.
#[cfg(doctest)]
mod book {
    #[doc = include_str!("../../book/src/mpc-in-100-lines.md")]
    pub struct MpcIn100Lines;

    #[doc = include_str!("../../book/src/define-a-problem.md")]
    pub struct DefineAProblem;

    #[doc = include_str!("../../book/src/check-gradients.md")]
    pub struct CheckGradients;

    #[doc = include_str!("../../book/src/swap-solvers.md")]
    pub struct SwapSolvers;

    #[doc = include_str!("../../book/src/ppfc-equations.md")]
    pub struct PpfcEquations;

    #[doc = include_str!("../../book/src/reproducing.md")]
    pub struct Reproducing;

    #[doc = include_str!("../../book/src/your-robot.md")]
    pub struct YourRobot;

    #[doc = include_str!("../../book/src/architecture.md")]
    pub struct Architecture;
}
