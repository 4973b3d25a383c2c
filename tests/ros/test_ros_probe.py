"""``waiterbt probe ros`` against the rosbridge test robot."""

from __future__ import annotations

import json

import pytest

from tests.conftest import MISSIONS
from tests.ros.conftest import ROBOTS, profile_for
from tests.ros.rosbridge_robot import RosbridgeRobot
from waiterbt.cli import main

pytest.importorskip("roslibpy")

WORLD = MISSIONS / "worlds" / "open.yaml"


def test_probe_ros_lists_topics_and_sends_nothing(tmp_path, capsys):
    with RosbridgeRobot(WORLD, ROBOTS / "ros2_ir.yaml") as bot:
        profile = profile_for(ROBOTS / "ros2_ir.yaml", bot.url, tmp_path)
        assert main(["probe", "ros", "--robot", str(profile), "--seconds", "1"]) == 0
        ops = list(bot.ops)
        assert bot.commands == []
    assert not any(op in ("advertise", "publish") for op, _ in ops)
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("  0.5 s  odometry (") and "ranges" in lines[0]
    topics = {line.split(":")[0]: line for line in lines if line.startswith("/")}
    assert topics["/cmd_vel"].endswith("nothing sent)")
    assert "nav_msgs/msg/Odometry" in topics["/odom"] and topics["/odom"].endswith(": ok")
    for i in range(8):
        assert topics[f"/ir/range_{i}"].startswith(f"/ir/range_{i}: sensor_msgs/msg/Range, ")


def test_probe_ros_json_names_a_silent_topic_and_exits_3(tmp_path, capsys):
    with RosbridgeRobot(WORLD, ROBOTS / "rosbot_xl.yaml") as bot:
        bot.publishing = False  # the odometry is silent
        profile = profile_for(ROBOTS / "rosbot_xl.yaml", bot.url, tmp_path)
        code = main(["probe", "ros", "--robot", str(profile), "--seconds", "1", "--json"])
    out = json.loads(capsys.readouterr().out)
    by_topic = {t["topic"]: t for t in out["topics"]}
    assert code == 3
    assert by_topic["/odometry/filtered"]["messages"] == 0
    scan = by_topic["/scan_filtered"]
    assert scan["listed"] == "sensor_msgs/msg/LaserScan" and 8 <= scan["rate_hz"] <= 11


def test_probe_ros_spin_test_moves_5_cm_and_ends_at_zero(tmp_path, capsys):
    with RosbridgeRobot(WORLD, ROBOTS / "ros2_ir.yaml") as bot:
        profile = profile_for(ROBOTS / "ros2_ir.yaml", bot.url, tmp_path)
        args = ["probe", "ros", "--robot", str(profile), "--seconds", "0.5", "--spin-test"]
        assert main([*args, "--yes"]) == 0
        assert bot.wait_for_op("unadvertise")
        x, y = bot.true_pose()
        last = bot.commands[-1]
        peak = max(vx for _, _, vx, _ in bot.commands)
    out = capsys.readouterr().out
    assert "spin test: commanded 5 cm forward, odometry moved (0.0" in out
    assert 0.04 <= x <= 0.06 and abs(y) < 1e-9, (x, y)
    assert last[2:] == (0.0, 0.0) and peak == pytest.approx(0.02)


def test_probe_ros_asks_before_moving(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr("builtins.input", lambda prompt: "n")
    with RosbridgeRobot(WORLD, ROBOTS / "ros2_ir.yaml") as bot:
        profile = profile_for(ROBOTS / "ros2_ir.yaml", bot.url, tmp_path)
        args = ["probe", "ros", "--robot", str(profile), "--seconds", "0.5", "--spin-test"]
        assert main(args) == 0
        assert bot.commands == []
    assert "spin test skipped" in capsys.readouterr().out


def test_probe_ros_needs_a_robot(capsys):
    assert main(["probe", "ros"]) == 2
    assert "probe ros needs --robot FILE" in capsys.readouterr().err


def test_probe_ros_shows_too_close_as_minus_inf(tmp_path, capsys):
    """1.5 cm from a box the robot publishes -inf on the forward sensors; the probe reads the
    ranges in CBOR, as the driver does, and shows -inf, not inf (JSON's null)."""
    from tests.ros.test_ros_real_server import CLOSE_BOX

    world = tmp_path / "box_ahead.yaml"
    world.write_text(CLOSE_BOX)
    with RosbridgeRobot(world, ROBOTS / "ros2_ir.yaml") as bot:
        profile = profile_for(ROBOTS / "ros2_ir.yaml", bot.url, tmp_path)
        assert main(["probe", "ros", "--robot", str(profile), "--seconds", "1"]) == 0
    live = capsys.readouterr().out.splitlines()[0]
    ranges = live.split("ranges")[1].split()
    assert ranges[3:5] == ["-inf", "-inf"], live
