"""The derivative checkers on Python-defined problems: planted bugs are caught and named."""

import numpy as np

import hock_schittkowski as hs
import ppfc_rs

POINT = np.array([1.5, 2.5, 3.5, 2.0])


def test_correct_derivatives_pass():
    report = ppfc_rs.check_derivatives(hs.hs071(), POINT)
    assert report.passed, str(report)
    assert report.gradient["passed"] and report.constraints["passed"]
    assert report.error is None


def test_a_planted_gradient_bug_is_caught_at_its_component():
    def wrong(x):
        g = hs.hs071_gradient(x)
        g[2] += 0.5  # the bug: ∂f/∂x3 off by 0.5
        return g

    report = ppfc_rs.check_derivatives(hs.hs071(gradient=wrong), POINT)
    assert not report.passed
    assert report.gradient["failing_components"] == [2]
    worst = report.gradient["worst"]
    assert worst["index"] == 2
    assert abs(worst["analytic"] - worst["numeric"] - 0.5) < 1e-6
    assert "component 2" in str(report)


def test_a_planted_constraint_jacobian_bug_is_caught_at_its_row_and_column():
    def wrong(x):
        j = hs.hs071_jacobian(x)
        j[1, 3] = 0.0  # the bug: ∂(Σx²)/∂x4 dropped
        return j

    report = ppfc_rs.check_derivatives(hs.hs071(jacobian=wrong), POINT)
    assert not report.passed and report.gradient["passed"]
    rows = report.constraints
    assert rows["failing_entries"] == [(1, 3)]
    assert (rows["worst"]["row"], rows["worst"]["column"]) == (1, 3)
    assert rows["worst_row_name"] == "sum of squares = 40"


def test_named_cost_terms_are_checked_one_by_one():
    # f = a + b with a = x0², b = x0 x1; the gradient of b is wrong in component 1.
    terms = [
        ("a", lambda x: (x[0] ** 2, [2 * x[0], 0.0])),
        ("b", lambda x: (x[0] * x[1], [x[1], 2 * x[0]])),
    ]
    problem = ppfc_rs.Problem(
        2,
        lambda x: x[0] ** 2 + x[0] * x[1],
        lambda x: [2 * x[0] + x[1], x[0]],
        terms=terms,
    )
    report = ppfc_rs.check_derivatives(problem, [1.0, 2.0])
    assert not report.passed
    by_name = {t["name"]: t for t in report.gradient["terms"]}
    assert by_name["a"]["passed"] and not by_name["b"]["passed"]
    assert by_name["b"]["worst"]["index"] == 1
    # The total gradient is right, but the terms do not add up to it.
    assert report.gradient["failing_components"] == []
    assert not report.gradient["term_sum"]["passed"]


def test_gauss_newton_residuals_are_checked():
    problem = ppfc_rs.Problem(
        1,
        lambda x: 0.5 * (x[0] ** 2 - 2) ** 2,
        lambda x: [2 * x[0] * (x[0] ** 2 - 2)],
        residuals=lambda x: [x[0] ** 2 - 2],
        residuals_jacobian=lambda x: [[3 * x[0]]],  # the bug: should be 2x
        residual_count=1,
    )
    report = ppfc_rs.check_derivatives(problem, [1.5], method="richardson")
    assert not report.passed
    assert report.gauss_newton["jacobian_failures"] == 1
    assert not report.gauss_newton["gradient_passed"]


def test_a_failing_callback_is_reported_by_the_check():
    def broken(x):
        raise ValueError("boom")

    report = ppfc_rs.check_derivatives(hs.hs071(gradient=broken), POINT)
    assert not report.passed
    assert "gradient" in report.error and "boom" in report.error
