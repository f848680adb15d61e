"""Type stubs of the native module (PyO3). Arrays are numpy float64; SI units, base frame."""

from collections.abc import Callable, Sequence
from os import PathLike
from typing import Any

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Vector = npt.NDArray[np.float64]

class Problem:
    """A nonlinear program (at most 5000 variables) min f(x) s.t. lower ≤ x ≤ upper, linear_lower ≤ A x ≤ linear_upper,
    constraints_lower ≤ g(x) ≤ constraints_upper, every function a Python callable of x (a
    read-only 1-D array; with `modes`, also the frozen modes as a tuple of ints).

    `gradient(x)` returns ∇f (n floats); `constraints_jacobian(x)` the (rows, n) matrix ∂g/∂x;
    `residuals(x)` / `residuals_jacobian(x)` Gauss-Newton residuals r with cost ½‖r‖² +
    `cost_offset`; `terms` named cost terms `(name, x → (value, gradient))` summing to f, checked
    one by one by `check_derivatives`; `modes(x)` the discrete modes x implies (Algorithm 2).
    """

    def __init__(
        self,
        dimension: int,
        cost: Callable[..., float],
        gradient: Callable[..., ArrayLike],
        *,
        lower: ArrayLike | None = None,
        upper: ArrayLike | None = None,
        linear_matrix: ArrayLike | None = None,
        linear_lower: ArrayLike | None = None,
        linear_upper: ArrayLike | None = None,
        constraints: Callable[..., ArrayLike] | None = None,
        constraints_jacobian: Callable[..., ArrayLike] | None = None,
        constraints_lower: ArrayLike | None = None,
        constraints_upper: ArrayLike | None = None,
        constraint_names: Sequence[str] | None = None,
        residuals: Callable[..., ArrayLike] | None = None,
        residuals_jacobian: Callable[..., ArrayLike] | None = None,
        residual_count: int | None = None,
        cost_offset: float = 0.0,
        terms: Sequence[tuple[str, Callable[..., tuple[float, ArrayLike]]]] | None = None,
        modes: Callable[[Vector], Sequence[int]] | None = None,
        initial_modes: Sequence[int] | None = None,
    ) -> None: ...
    @property
    def dimension(self) -> int:
        """Number of variables n."""
    @property
    def constraint_count(self) -> int:
        """Number of nonlinear rows."""
    @property
    def mode_count(self) -> int:
        """Number of discrete modes (0 without)."""

class Multipliers:
    """Multipliers in the convention ∇f = Σ yᵢ ∇cᵢ (yᵢ > 0 at a lower side, < 0 at an upper)."""

    bounds: Vector
    linear: Vector
    nonlinear: Vector
    kkt_residual: float

class SolveResult:
    """The report of one solve. `status`: converged, stalled, iteration limit, time limit,
    infeasible start, locally infeasible, numerical failure, or callback failed (see `error`)."""

    status: str
    converged: bool
    solver: str
    x: Vector
    cost: float
    optimality: float
    max_violation: float
    worst_constraint: str | None
    iterations: int
    cost_evaluations: int
    gradient_evaluations: int
    solve_time: float
    """Wall time (s), Python callbacks included."""
    outer_iterations: int
    modes: list[int] | None
    multipliers: Multipliers | None
    callback_calls: int
    error: str | None
    exception: BaseException | None

def solve(
    problem: Problem,
    x0: ArrayLike,
    solver: str = "pg-sqp",
    *,
    tolerance: float | None = None,
    constraint_tolerance: float | None = None,
    max_iterations: int | None = None,
    time_limit: float | None = None,
    max_outer_iterations: int = 10,
) -> SolveResult:
    """Solves `problem` from `x0` with the solver named `solver` (pg-sqp, clarabel-sqp, rti);
    a problem with modes through the mode loop (Algorithm 2). `time_limit` in s."""

class DerivativeCheck:
    """The derivative checks at one point; `str()` is the checkers' report."""

    passed: bool
    gradient: dict[str, Any]
    """passed, cost, failures, failing_components, max_relative_error, worst (index, analytic,
    numeric, error, tolerance, ratio), terms (per named term), term_sum."""
    constraints: dict[str, Any] | None
    """passed, row_count, failures, failing_entries [(row, column)], worst (row, column, …),
    worst_row_name, inconsistent_value."""
    gauss_newton: dict[str, Any] | None
    """passed, residual_count, gradient_passed, jacobian_failures, jacobian_worst."""
    error: str | None
    text: str

