"""The simulated Section V experiment from Python: scenarios, the run, its summary and log."""

import io
import json

import numpy as np
import pytest

import ppfc_rs
from small_scenario import SMALL


@pytest.fixture(scope="module")
def run():
    return ppfc_rs.run_experiment(SMALL, progress=False)


def test_the_scaled_down_default_scenario_completes_within_the_limits(run):
    summary = run.summary
    assert summary["path_completed"]
    assert summary["cycles"] == len(run.log["time"]) > 100
    violations = summary["max_violation"]
    assert all(value == 0.0 for value in violations.values()), violations
    assert summary["position_error_mm"]["rms"] < 1.0
    assert summary["angle_error_deg"]["rms"] < 2.0
    assert summary["solver"] == "pg-sqp" and summary["horizon"] == 8
    assert "Table II" in run.table_two and "Table I" in run.table_one


def test_the_log_has_one_row_per_cycle_in_si_units(run):
    log = run.log
    n = len(log["time"])
    assert log["tool_position"].shape == (n, 3)
    assert log["joint_positions"].shape == (n, 7) and log["joint_commands"].shape == (n, 7)
    np.testing.assert_allclose(np.diff(log["time"]), 0.01, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(log["tool_axis"], axis=1), 1.0, atol=1e-9)
    assert log["converged"].dtype == bool and log["tracked_segment"].dtype == np.int64
    assert np.all(np.isfinite(log["joint_commands"]))
    assert np.all(log["arc_length"][-1] >= log["arc_length"][0])


def test_the_figures_series_match_the_summary(run):
    figures = run.figures
    n = len(run.log["time"])
    assert figures["position_error"].shape == (n,)
    assert figures["desired_normal"].shape == (n, 3)
    rms_mm = np.sqrt(np.mean(figures["position_error"] ** 2)) * 1e3
    assert abs(rms_mm - run.summary["position_error_mm"]["rms"]) < 1e-9
    # N_d and n give the angular error of Table II.
    cosines = np.sum(figures["desired_normal"] * run.log["tool_axis"], axis=1)
    angles = np.arccos(np.clip(cosines, -1, 1))
    np.testing.assert_allclose(angles, figures["angle_error"], atol=1e-7)
    assert figures["registered_path"].shape == figures["path_points"].shape


def test_the_run_writes_the_cli_files(run, tmp_path):
    run.write(tmp_path / "out")
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == sorted(
        ["summary.json", "log.csv", "events.csv", "config.toml", "path.csv", "path.svg",
         "errors.svg", "layer_height.svg", "solve_time.svg"]
    )
    written = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert written["cycles"] == run.summary["cycles"]
    # The run repeats from its config.toml (the same cycles and errors).
    again = ppfc_rs.run_experiment(str(tmp_path / "out" / "config.toml"), progress=False)
    assert again.summary["cycles"] == run.summary["cycles"]
    assert again.summary["position_error_mm"] == run.summary["position_error_mm"]


def test_progress_is_reported_and_a_raising_progress_callback_raises():
    seen = []
    ppfc_rs.run_experiment({**SMALL, "run": {"max_duration": 0.5}}, progress=seen.append)
    assert seen and all(0.0 <= f <= 1.0 for f in seen) and seen == sorted(seen)

    def stop(fraction):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        ppfc_rs.run_experiment({**SMALL, "run": {"max_duration": 0.5}}, progress=stop)


def test_the_progress_bar_draws_on_its_stream():
    stream = io.StringIO()
    with ppfc_rs.ProgressBar("printing", stream=stream) as bar:
        bar.update(0.5)
    assert "50%" in stream.getvalue() and stream.getvalue().endswith("\n")


def test_scenarios_from_toml_dict_and_their_errors(tmp_path):
    default = ppfc_rs.Scenario()
    assert ppfc_rs.Scenario.from_toml_string(default.to_toml()).to_dict() == default.to_dict()
    changed = default.updated({"controller": {"horizon": 4}, "solver": {"name": "clarabel-sqp"}})
    assert changed.to_dict()["controller"]["horizon"] == 4
    assert changed.to_dict()["controller"]["dt"] == default.to_dict()["controller"]["dt"]
    file = tmp_path / "scenario.toml"
    file.write_text("[controller]\nhorizon = 0\n")
    with pytest.raises(ppfc_rs.ConfigError, match="horizon"):
        ppfc_rs.Scenario.from_toml(file)
    with pytest.raises(ppfc_rs.ConfigError, match="unknown field `horizn`"):
        ppfc_rs.Scenario.from_dict({"controller": {"horizn": 4}})
    with pytest.raises(ValueError, match="solver"):
        ppfc_rs.Scenario.from_dict({"solver": {"name": "ipopt"}})
    with pytest.raises(ppfc_rs.ConfigError, match="cannot read"):
        ppfc_rs.Scenario.from_toml(tmp_path / "missing.toml")
