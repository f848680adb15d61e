from collections.abc import Callable
from os import PathLike
from typing import Any

from ._native import (
    Controller as Controller,
    DerivativeCheck as DerivativeCheck,
    Experiment as Experiment,
    Multipliers as Multipliers,
    Ocp as Ocp,
    OcpResult as OcpResult,
    Path as Path,
    Problem as Problem,
    Robot as Robot,
    Scenario as Scenario,
    SolveResult as SolveResult,
    StepResult as StepResult,
    bench as bench,
    check_derivatives as check_derivatives,
    solve as solve,
)
from .errors import (
    ConfigError as ConfigError,
    Error as Error,
    ExperimentError as ExperimentError,
    InvalidInput as InvalidInput,
    InvalidType as InvalidType,
    PathError as PathError,
    RobotError as RobotError,
)
from .progress import ProgressBar as ProgressBar

SOLVERS: tuple[str, ...]

def run_experiment(
    scenario: Scenario | dict[str, Any] | str | PathLike[str] | None = None,
    progress: bool | Callable[[float], object] = True,
) -> Experiment:
    """Runs the simulated experiment of Section V (progress bar on stderr by default)."""
