//! Cross-crate test suites of the framework.

pub mod gradient_suite;
pub mod hock_schittkowski;
pub mod rosenbrock;
