//! # mpc-benches
//!
//! The benchmark harness of the PPFC's OCP and its criterion benches.
//!
//! - [`bench`](mod@bench): what `ppfc bench` runs — every solver (with the `panoc` feature, OpEn's PANOC as
//!   a peer) at each horizon on analytic and finite-difference gradients, on states recorded
//!   along the closed loop of a scenario, with percentiles, iterations, cost gaps and JSON;
//! - [`Fixture`]: the recorded states the criterion benches share (`cargo bench -p
//!   mpc-benches`: cost, cost + gradient and one full OCP solve, Algorithm 2 included, per
//!   solver, horizon and gradient; and the OCP layer's examples).

pub mod bench;
mod fixture;

pub use fixture::{Fixture, HorizonStates};
