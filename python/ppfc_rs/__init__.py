"""ppfc_rs — nonlinear MPC in Rust, driven from Python.

The decoupled predictive path following controller (PPFC) of Santos, Cuau, Poignet and Zemiti
(its simulated Section V experiment and its Fig. 4 controller), any nonlinear program or
stage-wise optimal control problem defined by Python callables, solved by any of the framework's
solvers by name, the derivative checkers and the bench. Arrays are numpy float64; units are SI,
positions and normals in the robot's base frame.
"""

import os

from .errors import (
    ConfigError,
    Error,
    ExperimentError,
    InvalidInput,
    InvalidType,
    PathError,
    RobotError,
)
from ._native import (
    Controller,
    DerivativeCheck,
    Experiment,
    Multipliers,
    Ocp,
    OcpResult,
    Path,
    Problem,
    Robot,
    Scenario,
    SolveResult,
    StepResult,
    bench,
    check_derivatives,
    solve,
)
from ._native import run_experiment as _run_experiment
from .progress import ProgressBar

SOLVERS = ("pg-sqp", "clarabel-sqp", "rti")
"""The solvers `solve`, `Ocp.solve` and the controller take by name."""


def run_experiment(scenario=None, progress=True):
    """Runs the simulated experiment of Section V and returns the finished `Experiment`.

    `scenario` is a `Scenario`, a dict of sections (merged onto the default), a path to a TOML
    file, or `None` for the default. `progress` is `True` (a progress bar on stderr), `False`,
    or a callable receiving the fraction of the path printed. Ctrl-C stops the run within 0.5 %
    of the path (`KeyboardInterrupt`), as does an exception raised by `progress`.
    """
    if scenario is None:
        scenario = Scenario()
    elif isinstance(scenario, dict):
        scenario = Scenario.from_dict(scenario)
    elif isinstance(scenario, (str, os.PathLike)):
        scenario = Scenario.from_toml(scenario)
    elif not isinstance(scenario, Scenario):
        raise InvalidInput(
            f"scenario: give a Scenario, a dict of sections, a TOML file's path or None, "
            f"not {type(scenario).__name__}"
        )
    if progress is True:
        with ProgressBar("printing") as bar:
            return _run_experiment(scenario, bar.update)
    return _run_experiment(scenario, progress or None)


__all__ = [
    "SOLVERS",
    "ConfigError",
    "Controller",
    "DerivativeCheck",
    "Error",
    "Experiment",
    "ExperimentError",
    "InvalidInput",
    "Multipliers",
    "Ocp",
    "OcpResult",
    "Path",
    "PathError",
    "Problem",
    "ProgressBar",
    "Robot",
    "RobotError",
    "Scenario",
    "SolveResult",
    "StepResult",
    "bench",
    "check_derivatives",
    "run_experiment",
    "solve",
]