def check_derivatives(
    problem: Problem,
    x: ArrayLike,
    *,
    method: str = "central",
    step: float | None = None,
    relative_tolerance: float = 1e-6,
    absolute_tolerance: float = 1e-6,
) -> DerivativeCheck:
    """Checks the gradient (total and per term), the nonlinear rows' Jacobian and the
    Gauss-Newton residuals at `x` against finite differences (`central` or `richardson`)."""

class OcpResult:
    """The result of an OCP solve: `inputs` (N, nu), `states` (N + 1, nx) and the report."""

    status: str
    converged: bool
    inputs: npt.NDArray[np.float64]
    states: npt.NDArray[np.float64]
    cost: float
    optimality: float
    max_violation: float
    iterations: int
    solve_time: float
    callback_calls: int
    error: str | None
    exception: BaseException | None

class Ocp:
    """min Σ ½‖r_k(x_k, u_k)‖² + ½‖r_N(x_N)‖² s.t. x_{k+1} = f_k(x_k, u_k), input, state and
    path bounds. Stage callables take (k, x, u), terminal ones (x); Jacobian callables return
    (∂/∂x, ∂/∂u) (the terminal one ∂/∂x); left out, they are central differences."""

    def __init__(
        self,
        horizon: int,
        state_dimension: int,
        input_dimension: int,
        dynamics: Callable[[int, Vector, Vector], ArrayLike],
        stage_residuals: Callable[[int, Vector, Vector], ArrayLike],
        stage_residual_count: int,
        *,
        dynamics_jacobians: Callable[[int, Vector, Vector], tuple[ArrayLike, ArrayLike]] | None = None,
        stage_residuals_jacobians: Callable[[int, Vector, Vector], tuple[ArrayLike, ArrayLike]] | None = None,
        terminal_residuals: Callable[[Vector], ArrayLike] | None = None,
        terminal_residual_count: int = 0,
        terminal_residuals_jacobian: Callable[[Vector], ArrayLike] | None = None,
        path_constraints: Callable[[int, Vector, Vector], ArrayLike] | None = None,
        path_constraint_count: int = 0,
        path_constraints_jacobians: Callable[[int, Vector, Vector], tuple[ArrayLike, ArrayLike]] | None = None,
        path_lower: ArrayLike | None = None,
        path_upper: ArrayLike | None = None,
        input_lower: ArrayLike | None = None,
        input_upper: ArrayLike | None = None,
        state_lower: ArrayLike | None = None,
        state_upper: ArrayLike | None = None,
    ) -> None: ...
    def solve(
        self,
        x0: ArrayLike,
        inputs: ArrayLike | None = None,
        solver: str = "pg-sqp",
        *,
        tolerance: float | None = None,
        constraint_tolerance: float | None = None,
        max_iterations: int | None = None,
        time_limit: float | None = None,
    ) -> OcpResult:
        """Solves from the measured state x0, warm-started from `inputs` (N, nu)."""
    @property
    def dimensions(self) -> tuple[int, int, int]:
        """(horizon, state dimension, input dimension)."""

class Scenario:
    """Every parameter of the simulated experiment (the sections of `ppfc simulate
    --print-config`), SI units; bad values raise ConfigError naming the section and key."""

    def __init__(self) -> None:
        """The default scenario."""
    @staticmethod
    def from_toml(path: str | PathLike[str]) -> Scenario: ...
    @staticmethod
    def from_toml_string(text: str) -> Scenario: ...
    @staticmethod
    def from_dict(values: dict[str, Any]) -> Scenario:
        """Sections merged onto the default scenario."""
    def updated(self, values: dict[str, Any]) -> Scenario:
        """A copy with the sections and keys of `values` replaced (`None`: back to the default)."""
    def to_dict(self) -> dict[str, Any]: ...
    def to_toml(self) -> str: ...
    @property
    def max_cycles(self) -> int: ...

class Experiment:
    """A finished run of the simulated experiment."""

    @property
    def summary(self) -> dict[str, Any]:
        """Table II-style results as summary.json holds them (mm, degrees, µs)."""
    @property
    def log(self) -> dict[str, npt.NDArray[Any]]:
        """Per-cycle arrays: time, tool_position, tool_axis, true_position, layer heights,
        penetration, lateral_distance, tracked_segment, arc_length, solve/preparation/cycle
        times (µs), iterations, flags, joint_positions and joint_commands (n, dof)."""
    @property
    def figures(self) -> dict[str, npt.NDArray[np.float64]]:
        """position_error (m), angle_error (rad), desired_normal (n, 3), registered_path,
        path_points and path_normals (k, 3): the series of Fig. 6 and 7."""
    @property
    def table_one(self) -> str: ...
    @property
    def table_two(self) -> str: ...
    @property
    def events_csv(self) -> str: ...
    @property
    def wall_time(self) -> float: ...
    def write(self, out: str | PathLike[str]) -> None:
        """Writes summary.json, log.csv, events.csv, config.toml, path.csv and the SVG plots."""

