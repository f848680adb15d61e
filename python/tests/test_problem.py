"""Python-defined problems solved by the framework's solvers, and their failure modes."""

import math

import numpy as np
import pytest

import hock_schittkowski as hs
import ppfc_rs

CONVERGING = ["pg-sqp", "clarabel-sqp"]


@pytest.mark.parametrize("solver", CONVERGING)
def test_hs071_is_solved_to_1e_6_by_both_solvers(solver):
    result = ppfc_rs.solve(hs.hs071(), hs.HS071_START, solver)
    assert result.status == "converged" and result.converged
    assert result.solver == solver
    np.testing.assert_allclose(result.x, hs.HS071_SOLUTION, atol=1e-6)
    assert abs(result.cost - hs.HS071_COST) < 1e-6
    assert result.max_violation < 1e-6
    # At the solution the product row is active at its lower side (y > 0) and the equality
    # holds: ∇f = Σ yᵢ ∇gᵢ + bound multipliers.
    y = result.multipliers.nonlinear
    assert y[0] > 0
    gradient = hs.hs071_gradient(result.x)
    stationarity = gradient - hs.hs071_jacobian(result.x).T @ y - result.multipliers.bounds
    assert np.max(np.abs(stationarity)) < 1e-6
    assert result.iterations > 0 and result.callback_calls > 0
    assert result.solve_time > 0 and result.error is None and result.exception is None


@pytest.mark.parametrize("solver", CONVERGING)
def test_hs035_with_a_linear_row_is_solved_by_both_solvers(solver):
    result = ppfc_rs.solve(hs.hs035(), [0.5, 0.5, 0.5], solver)
    assert result.converged, result
    np.testing.assert_allclose(result.x, hs.HS035_SOLUTION, atol=1e-6)
    assert abs(result.cost - hs.HS035_COST) < 1e-6
    # x1 + x2 + 2x3 ≤ 3 is active at its upper side: a negative multiplier.
    assert result.multipliers.linear[0] < 0


def test_gauss_newton_residuals_are_used_and_give_the_optimum():
    # Rosenbrock as ½‖r‖², r = (10 (x2 − x1²), 1 − x1).
    def residuals(x):
        return np.array([10 * (x[1] - x[0] ** 2), 1 - x[0]])

    def jacobian(x):
        return np.array([[-20 * x[0], 10.0], [-1.0, 0.0]])

    def cost(x):
        return 0.5 * float(residuals(x) @ residuals(x))

    def gradient(x):
        return jacobian(x).T @ residuals(x)

    problem = ppfc_rs.Problem(
        2,
        cost,
        gradient,
        residuals=residuals,
        residuals_jacobian=jacobian,
        residual_count=2,
    )
    for solver in CONVERGING:
        result = ppfc_rs.solve(problem, [-1.2, 1.0], solver)
        assert result.converged, result
        np.testing.assert_allclose(result.x, [1.0, 1.0], atol=1e-6)


def test_discrete_modes_are_driven_by_algorithm_2():
    # f(x) = (x − t_k)² with frozen mode k; the mode x implies is ⌊x⌋ clamped to 0..2.
    targets = [1.5, 2.5, 2.7]

    def cost(x, modes):
        return (x[0] - targets[modes[0]]) ** 2

    def gradient(x, modes):
        return [2 * (x[0] - targets[modes[0]])]

    def modes(x):
        return [int(min(max(math.floor(x[0]), 0), 2))]

    problem = ppfc_rs.Problem(1, cost, gradient, modes=modes, initial_modes=[0])
    assert problem.mode_count == 1
    result = ppfc_rs.solve(problem, [0.5], "pg-sqp")
    assert result.converged
    assert result.modes == [2]
    assert result.outer_iterations == 3
    assert abs(result.x[0] - 2.7) < 1e-9


def quadratic(cost=None, gradient=None):
    return ppfc_rs.Problem(
        2,
        cost or (lambda x: float(x @ x)),
        gradient or (lambda x: 2 * x),
    )


