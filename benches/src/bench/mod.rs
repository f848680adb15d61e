//! Benchmarks of the PPFC's OCP solves on states recorded along the closed-loop experiment.
//!
//! - [`StateRecording`]: the closed loop of a scenario run with PG-SQP, one [`OcpSnapshot`]
//!   (q₀, q̇₀, u₀, k₀, warm start, solution) per control cycle;
//! - [`HorizonCase`]: a recording's OCP on selected states, with the controller's warm starts;
//! - [`solve_states`]: every state solved through Algorithm 2 ([`mpc_core::ModeLoop`]) by a
//!   [`BenchSolver`] on [`GradientKind::Analytic`] or [`GradientKind::FiniteDifference`]
//!   gradients, each solve timed;
//! - [`run_bench`]: the whole run [`BenchOptions`] describes, as a [`BenchReport`] (a table and
//!   JSON), with each configuration's [`mean_cost_gaps`] to the best cost found per state;
//! - with the `panoc` feature (off by default): `PanocSolver`, OpEn's PANOC as a peer solver.
//!
//! Nothing here asserts anything about times: the numbers are reported, not judged.
//!
//! # Example
//! ```no_run
//! use mpc_benches::bench::{run_bench, BenchOptions, BenchSolver, GradientKind};
//!
//! let options = BenchOptions {
//!     horizons: vec![8],
//!     solvers: vec![BenchSolver::PgSqp],
//!     gradients: vec![GradientKind::Analytic],
//!     states: 10,
//!     ..BenchOptions::default()
//! };
//! let report = run_bench(&options, &mut |line| eprintln!("{line}"))?;
//! println!("{report}");
//! # Ok::<(), mpc_benches::bench::BenchError>(())
//! ```

mod case;
mod cost_gap;
mod error;
mod gradient;
mod machine;
mod measure;
mod options;
#[cfg(feature = "panoc")]
mod panoc;
#[cfg(feature = "panoc")]
mod panoc_settings;
mod recording;
mod report;
mod run;
mod snapshot;
mod solver_choice;
mod statistics;
mod table;

pub use case::HorizonCase;
pub use cost_gap::mean_cost_gaps;
pub use error::BenchError;
pub use gradient::GradientKind;
pub use machine::machine_description;
pub use measure::{solve_states, SolveOutcome};
pub use options::BenchOptions;
#[cfg(feature = "panoc")]
pub use panoc::PanocSolver;
#[cfg(feature = "panoc")]
pub use panoc_settings::PanocSettings;
pub use recording::StateRecording;
pub use report::{BenchRecord, BenchReport};
pub use run::run_bench;
pub use snapshot::OcpSnapshot;
pub use solver_choice::{BenchSolver, BenchSolverInstance};
pub use statistics::TimeSummary;