def run_experiment(scenario: Scenario, progress: Callable[[float], object] | None = None) -> Experiment:
    """Runs the experiment; Ctrl-C, or an exception of `progress`, ends it within 0.5 % of the
    path and is raised."""

class Robot:
    """A serial robot with its print head (tool axis n = the tool frame's z axis)."""

    @staticmethod
    def panda(tool_length: float = 0.1) -> Robot: ...
    @staticmethod
    def from_urdf(
        path: str | PathLike[str],
        base_link: str | None = None,
        tip_link: str | None = None,
        tool_length: float = 0.1,
        default_acceleration_max: float | None = None,
        default_jerk_max: float | None = None,
    ) -> Robot: ...
    @property
    def dof(self) -> int: ...
    @property
    def base_link(self) -> str: ...
    @property
    def tip_link(self) -> str: ...
    @property
    def limits(self) -> dict[str, Vector]:
        """position_min, position_max (rad), velocity_max (rad/s), acceleration_max (rad/s²),
        jerk_max (rad/s³)."""
    def forward_kinematics(self, q: ArrayLike) -> tuple[Vector, Vector]:
        """(nozzle position (m), tool axis n) at joint positions q (rad)."""
    def place_tool(self, position: Sequence[float], normal: Sequence[float]) -> Vector:
        """Joint positions putting the nozzle at `position` with the tool axis along `normal`."""

class Path:
    """A desired path: points (m) and surface normals, (n, 3) each, base frame."""

    def __init__(self, points: ArrayLike, normals: ArrayLike) -> None: ...
    @staticmethod
    def from_csv(path: str | PathLike[str]) -> Path: ...
    @property
    def points(self) -> npt.NDArray[np.float64]: ...
    @property
    def normals(self) -> npt.NDArray[np.float64]: ...
    @property
    def length(self) -> float: ...
    @property
    def segment_count(self) -> int: ...
    def to_csv(self) -> str: ...

class StepResult:
    """What one control cycle did; `command` is the joint velocity to send (rad/s)."""

    command: Vector
    status: str | None
    iterations: int
    outer_iterations: int
    solve_time: float
    fallback: bool
    tracked_segment: int
    abscissa: float
    lateral_distance: float
    completed: bool
    normal_speed: float
    limited: bool
    implausible: str | None
    feedback: str
    """accepted, rejected, reacquired or missing (what the reading gate did)."""

class Controller:
    """The PPFC of Fig. 4 around any solver; call `step(q, feedback)` once per `dt`. It may be
    built on one thread and stepped on another, one call at a time."""

    def __init__(
        self,
        robot: Robot,
        path: Path,
        scenario: Scenario | dict[str, Any] | None = None,
        *,
        solver: str | None = None,
        external: Callable[[float | None, float], float] | None = None,
    ) -> None: ...
    @staticmethod
    def from_scenario(
        scenario: Scenario | dict[str, Any] | None = None,
    ) -> tuple[Controller, Robot, Path, Vector]:
        """(controller, robot, path, q_start) of the simulated experiment."""
    def step(self, q: ArrayLike, feedback: float | None = None) -> StepResult: ...
    def brake(self, q: ArrayLike) -> Vector: ...
    def prepare_next(self) -> float | None: ...
    @property
    def command(self) -> Vector: ...
    @property
    def solution(self) -> Vector: ...
    @property
    def dt(self) -> float: ...
    @property
    def dof(self) -> int: ...
    @property
    def last_step_time(self) -> float:
        """Wall time (s) of the Rust step inside the last `step` call."""
    @property
    def at_rest(self) -> bool: ...

def bench(
    horizons: Sequence[int] = ...,
    solvers: Sequence[str] | None = None,
    gradients: Sequence[str] | None = None,
    states: int = 50,
    *,
    cycles: int | None = None,
    seed: int | None = None,
    config: str | PathLike[str] | None = None,
    time_limit_ms: float = 1000.0,
    progress: Callable[[str], object] | None = None,
) -> dict[str, Any]:
    """Runs `ppfc bench` and returns its JSON report: machine, eval_time_us, records."""
