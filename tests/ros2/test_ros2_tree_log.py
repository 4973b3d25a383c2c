"""``--driver ros2`` publishes the running tree's transitions on the robot's graph.

On a real DDS graph (loopback, a domain of the test's own): the test robot
(``tests/ros2/robot_node.py``) and an independent rclpy subscriber
(``tests/ros2/tree_log_listener.py``, nothing of waiterbt) in processes of their own; the
run is ``waiterbt run --driver ros2 --record run.mcap``, whose ``/behavior_tree_log`` in the
recording is the run's transitions to compare with what the subscriber got.
"""

from __future__ import annotations

import importlib.util
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from tests.conftest import MISSIONS
from tests.ros.conftest import run_cli
from tests.ros2.conftest import ROBOTS, RobotProcess

mcap_reader = pytest.importorskip("mcap.reader")
mcap_ros2_decoder = pytest.importorskip("mcap_ros2.decoder")

LISTENER = Path(__file__).with_name("tree_log_listener.py")
WORLD = MISSIONS / "worlds" / "hallway.yaml"
IR = ROBOTS / "ros2_ir.yaml"

SHORT = """\
mission: short
description: 20 cm forward, guarded, then a pause (for the late listener to join)
limits: {speed: 0.1, accel: 0.2, jerk: 0.5}
duration: 10
tree:
  sequence:
    - reactive_sequence:
        - estop_guard: {range: 0.3, mode: abort}
        - move: {by: [0.2, 0.0]}
    - wait: {seconds: 2.0}
"""

#: what the graph carries without nav2_msgs (the Jazzy wheels have none), and with it
JSON_LOG = ("/waiterbt/behavior_tree_log", "std_msgs/msg/String")
NAV2_LOG = ("/behavior_tree_log", "nav2_msgs/msg/BehaviorTreeLog")


class Listener:
    def __init__(self, topic: str, kind: str, out: Path, *options: str):
        self.out = out
        self.proc = subprocess.Popen(
            [
                sys.executable,
                str(LISTENER),
                "--topic",
                topic,
                "--type",
                kind,
                "--out",
                str(out),
                *options,
            ],
            env=dict(os.environ),
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )
        deadline = time.monotonic() + 20
        while not (out.exists() and out.read_text().startswith('{"ready"')):
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.proc.kill()
                raise RuntimeError(f"the listener did not start: {self.proc.communicate()[1]}")
            time.sleep(0.02)

    def lines(self) -> list[str]:
        return self.out.read_text().splitlines()[1:]

    def stop(self) -> tuple[list[dict], list[str]]:
        """The messages received (decoded JSON) and the graph's types of the topic."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        lines = [json.loads(line) for line in self.lines()]
        assert lines and "types" in lines[-1], ("the listener did not end cleanly", lines[-1:])
        return lines[:-1], lines[-1]["types"]


def recorded_log(path: Path) -> list[list[tuple[str, int, str, str]]]:
    """The recording's /behavior_tree_log: each message's (name, uid, previous, current)."""
    out = []
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f, decoder_factories=[mcap_ros2_decoder.DecoderFactory()])
        for _s, _c, _m, msg in reader.iter_decoded_messages(topics=["/behavior_tree_log"]):
            out.append(
                [(e.node_name, e.uid, e.previous_status, e.current_status) for e in msg.event_log]
            )
    return out


def test_the_tree_s_transitions_are_on_the_graph_as_the_run_had_them(tmp_path, capsys):
    has_nav2 = importlib.util.find_spec("nav2_msgs") is not None
    topic, kind = NAV2_LOG if has_nav2 else JSON_LOG
    mission = tmp_path / "short.yaml"
    mission.write_text(SHORT)
    mcap = tmp_path / "run.mcap"
    with RobotProcess(WORLD, IR, tmp_path / "state.json") as bot:
        listener = Listener(topic, kind, tmp_path / "heard.jsonl")
        # on the graph from the start, subscribing only once the first transitions are out
        late = Listener(topic, kind, tmp_path / "late.jsonl", "--late")

        def join_late() -> None:
            deadline = time.monotonic() + 20
            while not listener.lines() and time.monotonic() < deadline:
                time.sleep(0.02)
            late.proc.send_signal(signal.SIGUSR1)

        joiner = threading.Thread(target=join_late, daemon=True)
        joiner.start()
        try:
            code, summary = run_cli(tmp_path, "ros2", mission, IR, "--record", str(mcap))
            joiner.join(20)
            # the run's last messages were acknowledged before its node left; give the
            # listener's own process a moment to write them
            deadline = time.monotonic() + 3
            expected = recorded_log(mcap) if code == 0 else []
            while len(listener.lines()) < len(expected) and time.monotonic() < deadline:
                time.sleep(0.05)
        finally:
            heard, types = listener.stop()
            heard_late = late.stop()[0]
        state = bot.stop()
    assert code == 0, capsys.readouterr().err
    s = json.loads(summary.read_text())
    assert s["status"] == "success" and s["driver"] == "ros2"
    assert state["last_cmd"] == [0.0, 0.0]
    assert types == [kind]
    # every tick with status changes, in order, each change as the run had it
    assert len(expected) >= 3, expected
    got = [
        [
            (e["node_name"], e["uid"], e["previous_status"], e["current_status"])
            for e in message["event_log"]
        ]
        for message in heard
    ]
    assert got == expected
    # transient local: a subscriber that joined after the first messages got them all too
    assert heard_late == heard
    first = dict((name, current) for name, _uid, _prev, current in got[0])
    assert first["Move"] == "RUNNING" and got[0][0][1] == 1
    assert got[-1][0][3] == "SUCCESS"  # the root, last
    # stamped on the robot's time base (the wall clock here), one stamp per message
    stamps = [m["timestamp"]["sec"] + 1e-9 * m["timestamp"]["nanosec"] for m in heard]
    assert stamps == sorted(stamps) and abs(stamps[-1] - time.time()) < 60
    assert all(e["timestamp"] == m["timestamp"] for m in heard for e in m["event_log"])
