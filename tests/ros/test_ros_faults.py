"""Faults over rosbridge, through the CLI on the wall clock: every one ends with a zero
command last, one error line naming the topic, and exit 3."""

from __future__ import annotations

import json
import socket
import threading

import pytest

from tests.conftest import MISSIONS
from tests.ros.conftest import ROBOTS, one_error_line, profile_for, run_cli
from tests.ros.rosbridge_robot import RosbridgeRobot
from waiterbt.robot.profile import load_robot

pytest.importorskip("roslibpy")

MISSION = MISSIONS / "hallway.yaml"
WORLD = MISSIONS / "worlds" / "hallway.yaml"
IR = ROBOTS / "ros2_ir.yaml"
DT = 0.05  # the hallway mission's tick
#: how late a tick of the realtime loop may start: the 20 Hz loop's p99 lateness target
#: (docs/benchmarks.md, ROS 2 tick); the first zero goes out at a tick, and a busy machine
#: starts a tick a millisecond late now and then
LATE_S = 0.005


def _run(tmp_path, profile, *extra):
    return run_cli(tmp_path, "ros", MISSION, profile, *extra)


def test_stale_odometry_stops_the_robot_within_max_age_and_a_tick(tmp_path, capsys):
    with RosbridgeRobot(WORLD, IR) as bot:
        profile = profile_for(IR, bot.url, tmp_path)
        cut = {}

        def silence_once_moving() -> None:
            while not any(vx > 0 for _, _, vx, _ in bot.commands):
                if stop.wait(0.02):
                    return
            stop.wait(0.5)  # well under way
            cut["speed"] = bot.commands[-1][2]
            bot.publishing = False

        stop = threading.Event()
        watcher = threading.Thread(target=silence_once_moving, daemon=True)
        watcher.start()
        try:
            code, summary = _run(tmp_path, profile, "--trace", str(tmp_path / "trace.csv"))
        finally:
            stop.set()
            watcher.join(5)
        assert bot.wait_for_op("unadvertise")
        last_odom = bot.last_odom_wall
        assert last_odom is not None
        commands = list(bot.commands)
    line = one_error_line(capsys)
    assert code == 3
    assert "/odom" in line and "no nav_msgs/msg/Odometry for" in line, line
    assert cut["speed"] > 0.0  # the robot was moving when the odometry fell silent
    assert commands[-1][2:] == (0.0, 0.0)
    # the first zero after the odometry fell silent came within max_age + one tick (which
    # may start up to LATE_S late)
    first_zero = next(t for t, _, vx, vy in commands if t > last_odom and vx == vy == 0.0)
    max_age_s = load_robot(IR).ros.max_age_s  # the driver's limit, from the profile
    assert first_zero - last_odom <= max_age_s + DT + LATE_S, first_zero - last_odom
    # nothing but zeros after it
    assert all(vx == vy == 0.0 for t, _, vx, vy in commands if t >= first_zero)
    s = json.loads(summary.read_text())
    assert s["status"] == "fault" and s["driver"] == "ros"


def test_lost_connection_is_exit_3(tmp_path, capsys):
    with RosbridgeRobot(WORLD, IR) as bot:
        profile = profile_for(IR, bot.url, tmp_path)
        timer = threading.Timer(2.0, bot.drop_clients)
        timer.start()
        try:
            code, summary = _run(tmp_path, profile)
        finally:
            timer.cancel()
        commands = list(bot.commands)
    line = one_error_line(capsys)
    assert code == 3 and "lost the connection" in line, line
    # the link is gone: what the robot last heard must not be a motion it keeps doing
    # (its own command timeout stops it); here it is the last command before the drop
    assert commands, "the mission never commanded"
    assert json.loads(summary.read_text())["status"] == "fault"


