//! # ppfc_rs._native
//!
//! The Python extension module of ppfc-rs (PyO3; built by maturin from `python/pyproject.toml`,
//! imported as `ppfc_rs`): the simulated experiment and the Fig. 4 controller of the decoupled
//! PPFC, any nonlinear program or stage-wise OCP defined by Python callables, every solver by
//! name, the derivative checkers and the bench. Arrays are numpy float64; units SI, base frame.

mod bench;
mod callback;
mod callback_problem;
mod check;
mod controller;
mod errors;
mod experiment;
mod limits;
mod ocp;
mod reentry;
mod scenario;
mod solve;

use pyo3::prelude::*;

/// The native module: classes and functions re-exported by the `ppfc_rs` package.
#[pymodule]
fn _native(module: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(module.py())?;
    module.add_class::<callback_problem::PyProblem>()?;
    module.add_class::<solve::SolveResult>()?;
    module.add_class::<solve::PyMultipliers>()?;
    module.add_class::<check::DerivativeCheck>()?;
    module.add_class::<scenario::PyScenario>()?;
    module.add_class::<experiment::Experiment>()?;
    module.add_class::<controller::PyRobot>()?;
    module.add_class::<controller::PyPath>()?;
    module.add_class::<controller::PyController>()?;
    module.add_class::<controller::StepResult>()?;
    module.add_function(wrap_pyfunction!(experiment::run_experiment, module)?)?;
    module.add_class::<ocp::PyOcp>()?;
    module.add_class::<ocp::OcpResult>()?;
    module.add_function(wrap_pyfunction!(solve::solve, module)?)?;
    module.add_function(wrap_pyfunction!(bench::bench, module)?)?;
    module.add_function(wrap_pyfunction!(check::check_derivatives, module)?)?;
    Ok(())
}
