//! # mpc-solvers
//!
//! Interchangeable solvers for [`mpc_core::Problem`]s.

// --- finite differences and gradient checking (owned by the finite-difference work) ---

// --- SQP solvers and run-time selection (owned by the SQP work) ---