def test_wrong_odometry_type_is_exit_3_naming_the_topic(tmp_path, capsys):
    with RosbridgeRobot(WORLD, IR, odom_type="geometry_msgs/msg/PoseStamped") as bot:
        profile = profile_for(IR, bot.url, tmp_path)
        code, _ = _run(tmp_path, profile)
        bot.wait_for_op("unadvertise")
        commands = list(bot.commands)
    line = one_error_line(capsys)
    assert code == 3
    assert "/odom" in line and "geometry_msgs/msg/PoseStamped" in line, line
    assert all(vx == vy == 0.0 for _, _, vx, vy in commands)


def test_unreachable_rosbridge_is_one_clear_line(tmp_path, capsys):
    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    url = f"ws://127.0.0.1:{port}"
    code, _ = _run(tmp_path, profile_for(IR, url, tmp_path))
    line = one_error_line(capsys)
    assert code == 3
    assert line == (
        f"waiterbt run: error: cannot reach rosbridge at {url}: is rosbridge_server running?"
    )


def test_a_robot_clock_far_from_ours_is_refused(tmp_path, capsys):
    with RosbridgeRobot(WORLD, IR, clock_offset_s=-30.0) as bot:
        code, _ = _run(tmp_path, profile_for(IR, bot.url, tmp_path))
        bot.wait_for_op("unadvertise")
        commands = list(bot.commands)
    line = one_error_line(capsys)
    assert code == 3 and "clock is 30.0" in line and "behind ours" in line, line
    assert all(vx == vy == 0.0 for _, _, vx, vy in commands)


def test_a_simulation_without_use_sim_time_is_refused_with_the_fix(tmp_path, capsys):
    with RosbridgeRobot(WORLD, IR, clock="lockstep") as bot:
        code, _ = _run(tmp_path, profile_for(IR, bot.url, tmp_path))
        commands = list(bot.commands)
    line = one_error_line(capsys)
    assert code == 3 and "set 'use_sim_time: true' in the ros section" in line, line
    assert commands and all(vx == vy == 0.0 for _, _, vx, vy in commands)  # never moved


def test_wrong_cmd_type_is_caught_from_rosapi_without_status_messages(tmp_path, capsys):
    """The real rosbridge_server sends no ``status`` for a wrong type (nor does the test robot):
    the driver asks rosapi for the graph's types before it advertises the command."""
    # the robot's base takes Twist (its profile's cmd_type)
    with RosbridgeRobot(WORLD, IR) as bot:
        stamped = "geometry_msgs/msg/TwistStamped"
        profile = profile_for(IR, bot.url, tmp_path, cmd_type=stamped)
        code, _ = _run(tmp_path, profile)
        commands = list(bot.commands)
    line = one_error_line(capsys)
    assert code == 3
    assert "/cmd_vel" in line and "geometry_msgs/msg/Twist" in line and stamped in line, line
    assert commands == []


def test_a_fault_is_the_last_line_of_its_process_no_exit_noise_after_it(tmp_path):
    """In its own interpreter, as a user runs it: roslibpy's reactor thread outlives the run
    and holds the driver, whose kept fault must not keep the run's Ruckig objects alive to
    the exit (nanobind would print dozens of 'leaked' lines after the error)."""
    import subprocess
    import sys
    import time

    with RosbridgeRobot(WORLD, IR) as bot:
        profile = profile_for(IR, bot.url, tmp_path)

        def silence_once_moving() -> None:
            deadline = time.monotonic() + 60
            while not any(vx > 0 for _, _, vx, _ in bot.commands):
                if time.monotonic() > deadline:
                    return
                time.sleep(0.02)
            bot.publishing = False

        threading.Thread(target=silence_once_moving, daemon=True).start()
        done = subprocess.run(
            [sys.executable, "-m", "waiterbt", "run", str(MISSION), "--driver", "ros",
             "--robot", str(profile), "--quiet"],
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
    lines = done.stderr.splitlines()
    assert done.returncode == 3, done.stderr
    assert len(lines) == 1 and lines[0].startswith("waiterbt run: error: rosbridge "), lines[:6]
