"""The stage-wise OCP layer from Python callables."""

import numpy as np
import pytest

import ppfc_rs

DT = 0.1
A = np.array([[1.0, DT], [0.0, 1.0]])
B = np.array([[0.5 * DT**2], [DT]])


def double_integrator(with_jacobians, horizon=10, **bounds):
    """Drive a unit mass to rest at position 1: r_k = (x_k − (1, 0), 0.1 u_k), r_N = 10 (x_N − (1, 0))."""
    target = np.array([1.0, 0.0])
    jacobians = {}
    if with_jacobians:
        jacobians = dict(
            dynamics_jacobians=lambda k, x, u: (A, B),
            stage_residuals_jacobians=lambda k, x, u: (
                np.vstack([np.eye(2), np.zeros((1, 2))]),
                np.array([[0.0], [0.0], [0.1]]),
            ),
            terminal_residuals_jacobian=lambda x: 10 * np.eye(2),
        )
    return ppfc_rs.Ocp(
        horizon,
        2,
        1,
        lambda k, x, u: A @ x + B @ u,
        lambda k, x, u: np.concatenate([x - target, 0.1 * u]),
        3,
        terminal_residuals=lambda x: 10 * (x - target),
        terminal_residual_count=2,
        **jacobians,
        **bounds,
    )


@pytest.mark.parametrize("solver", ["pg-sqp", "clarabel-sqp"])
def test_given_and_differenced_jacobians_reach_the_same_optimum(solver):
    exact = double_integrator(True).solve([0.0, 0.0], solver=solver)
    differenced = double_integrator(False).solve([0.0, 0.0], solver=solver)
    assert exact.converged and differenced.converged
    np.testing.assert_allclose(exact.inputs, differenced.inputs, atol=1e-5)
    assert exact.inputs.shape == (10, 1) and exact.states.shape == (11, 2)
    # The states are the rollout of the inputs.
    for k in range(10):
        np.testing.assert_allclose(
            exact.states[k + 1], A @ exact.states[k] + B @ exact.inputs[k], atol=1e-12
        )
    assert exact.cost < 0.5 * (10 * 1.0**2 + 100)  # better than standing still


@pytest.mark.parametrize("solver", ["pg-sqp", "clarabel-sqp"])
def test_input_and_state_bounds_hold(solver):
    ocp = double_integrator(
        True, input_lower=[-2.0], input_upper=[2.0], state_lower=[-10.0, -0.5], state_upper=[10.0, 0.5]
    )
    result = ocp.solve([0.0, 0.0], solver=solver)
    assert result.converged, result.status
    assert np.all(np.abs(result.inputs) <= 2.0 + 1e-9)
    assert np.all(np.abs(result.states[1:, 1]) <= 0.5 + 1e-7)
    assert np.max(np.abs(result.states[1:, 1])) > 0.49  # the speed bound is active


def test_a_path_constraint_holds():
    # |u_k| ≤ 1 as a path constraint h_k = u_k instead of a bound.
    ocp = double_integrator(
        True,
        path_constraints=lambda k, x, u: u,
        path_constraints_jacobians=lambda k, x, u: (np.zeros((1, 2)), np.eye(1)),
        path_constraint_count=1,
        path_lower=[-1.0],
        path_upper=[1.0],
    )
    result = ocp.solve([0.0, 0.0], solver="clarabel-sqp")
    assert result.converged, result.status
    assert np.max(np.abs(result.inputs)) <= 1.0 + 1e-7


def test_warm_start_and_errors():
    ocp = double_integrator(True)
    first = ocp.solve([0.0, 0.0])
    again = ocp.solve([0.0, 0.0], first.inputs)
    assert again.iterations <= 1
    with pytest.raises(ppfc_rs.InvalidInput, match="inputs: has shape"):
        ocp.solve([0.0, 0.0], np.zeros((3, 1)))
    with pytest.raises(ppfc_rs.InvalidInput, match="x0: has 3 entries"):
        ocp.solve([0.0, 0.0, 0.0])

    def broken(k, x, u):
        raise ArithmeticError("stage 3 blew up")

    failed = ppfc_rs.Ocp(4, 2, 1, broken, lambda k, x, u: x, 2).solve([0.0, 0.0])
    assert failed.status == "callback failed"
    assert "dynamics" in failed.error and isinstance(failed.exception, ArithmeticError)
