"""Faults on ``--driver ros2`` against the test robot on a real DDS graph: each ends with a
zero command last (as the robot received it), one error line naming the topic, exit 3."""

from __future__ import annotations

import json
import signal
import threading
import time

from tests.conftest import MISSIONS
from tests.ros.conftest import FORWARD, cli_process, one_error_line, profile_for, run_cli
from tests.ros2.conftest import ROBOTS, RobotProcess
from waiterbt.robot.profile import load_robot

MISSION = MISSIONS / "hallway.yaml"
WORLD = MISSIONS / "worlds" / "hallway.yaml"
IR = ROBOTS / "ros2_ir.yaml"
XL = ROBOTS / "rosbot_xl.yaml"
URL = "ws://localhost:9090"  # (the rosbridge url, unused by ros2)
DT = 0.05  # the hallway mission's tick
#: how late the first zero may come after max_age and one tick, on a busy 2-core machine
SLACK_S = 0.05
#: stale-odometry runs against one robot: the issue's 20 of 20, in CI (about 3 s a run)
STALE_RUNS = 20


def _run(tmp_path, profile, *extra, mission=MISSION):
    return run_cli(tmp_path, "ros2", mission, profile, *extra)


def _settled(bot, seconds=0.3):
    """The robot's state once the driver's last messages have been taken."""
    time.sleep(seconds)
    return bot.state()


def test_stale_odometry_stops_the_robot_every_time(tmp_path, capsys):
    max_age = load_robot(IR).ros.max_age_s
    forward = tmp_path / "forward.yaml"
    forward.write_text(FORWARD)
    with RobotProcess(WORLD, IR, tmp_path / "state.json") as bot:
        for run in range(STALE_RUNS):
            stop = threading.Event()

            def silence_once_moving(stop: threading.Event = stop) -> None:
                while not stop.wait(0.02):
                    cmd = bot.state()["last_cmd"]
                    if cmd and cmd[0] > 0:
                        break
                if not stop.wait(0.3):  # under way
                    bot.proc.send_signal(signal.SIGUSR1)

            watcher = threading.Thread(target=silence_once_moving, daemon=True)
            watcher.start()
            try:
                code, summary = _run(tmp_path, IR, mission=forward)
            finally:
                stop.set()
                watcher.join(5)
            state = _settled(bot)
            line = one_error_line(capsys)
            assert code == 3, (run, line)
            assert "ros2 on /odom: no nav_msgs/msg/Odometry for" in line, (run, line)
            assert state["last_cmd"] == [0.0, 0.0], (run, state)
            # the fault was the silence, not odometry that went stale before it (a run at
            # 34fe0d8 in CI: no silence sent, the driver's fault line still named /odom)
            assert state["silenced_at"] is not None, (run, line, state)
            first_zero = state["first_zero_after_silence"] - state["silenced_at"]
            assert first_zero <= max_age + DT + SLACK_S, (run, first_zero)
            assert json.loads(summary.read_text())["status"] == "fault"
            bot.proc.send_signal(signal.SIGUSR2)  # the odometry speaks again: the next run
            time.sleep(0.2)


def test_wrong_cmd_type_is_exit_3_within_10_s(tmp_path, capsys):
    # the robot's controller takes Twist; the profile says TwistStamped
    args = ("--cmd-type", "geometry_msgs/msg/Twist")
    with RobotProcess(WORLD, XL, tmp_path / "state.json", *args) as bot:
        start = time.monotonic()
        code, _ = _run(tmp_path, XL)
        took = time.monotonic() - start
        state = _settled(bot, 0.1)
    line = one_error_line(capsys)
    assert code == 3 and took < 10.0, (code, took)
    assert "ros2 on /cmd_vel" in line and "geometry_msgs/msg/Twist" in line, line
    assert "TwistStamped" in line
    assert state["commands"] == 0  # nothing reached it


def test_wrong_odometry_type_is_exit_3_naming_the_topic(tmp_path, capsys):
    with RobotProcess(WORLD, IR, tmp_path / "state.json", "--wrong-odom-type") as bot:
        code, _ = _run(tmp_path, IR)
        state = _settled(bot, 0.1)
    line = one_error_line(capsys)
    assert code == 3
    assert "ros2 on /odom" in line and "geometry_msgs/msg/PoseStamped" in line, line
    assert state["last_cmd"] in (None, [0.0, 0.0])


def test_a_missing_topic_is_exit_3_naming_it(tmp_path, capsys):
    profile = profile_for(IR, URL, tmp_path, odom_topic="/nobody/odom")
    with RobotProcess(WORLD, IR, tmp_path / "state.json") as bot:
        code, _ = _run(tmp_path, profile)
        state = _settled(bot, 0.1)
    line = one_error_line(capsys)
    assert code == 3
    # (the robot's own topics are found within connect_timeout, 5 s: only this one is named)
    assert "ros2 on /nobody/odom: no publisher on the ROS 2 graph within 5 s" in line, line
    assert "ROS_DOMAIN_ID=" in line
    assert state["last_cmd"] in (None, [0.0, 0.0])


def test_sigterm_is_exit_130_with_a_zero_last_command(tmp_path):
    with RobotProcess(WORLD, IR, tmp_path / "state.json") as bot:
        run = cli_process("ros2", MISSION, IR)
        deadline = time.monotonic() + 30
        while not ((cmd := bot.state()["last_cmd"]) and cmd[0] > 0):
            assert run.poll() is None and time.monotonic() < deadline, run.communicate()
            time.sleep(0.02)
        time.sleep(0.3)
        run.send_signal(signal.SIGTERM)
        out, err = run.communicate(timeout=20)
        state = _settled(bot)
    assert run.returncode == 130, (out, err)
    assert "Traceback" not in err, err
    assert state["last_cmd"] == [0.0, 0.0], state
