"""Hock–Schittkowski test problems written with ppfc_rs.Problem (shared by the test modules)."""

import numpy as np

import ppfc_rs

# HS071: min x1 x4 (x1 + x2 + x3) + x3  s.t.  x1 x2 x3 x4 ≥ 25,  Σ xᵢ² = 40,  1 ≤ x ≤ 5.
HS071_SOLUTION = np.array([1.0, 4.74299963, 3.82114998, 1.37940829])
HS071_COST = 17.0140172891


def hs071_cost(x):
    return x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2]


def hs071_gradient(x):
    return np.array(
        [
            x[3] * (2 * x[0] + x[1] + x[2]),
            x[0] * x[3],
            x[0] * x[3] + 1.0,
            x[0] * (x[0] + x[1] + x[2]),
        ]
    )


def hs071_constraints(x):
    return np.array([np.prod(x), np.dot(x, x)])


def hs071_jacobian(x):
    p = np.prod(x)
    return np.array([[p / x[0], p / x[1], p / x[2], p / x[3]], 2.0 * x])


def hs071(gradient=hs071_gradient, jacobian=hs071_jacobian):
    """HS071 with its analytic derivatives (or the ones given, to plant a bug)."""
    return ppfc_rs.Problem(
        4,
        hs071_cost,
        gradient,
        lower=[1.0] * 4,
        upper=[5.0] * 4,
        constraints=hs071_constraints,
        constraints_jacobian=jacobian,
        constraints_lower=[25.0, 40.0],
        constraints_upper=[np.inf, 40.0],
        constraint_names=["product ≥ 25", "sum of squares = 40"],
    )


HS071_START = np.array([1.0, 5.0, 5.0, 1.0])

# HS035: min 9 − 8x1 − 6x2 − 4x3 + 2x1² + 2x2² + x3² + 2x1x2 + 2x1x3
#        s.t. x1 + x2 + 2x3 ≤ 3, x ≥ 0 (a linear row); f* = 1/9 at (4/3, 7/9, 4/9).
HS035_SOLUTION = np.array([4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0])
HS035_COST = 1.0 / 9.0


def hs035():
    def cost(x):
        x1, x2, x3 = x
        return (
            9 - 8 * x1 - 6 * x2 - 4 * x3 + 2 * x1**2 + 2 * x2**2 + x3**2 + 2 * x1 * x2 + 2 * x1 * x3
        )

    def gradient(x):
        x1, x2, x3 = x
        return np.array(
            [-8 + 4 * x1 + 2 * x2 + 2 * x3, -6 + 4 * x2 + 2 * x1, -4 + 2 * x3 + 2 * x1]
        )

    return ppfc_rs.Problem(
        3,
        cost,
        gradient,
        lower=[0.0] * 3,
        linear_matrix=[[1.0, 1.0, 2.0]],
        linear_upper=[3.0],
    )
