"""Whole missions on ``--driver ros2`` against the test robot on a real DDS graph (loopback).

The closed loop runs on the robot's ``/clock`` in lock step (``use_sim_time``): each
``cmd_vel`` moves the robot one control period, so the result does not depend on the
machine's load. The robot is ``tests/ros2/robot_node.py`` (its own physics and ray casting,
nothing of waiterbt's simulator).
"""

from __future__ import annotations

import json
import math

import pytest

from tests.conftest import MISSIONS
from tests.ros.conftest import CLOSE_BOX, PUSH, profile_for
from tests.ros2.conftest import ROBOTS, RobotProcess
from waiterbt.mission import load_mission
from waiterbt.runtime.runner import RunOptions, run_mission

HALLWAY = MISSIONS / "hallway.yaml"
WORLD = MISSIONS / "worlds" / "hallway.yaml"


@pytest.mark.parametrize("profile", ["ros2_ir.yaml", "rosbot_xl.yaml"])
def test_hallway_on_ros2_docks_where_the_simulator_does(tmp_path, profile):
    mission = load_mission(HALLWAY)
    source = ROBOTS / profile
    sim = run_mission(mission, RunOptions(robot=str(source), seed=mission.seed)).summary
    assert sim["status"] == "success" and sim["docks"] == 1
    path = profile_for(source, "ws://localhost:9090", tmp_path, use_sim_time=True)
    tick = f"{1.0 / mission.tick_hz:g}"
    summary = tmp_path / "summary.json"
    lockstep = ("--clock", "lockstep", "--tick", tick)
    with RobotProcess(WORLD, source, tmp_path / "state.json", *lockstep) as bot:
        result = run_mission(
            mission,
            RunOptions(driver="ros2", robot=str(path), seed=mission.seed, summary=str(summary)),
        )
    state = bot.stop()
    s = json.loads(summary.read_text())
    assert result.exit_code == 0 and s["status"] == "success", s
    assert s["driver"] == "ros2" and s["docks"] == 1 and s["estops"] == 0
    x, y = state["pose"]
    sx, sy = sim["true_final_pose"]
    assert math.hypot(x - sx, y - sy) <= 0.02, ((x, y), (sx, sy))
    assert state["touches"] == 0
    assert state["last_cmd"] == [0.0, 0.0]
    # the odometry the driver saw, turned from the robot's odometry frame into the start frame
    assert math.isclose(s["final_pose"][0], x, abs_tol=2e-3)
    assert math.isclose(s["final_pose"][1], y, abs_tol=2e-3)


@pytest.mark.parametrize("profile", ["ros2_ir.yaml", "rosbot_xl.yaml"])
def test_started_1_5_cm_from_a_box_it_does_not_touch_it(tmp_path, profile):
    """Closer than the IR sensors' minimum range: REP 117's -inf ("too close") is an
    obstacle, and the guard holds the robot where it is."""
    world = tmp_path / "box_ahead.yaml"
    world.write_text(CLOSE_BOX)
    mission_path = tmp_path / "push.yaml"
    mission_path.write_text(PUSH)
    mission = load_mission(mission_path)
    source = ROBOTS / profile
    path = profile_for(source, "ws://localhost:9090", tmp_path, use_sim_time=True)
    trace = tmp_path / "trace.csv"
    lockstep = ("--clock", "lockstep", "--tick", f"{1.0 / mission.tick_hz:g}")
    with RobotProcess(world, source, tmp_path / "state.json", *lockstep) as bot:
        result = run_mission(mission, RunOptions(driver="ros2", robot=str(path), trace=str(trace)))
    state = bot.stop()
    assert result.summary["status"] != "fault", result.summary
    assert state["touches"] == 0
    assert abs(state["pose"][0]) < 1e-3  # it never moved toward the box
    assert state["last_cmd"] in (None, [0.0, 0.0])
    rows = trace.read_text().splitlines()
    header = rows[0].split(",")
    first = dict(zip(header, rows[1].split(",")))
    forward = (first["range_3"], first["range_4"])  # the two forward sensors
    if profile == "ros2_ir.yaml":  # the IR sensors: closer than their 5 cm minimum
        assert forward == ("-inf", "-inf")
    else:  # the lidar sees the face; reduced to the rim sensors' cones it is ~6 cm away
        assert all(float(r) < 0.1 for r in forward), forward
