"""Found by an outside review of the package: the interpreter never aborts, Ctrl-C stops a run,
threads, and the messages of bad input."""

import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import ppfc_rs
from small_scenario import SMALL


def test_an_error_raised_at_the_recursion_limit_does_not_abort_the_interpreter():
    script = """
import ppfc_rs
def deep(n):
    try:
        return deep(n + 1)
    except RecursionError:
        return ppfc_rs.Problem(0, abs, abs)
try:
    deep(0)
except (ppfc_rs.InvalidInput, RecursionError) as error:
    print("raised", type(error).__name__)
"""
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert "raised" in done.stdout


def test_ctrl_c_stops_a_running_experiment_within_a_fraction_of_it():
    timer = threading.Timer(0.3, signal.raise_signal, (signal.SIGINT,))
    started = time.perf_counter()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        ppfc_rs.run_experiment(None, progress=False)  # the whole default raster: seconds
    assert time.perf_counter() - started < 2.0
    timer.join()


def test_a_raising_progress_callback_ends_the_run_at_once():
    calls = []

    def progress(fraction):
        calls.append(fraction)
        if fraction > 0.1:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough"):
        ppfc_rs.run_experiment(None, progress=progress)
    assert max(calls) < 0.2


def test_check_derivatives_raises_an_interrupt_again():
    def interrupted(x):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ppfc_rs.check_derivatives(ppfc_rs.Problem(2, lambda x: 0.0, interrupted), [1.0, 1.0])


def test_a_controller_built_on_one_thread_steps_on_another():
    controller, _, _, q = ppfc_rs.Controller.from_scenario(SMALL)
    results = []
    worker = threading.Thread(target=lambda: results.append(controller.step(q, 8e-4)))
    worker.start()
    worker.join()
    assert results and np.all(np.isfinite(results[0].command))
    assert np.all(np.isfinite(controller.step(q, 8e-4).command))


def test_scenario_values_are_checked_with_their_key():
    with pytest.raises(ppfc_rs.ConfigError, match=r"\[raster\] arc_width.*NaN"):
        ppfc_rs.Scenario.from_dict({"raster": {"arc_width": float("nan")}})
    with pytest.raises(ppfc_rs.ConfigError, match="arc_width"):
        ppfc_rs.Scenario.from_dict({"raster": {"arc_width": "wide"}})
    with pytest.raises(ppfc_rs.ConfigError, match="raster.arc_width is a object"):
        ppfc_rs.Scenario.from_dict({"raster": {"arc_width": object()}})
    numpy_values = ppfc_rs.Scenario.from_dict(
        {"raster": {"centre": np.zeros(2), "arc_width": np.float64(0.01)}}
    )
    assert numpy_values.to_dict()["raster"]["arc_width"] == 0.01
    default = ppfc_rs.Scenario()
    changed = default.updated({"controller": {"horizon": 4}})
    assert changed.updated({"controller": {"horizon": None}}).to_dict() == default.to_dict()
    # Infinite settings survive the round trip.
    assert ppfc_rs.Scenario.from_dict(default.to_dict()).to_dict() == default.to_dict()


def test_negative_sizes_raise_invalid_input_naming_them():
    with pytest.raises(ppfc_rs.InvalidInput, match="dimension: must be a non-negative integer"):
        ppfc_rs.Problem(-1, lambda x: 0.0, lambda x: x)
    with pytest.raises(ppfc_rs.InvalidInput, match="horizon: must be a non-negative integer"):
        ppfc_rs.Ocp(-1, 2, 1, lambda k, x, u: x, lambda k, x, u: x, 2)
    problem = ppfc_rs.Problem(2, lambda x: float(x @ x), lambda x: 2 * x)
    with pytest.raises(ppfc_rs.InvalidInput, match="max_iterations"):
        ppfc_rs.solve(problem, [1.0, 1.0], max_iterations=-1)
    with pytest.raises(ppfc_rs.ConfigError, match="max_outer_iterations"):
        ppfc_rs.solve(problem, [1.0, 1.0], max_outer_iterations=0)
    with pytest.raises(ppfc_rs.InvalidInput, match="horizons"):
        ppfc_rs.bench([-1])


def test_bad_values_are_refused_where_they_are_given():
    controller, robot, path, q = ppfc_rs.Controller.from_scenario(SMALL)
    with pytest.raises(ppfc_rs.InvalidInput, match="external: is not callable"):
        ppfc_rs.Controller(robot, path, external=3)
    with pytest.raises(ppfc_rs.InvalidInput, match="q: entry 0 is NaN"):
        robot.forward_kinematics(np.full(7, np.nan))
    with pytest.raises(ppfc_rs.InvalidInput, match="normal: is zero"):
        robot.place_tool(path.points[0], [0.0, 0.0, 0.0])
    with pytest.raises(ppfc_rs.RobotError, match=r"\[robot\] tool_length"):
        ppfc_rs.Robot.panda(tool_length=1e300)
    with pytest.raises(ppfc_rs.InvalidInput, match="terminal_residuals_jacobian: given without"):
        ppfc_rs.Ocp(
            2, 1, 1, lambda k, x, u: x, lambda k, x, u: x, 1,
            terminal_residuals_jacobian=lambda x: np.eye(1),
        )
    truthy = ppfc_rs.solve(ppfc_rs.Problem(1, lambda x: True, lambda x: [0.0]), [0.0])
    assert truthy.status == "callback failed" and "bool" in truthy.error


def test_run_experiment_names_a_scenario_of_the_wrong_type():
    with pytest.raises(ppfc_rs.InvalidInput, match="scenario: give a Scenario.*not int"):
        ppfc_rs.run_experiment(3)
