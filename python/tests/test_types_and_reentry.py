"""Issue #30 item 12: strings, booleans and objects where numbers are expected are a TypeError
naming the argument or callback, never converted; a callback that solves its own problem again
is refused instead of recursing without end."""

import numpy as np
import pytest

import ppfc_rs


def quadratic(gradient):
    return ppfc_rs.Problem(2, lambda x: float(x @ x), gradient)


@pytest.mark.parametrize("returned", [["1", "2"], [True, False], [1.0, None]])
@pytest.mark.parametrize("solver", ppfc_rs.SOLVERS)
def test_a_gradient_of_strings_or_booleans_fails_with_a_type_error_naming_it(returned, solver):
    result = ppfc_rs.solve(quadratic(lambda x: returned), [1.0, 2.0], solver)
    assert result.status == "callback failed"
    assert "gradient" in result.error and "not numbers" in result.error
    assert isinstance(result.exception, TypeError)
    assert isinstance(result.exception, ppfc_rs.InvalidType)
    assert "gradient" in str(result.exception)


@pytest.mark.parametrize("x0", [["1", "2"], [True, False], np.array(["1.0", "2.0"])])
def test_arguments_of_strings_or_booleans_raise_a_type_error_naming_them(x0):
    with pytest.raises(TypeError, match="x0: not a 1-D float array"):
        ppfc_rs.solve(quadratic(lambda x: 2 * x), x0)
    with pytest.raises(ppfc_rs.InvalidType, match="lower"):
        ppfc_rs.Problem(2, lambda x: float(x @ x), lambda x: 2 * x, lower=x0)
    # Integers are numbers: converted.
    assert ppfc_rs.solve(quadratic(lambda x: 2 * x), [1, 2]).converged


def test_a_controller_step_of_strings_raises_a_type_error_naming_q():
    controller, _robot, _path, q = ppfc_rs.Controller.from_scenario()
    with pytest.raises(TypeError, match="q: not a 1-D float array"):
        controller.step(list(map(str, q)), 0.8e-3)
    with pytest.raises(ppfc_rs.InvalidType, match="q"):
        controller.step([bool(v) for v in q], 0.8e-3)
    assert np.all(np.isfinite(controller.step(q, 0.8e-3).command))


def test_a_callback_that_solves_its_own_problem_is_refused():
    # It never returned: each level's RecursionError became `callback failed` and the outer
    # levels went on (3.4 M callback calls in 40 s).
    calls = []
    holder = {}

    def cost(x):
        calls.append(1)
        ppfc_rs.solve(holder["problem"], x)
        return float(x @ x)

    holder["problem"] = ppfc_rs.Problem(2, cost, lambda x: 2 * x)
    result = ppfc_rs.solve(holder["problem"], [1.0, 2.0])
    assert result.status == "callback failed"
    assert "already being solved" in result.error
    assert isinstance(result.exception, ppfc_rs.InvalidInput)
    assert len(calls) == 1
    # The problem is usable again afterwards, and a nested solve of another problem works.
    inner = quadratic(lambda x: 2 * x)
    nested = ppfc_rs.Problem(
        2, lambda x: float(x @ x) + ppfc_rs.solve(inner, x).cost, lambda x: 2 * x
    )
    assert ppfc_rs.solve(nested, [1.0, 2.0]).status != "callback failed"
    holder["problem"] = ppfc_rs.Problem(2, lambda x: float(x @ x), lambda x: 2 * x)
    assert ppfc_rs.solve(holder["problem"], [1.0, 2.0]).converged


def test_an_ocp_whose_callback_solves_it_again_is_refused():
    holder = {}

    def dynamics(k, x, u):
        holder["ocp"].solve([0.0, 0.0])
        return x + 0.1 * np.array([x[1], u[0]])

    holder["ocp"] = ppfc_rs.Ocp(3, 2, 1, dynamics, lambda k, x, u: np.concatenate([x, u]), 3)
    result = holder["ocp"].solve([1.0, 0.0])
    assert result.status == "callback failed"
    assert "already being solved" in result.error
