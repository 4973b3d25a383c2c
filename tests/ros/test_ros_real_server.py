"""``--driver ros`` against the protocol robot behaving as the real rosbridge_server 2.1 does
(``tests/ros/rosbridge_robot.py``): it drops what it has not handled when a client closes,
sends ``-inf`` as ``null`` in JSON (and as it is in CBOR), never sends ``status``, picks a
subscription's QoS from the publishers it has discovered, and lists one type per topic.

The fault cases are those of the native driver's tests (``tests/ros2/``): stale odometry,
started 1.5 cm from a box, a wrong ``cmd_type``, SIGTERM."""

from __future__ import annotations

import asyncio
import contextlib
import io
import json
import math
import signal
import threading
import time

import pytest

from tests.conftest import MISSIONS
from tests.ros.conftest import (
    CLOSE_BOX,
    FORWARD,
    PUSH,
    ROBOTS,
    cli_process,
    one_error_line,
    profile_for,
    run_cli,
)
from tests.ros.rosbridge_robot import RosbridgeRobot
from waiterbt.mission import load_mission
from waiterbt.robot.profile import load_robot
from waiterbt.runtime.runner import RunOptions, run_mission

pytest.importorskip("roslibpy")

MISSION = MISSIONS / "hallway.yaml"
WORLD = MISSIONS / "worlds" / "hallway.yaml"
IR = ROBOTS / "ros2_ir.yaml"
XL = ROBOTS / "rosbot_xl.yaml"
STALE_RUNS = 5  # bench/ros_faults.py does 20


def _silence_once_moving(bot: RosbridgeRobot, stop: threading.Event, since: int) -> None:
    while not any(vx > 0 for _, _, vx, _ in bot.commands[since:]):
        if stop.wait(0.02):
            return
    if not stop.wait(0.3):  # under way
        bot.publishing = False


def stale_odometry_run(bot: RosbridgeRobot, tmp_path, mission) -> tuple[int, str, list]:
    """One run of ``mission`` whose odometry falls silent once it moves: (exit code, stderr,
    the commands the robot handled in this run)."""
    profile = profile_for(IR, bot.url, tmp_path)
    before = len(bot.commands)
    ops = len(bot.ops)
    stop = threading.Event()
    watcher = threading.Thread(target=_silence_once_moving, args=(bot, stop, before), daemon=True)
    bot.publishing = True
    watcher.start()
    err = io.StringIO()
    try:
        with contextlib.redirect_stderr(err):
            code, _ = run_cli(tmp_path, "ros", mission, profile)
    finally:
        stop.set()
        watcher.join(5)
    # the driver's goodbye was read (handled or dropped): the commands are final
    deadline = time.monotonic() + 5
    while ("unadvertise", "/cmd_vel") not in bot.ops[ops:] and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.05)
    bot.publishing = True
    return code, err.getvalue(), bot.commands[before:]


def test_stale_odometry_leaves_the_robot_a_zero_every_time(tmp_path):
    """The robot drops the messages it has not handled when the driver closes (as
    rosbridge_server does): the zero must have been confirmed before the close."""
    mission = tmp_path / "forward.yaml"
    mission.write_text(FORWARD)
    with RosbridgeRobot(WORLD, IR) as bot:
        for run in range(STALE_RUNS):
            code, err, commands = stale_odometry_run(bot, tmp_path, mission)
            assert code == 3, (run, err)
            assert "/odom" in err and "no nav_msgs/msg/Odometry for" in err, (run, err)
            assert any(vx > 0 for _, _, vx, _ in commands), run  # it was moving
            assert commands[-1][2:] == (0.0, 0.0), (run, commands[-3:])
        dropped = list(bot.dropped)
    # the robot did drop what came just before each close (the unsubscribes at least)
    assert len(dropped) == STALE_RUNS and all(n > 0 for n in dropped), dropped


def test_the_zero_is_handled_before_the_close(tmp_path):
    """The driver's closing zero is handled by the server before the link closes, with a
    server that takes its time over each message."""
    from waiterbt.drivers.ros import RosDriver

    with RosbridgeRobot(WORLD, IR, handle_delay_s=0.05) as bot:
        driver = RosDriver.open(load_robot(profile_for(IR, bot.url, tmp_path)))
        driver.read()
        driver.command(0.05, 0.0)
        driver.close()
        assert bot.wait_for_op("unadvertise")
        time.sleep(0.1)
        last = bot.commands[-1]
    assert driver.zero_confirmed is True
    assert last[2:] == (0.0, 0.0)