@pytest.mark.parametrize("solver", ppfc_rs.SOLVERS)
def test_a_callback_that_raises_ends_the_solve_with_a_clear_status(solver):
    def gradient(x):
        raise RuntimeError("sensor model diverged")

    result = ppfc_rs.solve(quadratic(gradient=gradient), [1.0, 2.0], solver)
    assert result.status == "callback failed"
    assert not result.converged
    assert "gradient" in result.error and "sensor model diverged" in result.error
    assert isinstance(result.exception, RuntimeError)
    assert result.multipliers is None


@pytest.mark.parametrize("solver", ppfc_rs.SOLVERS)
def test_a_callback_that_returns_nan_ends_the_solve_with_a_clear_status(solver):
    calls = []

    def cost(x):
        calls.append(1)
        return float("nan") if len(calls) > 1 else float(x @ x)

    result = ppfc_rs.solve(quadratic(cost=cost), [1.0, 2.0], solver)
    assert result.status == "callback failed"
    assert "cost" in result.error and "non-finite" in result.error
    assert result.exception is None


def test_a_gradient_of_the_wrong_length_is_named():
    result = ppfc_rs.solve(quadratic(gradient=lambda x: [1.0, 2.0, 3.0]), [1.0, 2.0])
    assert result.status == "callback failed"
    assert "returned 3 entries, expected 2" in result.error


def test_a_non_finite_constraint_entry_is_named_with_its_index():
    problem = ppfc_rs.Problem(
        2,
        lambda x: float(x @ x),
        lambda x: 2 * x,
        constraints=lambda x: [x[0], float("inf")],
        constraints_jacobian=lambda x: np.eye(2),
        constraints_lower=[-1.0, -1.0],
    )
    result = ppfc_rs.solve(problem, [1.0, 2.0], "clarabel-sqp")
    assert result.status == "callback failed"
    assert "constraints" in result.error and "index 1" in result.error


def test_bad_arguments_raise_value_errors_naming_them():
    with pytest.raises(ppfc_rs.InvalidInput, match="unknown solver `ipopt`"):
        ppfc_rs.solve(quadratic(), [1.0, 2.0], "ipopt")
    with pytest.raises(ValueError, match="warm start"):
        ppfc_rs.solve(quadratic(), [1.0, 2.0, 3.0])
    with pytest.raises(ppfc_rs.InvalidInput, match="non-finite|NaN|finite"):
        ppfc_rs.solve(quadratic(), [float("nan"), 2.0])
    with pytest.raises(ppfc_rs.InvalidInput, match="lower: has 3 entries, expected 2"):
        ppfc_rs.Problem(2, lambda x: 0.0, lambda x: x, lower=[0, 0, 0])
    with pytest.raises(ppfc_rs.InvalidInput, match="empty|lower"):
        ppfc_rs.Problem(2, lambda x: 0.0, lambda x: x, lower=[1, 1], upper=[0, 0])
    with pytest.raises(ppfc_rs.InvalidInput, match="cost: is not callable"):
        ppfc_rs.Problem(2, 3.0, lambda x: x)
    with pytest.raises(ppfc_rs.ConfigError, match="tolerance"):
        ppfc_rs.solve(quadratic(), [1.0, 2.0], tolerance=-1.0)
    assert issubclass(ppfc_rs.ConfigError, ppfc_rs.Error)


def test_an_interrupt_in_a_callback_is_raised_again():
    def interrupted(x):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ppfc_rs.solve(quadratic(gradient=interrupted), [1.0, 2.0])


def test_absurd_sizes_raise_instead_of_allocating():
    with pytest.raises(ppfc_rs.InvalidInput, match="1 to 5000"):
        ppfc_rs.Problem(10**12, lambda x: 0.0, lambda x: x)
    with pytest.raises(ppfc_rs.InvalidInput, match="residual_count"):
        ppfc_rs.Problem(
            2, lambda x: 0.0, lambda x: x, residuals=lambda x: x,
            residuals_jacobian=lambda x: x, residual_count=10**12,
        )
    with pytest.raises(ppfc_rs.InvalidInput, match="horizon × input_dimension"):
        ppfc_rs.Ocp(10**9, 2, 1, lambda k, x, u: x, lambda k, x, u: x, 2)
