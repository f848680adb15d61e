"""The bench from Python returns its JSON report as a dict."""

import pytest

import ppfc_rs


def test_a_tiny_bench_returns_the_report():
    lines = []
    report = ppfc_rs.bench(
        [4], ["pg-sqp", "clarabel-sqp"], ["analytic"], 2, cycles=200, progress=lines.append
    )
    assert lines and "h_p 4" in lines[0]
    records = report["records"]
    assert {r["solver"] for r in records} == {"pg-sqp", "clarabel-sqp"}
    evaluation = report["eval_time_us"]["4"]  # one analytic cost + gradient, this run (µs)
    for record in records:
        assert record["horizon"] == 4 and record["solves"] == 2
        assert record["solve_time_us"]["mean"] / evaluation > 1  # the bench's mean/eval


def test_bad_bench_options_raise():
    with pytest.raises(ppfc_rs.ConfigError, match="horizons"):
        ppfc_rs.bench([0], states=1)
    with pytest.raises(ppfc_rs.InvalidInput, match="solvers"):
        ppfc_rs.bench([4], ["ipopt"])