@pytest.mark.parametrize("profile", ["ros2_ir.yaml", "rosbot_xl.yaml"])
def test_started_1_5_cm_from_a_box_it_sees_it_and_does_not_touch_it(tmp_path, profile):
    """Closer than the IR sensors' minimum: the robot publishes -inf ("too close"), JSON
    would make it null; the driver reads the ranges in CBOR and sees -inf."""
    world = tmp_path / "box_ahead.yaml"
    world.write_text(CLOSE_BOX)
    mission_path = tmp_path / "push.yaml"
    mission_path.write_text(PUSH)
    mission = load_mission(mission_path)
    source = ROBOTS / profile
    trace = tmp_path / "trace.csv"
    with RosbridgeRobot(world, source, clock="lockstep", tick_s=1.0 / mission.tick_hz) as bot:
        path = profile_for(source, bot.url, tmp_path, use_sim_time=True)
        result = run_mission(mission, RunOptions(driver="ros", robot=str(path), trace=str(trace)))
        assert bot.wait_for_op("unadvertise")
        touches = bot.truth_collisions()
        x, _ = bot.true_pose()
        subscribes = list(bot.subscribes)
    assert result.summary["status"] != "fault", result.summary
    assert touches == 0
    assert abs(x) < 1e-3  # it never moved toward the box
    rows = trace.read_text().splitlines()
    header = rows[0].split(",")
    first = dict(zip(header, rows[1].split(",")))
    forward = (first["range_3"], first["range_4"])  # the two forward sensors
    if profile == "ros2_ir.yaml":  # closer than their 5 cm minimum: -inf, not +inf
        assert forward == ("-inf", "-inf")
    else:
        assert all(float(r) < 0.1 for r in forward), forward
    ranges = [
        s for s in subscribes if s[1] in ("sensor_msgs/msg/Range", "sensor_msgs/msg/LaserScan")
    ]
    assert ranges and all(s[3] == "cbor" for s in ranges), subscribes


def test_every_subscription_asks_queue_length_0(tmp_path):
    from waiterbt.drivers.ros import RosDriver

    with RosbridgeRobot(WORLD, IR) as bot:
        driver = RosDriver.open(load_robot(profile_for(IR, bot.url, tmp_path)))
        driver.close()
        subscribes = list(bot.subscribes)
    assert len(subscribes) == 9, subscribes  # /odom and eight ranges
    assert all(s[2] == 0 for s in subscribes), subscribes


def test_wrong_cmd_type_is_exit_3_within_10_s_with_no_status_from_the_server(tmp_path, capsys):
    stamped = "geometry_msgs/msg/TwistStamped"
    with RosbridgeRobot(WORLD, IR) as bot:  # the base takes Twist
        profile = profile_for(IR, bot.url, tmp_path, cmd_type=stamped)
        start = time.monotonic()
        code, _ = run_cli(tmp_path, "ros", MISSION, profile)
        took = time.monotonic() - start
        commands = list(bot.commands)
    line = one_error_line(capsys)
    assert code == 3 and took < 10.0, (code, took)
    assert "/cmd_vel" in line and "geometry_msgs/msg/Twist" in line and stamped in line, line
    assert commands == []


def test_sigterm_is_exit_130_with_a_zero_last_command(tmp_path):
    with RosbridgeRobot(WORLD, IR) as bot:
        profile = profile_for(IR, bot.url, tmp_path)
        run = cli_process("ros", MISSION, profile)
        deadline = time.monotonic() + 30
        while not any(vx > 0 for _, _, vx, _ in bot.commands):
            assert run.poll() is None and time.monotonic() < deadline, run.communicate()
            time.sleep(0.02)
        time.sleep(0.3)
        run.send_signal(signal.SIGTERM)
        out, err = run.communicate(timeout=20)
        deadline = time.monotonic() + 5
        while not bot.dropped and time.monotonic() < deadline:  # the link closed
            time.sleep(0.01)
        last = bot.commands[-1]
    assert run.returncode == 130, (out, err)
    assert "Traceback" not in err, err
    assert last[2:] == (0.0, 0.0)


def test_publishers_discovered_late_are_waited_for(tmp_path):
    """rosbridge and rosapi discover the robot's (best-effort) range publishers 1 s after
    start: a subscribe before that is reliable and hears nothing."""
    from waiterbt.drivers.ros import RosDriver

    with RosbridgeRobot(WORLD, IR, bridge_discovery_s=1.0, rosapi_discovery_s=1.0) as bot:
        driver = RosDriver.open(load_robot(profile_for(IR, bot.url, tmp_path)))
        ranges = driver.read().ranges
        driver.close()
    assert len(ranges) == 8


def test_a_subscription_that_hears_nothing_is_made_again(tmp_path):
    """rosapi has seen the publishers, rosbridge's own node not yet: the first subscribes
    hear nothing, the second (after half the wait) does."""
    from waiterbt.drivers.ros import RosDriver

    with RosbridgeRobot(WORLD, IR, bridge_discovery_s=0.8) as bot:
        driver = RosDriver.open(load_robot(profile_for(IR, bot.url, tmp_path)))
        driver.read()
        driver.close()
        subscribes = [s[0] for s in bot.subscribes]
    assert subscribes.count("/ir/range_0") == 2, subscribes
    assert subscribes.count("/odom") == 1, subscribes  # (reliable: heard the first time)


