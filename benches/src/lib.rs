//! # mpc-benches
//!
//! Criterion benchmarks of the PPFC's OCP (`cargo bench -p mpc-benches`): cost, cost + gradient
//! (analytic and finite-difference) and one full OCP solve (Algorithm 2 included) per solver,
//! horizon and gradient, on states recorded along the closed loop of the default scenario
//! ([`ppfc::bench::StateRecording`]). This crate holds the fixture the benchmarks share,
//! [`Fixture`]; the `bench` command of `ppfc` ([`ppfc::bench::run_bench`]) measures the same
//! solves with percentiles, iterations and cost gaps.

mod fixture;

pub use fixture::{Fixture, HorizonStates};
