"""The Fig. 4 controller stepped cycle by cycle from Python, as a robot loop steps it."""

import pathlib

import numpy as np
import pytest

import ppfc_rs
from small_scenario import SMALL


def step_loop(controller, q, cycles, feedback=0.8e-3):
    """An ideal plant: q ← q + dt · command. Returns the commands sent."""
    commands = []
    for _ in range(cycles):
        result = controller.step(q, feedback)
        command = result.command
        commands.append(command)
        q = q + controller.dt * command
    return np.array(commands), result


def test_stepping_from_measured_states_gives_safe_commands():
    scenario = ppfc_rs.Scenario.from_dict(SMALL)
    controller, robot, path, q0 = ppfc_rs.Controller.from_scenario(scenario)
    assert robot.dof == controller.dof == 7 and q0.shape == (7,)
    commands, last = step_loop(controller, q0, 60)
    limits = robot.limits
    assert np.all(np.isfinite(commands))
    assert np.all(np.abs(commands) <= limits["velocity_max"] + 1e-12)
    accelerations = np.diff(np.vstack([np.zeros(7), commands]), axis=0) / controller.dt
    assert np.all(np.abs(accelerations) <= limits["acceleration_max"] * (1 + 1e-9))
    assert last.status == "converged" and not last.fallback
    assert last.iterations >= 1 and last.outer_iterations >= 1
    assert last.tracked_segment >= 0 and abs(last.lateral_distance) < 1e-3
    np.testing.assert_array_equal(controller.command, last.command)
    assert controller.solution.shape == (8 * 7,)
    assert controller.last_step_time > 0


def test_a_controller_built_from_arrays_matches_the_experiments():
    scenario = ppfc_rs.Scenario.from_dict(SMALL)
    reference, robot, path, q0 = ppfc_rs.Controller.from_scenario(scenario)
    rebuilt = ppfc_rs.Controller(robot, ppfc_rs.Path(path.points, path.normals), SMALL)
    a, _ = step_loop(reference, q0, 10)
    b, _ = step_loop(rebuilt, q0, 10)
    np.testing.assert_array_equal(a, b)


def test_the_panda_and_a_path_from_csv(tmp_path):
    robot = ppfc_rs.Robot.panda(tool_length=0.1)
    assert (robot.base_link, robot.tip_link) == ("panda_link0", "panda_link8")
    _, _, path, q0 = ppfc_rs.Controller.from_scenario(ppfc_rs.Scenario.from_dict(SMALL))
    file = tmp_path / "path.csv"
    file.write_text(path.to_csv())
    from_csv = ppfc_rs.Path.from_csv(file)
    np.testing.assert_allclose(from_csv.points, path.points, atol=1e-9)
    position, axis = robot.forward_kinematics(q0)
    np.testing.assert_allclose(position, path.points[0], atol=1e-6)
    q = robot.place_tool(path.points[0], path.normals[0])
    np.testing.assert_allclose(robot.forward_kinematics(q)[0], path.points[0], atol=1e-6)
    controller = ppfc_rs.Controller(robot, from_csv, solver="clarabel-sqp")
    commands, _ = step_loop(controller, q0, 5)
    assert np.all(np.isfinite(commands))


def test_a_python_external_controller_owns_the_tool_axis():
    scenario = ppfc_rs.Scenario.from_dict(SMALL)
    _, robot, path, q0 = ppfc_rs.Controller.from_scenario(scenario)
    calls = []

    def hold(feedback, dt):
        calls.append((feedback, dt))
        return 0.0

    controller = ppfc_rs.Controller(robot, path, scenario, external=hold)
    result = controller.step(q0, 0.9e-3)
    assert result.normal_speed == 0.0 and calls == [(0.9e-3, 0.01)]

    def broken(feedback, dt):
        raise RuntimeError("force sensor offline")

    controller = ppfc_rs.Controller(robot, path, scenario, external=broken)
    with pytest.raises(RuntimeError, match="force sensor offline"):
        controller.step(q0, 0.9e-3)