def test_a_subscription_that_never_hears_says_why(tmp_path, capsys):
    with RosbridgeRobot(WORLD, IR, bridge_discovery_s=1e6) as bot:
        code, _ = run_cli(tmp_path, "ros", MISSION, profile_for(IR, bot.url, tmp_path))
    line = one_error_line(capsys)
    assert code == 3 and "/ir/range_0" in line, line
    assert "rosapi lists publishers of it" in line and "best-effort" in line, line
    assert "is the topic published" not in line


@pytest.mark.parametrize("linger_s", [3.0, 10.0])
def test_a_lingering_publisher_of_another_type_is_waited_out(tmp_path, linger_s):
    """For ``linger_s`` the graph also has a PoseStamped publisher of /odom (one that was
    replaced): rosapi lists /odom as PoseStamped (the first by name) and rosbridge refuses
    an Odometry subscribe. The driver waits until the graph has only Odometry."""
    from waiterbt.drivers.ros import RosDriver

    lingering = {"/odom": "geometry_msgs/msg/PoseStamped"}
    with RosbridgeRobot(WORLD, IR, lingering=lingering, linger_s=linger_s) as bot:
        start = time.monotonic()
        driver = RosDriver.open(load_robot(profile_for(IR, bot.url, tmp_path)))
        took = time.monotonic() - start
        pose = driver.read().pose
        driver.close()
        refusals = list(bot.refusals)
    assert pose == pytest.approx((0.0, 0.0), abs=1e-6)
    assert took >= linger_s - 0.5, took
    assert not any("/odom" in r for r in refusals), refusals


def test_a_wrong_odometry_type_still_fails_naming_what_rosapi_lists(tmp_path, capsys):
    with RosbridgeRobot(WORLD, IR, odom_type="geometry_msgs/msg/PoseStamped") as bot:
        code, _ = run_cli(tmp_path, "ros", MISSION, profile_for(IR, bot.url, tmp_path))
    line = one_error_line(capsys)
    assert code == 3
    assert "/odom" in line and "rosapi lists it as geometry_msgs/msg/PoseStamped" in line, line
    assert "about 10 s" in line, line  # says what a lingering type would look like


def test_the_robot_never_sends_status(tmp_path):
    """A refused advertise, a publish to a topic not advertised, a message that is not JSON:
    the real server logs them and answers nothing; the next answer is a service's."""
    from websockets.asyncio.client import connect

    async def talk(url: str) -> list[dict]:
        async with connect(url) as ws:
            await ws.send(json.dumps({"op": "advertise", "topic": "/cmd_vel",
                                      "type": "geometry_msgs/msg/TwistStamped"}))  # fmt: skip
            await ws.send(json.dumps({"op": "publish", "topic": "/x", "msg": {}}))
            await ws.send("not json")
            await ws.send(json.dumps({"op": "call_service", "service": "/rosapi/get_time",
                                      "id": "t"}))  # fmt: skip
            first = json.loads(await asyncio.wait_for(ws.recv(), 5))
            return [first]

    with RosbridgeRobot(WORLD, IR) as bot:
        replies = asyncio.run(talk(bot.url))
        refusals = list(bot.refusals)
    assert [r["op"] for r in replies] == ["service_response"], replies
    assert len(refusals) == 3, refusals
    assert math.isfinite(replies[0]["values"]["time"]["sec"])


def test_on_simulated_time_readings_before_the_first_clock_are_not_a_clock_fault(tmp_path):
    """rosbridge keeps no order between topics: the odometry of a simulation whose clock is
    at 1000 s may come before its first /clock. Seen with the real server and the rclpy
    robot (the lidar profile: 'the robot's clock is 1000.000 s ahead of ours')."""
    from waiterbt.drivers.ros import RosDriver

    with RosbridgeRobot(WORLD, IR, clock="lockstep", sim_start_s=1000.0, clock_silent_s=1.0) as bot:
        profile = load_robot(profile_for(IR, bot.url, tmp_path, use_sim_time=True))
        driver = RosDriver.open(profile)
        try:
            seen = driver.read()
            driver.command(0.0, 0.0)
            driver.advance(0.05)
            driver.read()
        finally:
            driver.close()
    assert seen.pose == pytest.approx((0.0, 0.0), abs=1e-6)


def test_a_rosapi_without_its_publishers_service_is_not_waited_for(tmp_path):
    """rosapi answers /rosapi/topics but not /rosapi/publishers: nobody can tell who
    publishes, so the driver does not wait for it (and opens)."""
    from waiterbt.drivers.ros import RosDriver

    with RosbridgeRobot(WORLD, IR) as bot:
        bot.publishers_service = False
        start = time.monotonic()
        driver = RosDriver.open(load_robot(profile_for(IR, bot.url, tmp_path)))
        took = time.monotonic() - start
        driver.read()
        driver.close()
    assert took < 4.0, took  # not connect_timeout (5 s) and a fault
