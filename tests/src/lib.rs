//! Cross-crate test suites of the framework.

pub mod gradient_suite;
pub mod hock_schittkowski;
pub mod ppfc_cases;
pub mod ppfc_gradient_case;
pub mod rosenbrock;