def test_implausible_readings_brake_and_bad_input_raises():
    controller, robot, path, q0 = ppfc_rs.Controller.from_scenario(
        ppfc_rs.Scenario.from_dict(SMALL)
    )
    controller.step(q0, None)
    bad = q0.copy()
    bad[3] = np.nan
    result = controller.step(bad, None)
    assert result.implausible == "non_finite" and result.status is None
    assert np.all(np.isfinite(result.command))
    with pytest.raises(ppfc_rs.InvalidInput, match="q: has 6 entries, the robot has 7 joints"):
        controller.step(q0[:6], None)
    with pytest.raises(ppfc_rs.PathError):
        ppfc_rs.Path([[0, 0, 0], [0, 0, 0]], [[0, 0, 1], [0, 0, 1]])
    with pytest.raises(ppfc_rs.PathError, match="missing.csv"):
        ppfc_rs.Path.from_csv("missing.csv")
    with pytest.raises(ppfc_rs.RobotError, match="robot.urdf"):
        ppfc_rs.Robot.from_urdf("no-such-robot.urdf")
    with pytest.raises(ppfc_rs.RobotError, match="tool_length"):
        ppfc_rs.Robot.panda(tool_length=-1.0)
    with pytest.raises(ppfc_rs.InvalidInput, match="unknown solver"):
        ppfc_rs.Controller(robot, path, solver="ipopt")
    with pytest.raises(ppfc_rs.ConfigError, match="horizon"):
        ppfc_rs.Controller(robot, path, {"controller": {"horizon": 0}})
    with pytest.raises(ppfc_rs.InvalidInput, match="scenario: give a Scenario"):
        ppfc_rs.Controller(robot, path, 42)


ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_a_robot_from_urdf_drives_the_same_controller_as_the_embedded_panda():
    urdf = ppfc_rs.Robot.from_urdf(ROOT / "problems/kinematics/urdf/panda.urdf")
    panda = ppfc_rs.Robot.panda()
    assert (urdf.base_link, urdf.tip_link, urdf.dof) == ("panda_link0", "panda_link8", 7)
    _, _, path, q0 = ppfc_rs.Controller.from_scenario(ppfc_rs.Scenario.from_dict(SMALL))
    np.testing.assert_allclose(
        urdf.forward_kinematics(q0)[0], panda.forward_kinematics(q0)[0], atol=1e-9
    )
    commands, last = step_loop(ppfc_rs.Controller(urdf, path, SMALL), q0, 10)
    assert last.status == "converged" and np.all(np.isfinite(commands))
    ur5e = ppfc_rs.Robot.from_urdf(ROOT / "problems/ppfc/tests/data/ur5e.urdf")
    assert ur5e.dof == 6 and np.all(ur5e.limits["jerk_max"] > 0)


def test_joint_positions_may_be_any_1_d_array_like():
    scenario = ppfc_rs.Scenario.from_dict(SMALL)
    reference, robot, path, q0 = ppfc_rs.Controller.from_scenario(scenario)
    expected = reference.step(q0, None).command
    strided = np.repeat(q0, 2)[::2]  # a non-contiguous view
    for q in [list(q0), tuple(q0), strided]:
        controller, _, _, _ = ppfc_rs.Controller.from_scenario(scenario)
        np.testing.assert_array_equal(controller.step(q, None).command, expected)
    position, _ = robot.forward_kinematics(list(q0))
    np.testing.assert_allclose(position, robot.forward_kinematics(q0)[0])
    integers = robot.forward_kinematics(np.zeros(7, dtype=np.int64))[0]
    np.testing.assert_array_equal(integers, robot.forward_kinematics(np.zeros(7))[0])
    with pytest.raises(ppfc_rs.InvalidInput, match="q: not a 1-D float array"):
        reference.step("seven joints", None)
    with pytest.raises(ppfc_rs.InvalidInput, match="q: not a 1-D float array"):
        reference.step(np.zeros((7, 1)), None)
