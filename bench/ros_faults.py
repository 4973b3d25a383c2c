"""Stale odometry on ``--driver ros`` (rosbridge), many times: exit 3 and a zero last command.

Two robots:

- default: the protocol robot ``tests/ros/rosbridge_robot.py`` in this process, which drops
  what it has not handled when a client closes, as rosbridge_server does;
- ``--url ws://127.0.0.1:PORT``: a **real** ``rosbridge_server`` already running there on
  this environment's ``ROS_DOMAIN_ID``; the bench starts the rclpy test robot
  ``tests/ros2/robot_node.py`` on that domain (docs/ros2.md, "Tested here", says how the
  server was run: it is a manual check, CI cannot fetch rosbridge_suite).

Each run: ``waiterbt run`` (in this process) of a mission that drives forward at once, the
odometry silenced 0.3 s after the robot got a non-zero command, resumed after the run.
Counts the runs that ended with exit 3 naming the odometry topic and whose last command the
robot received was zero.

    PYTHONPATH=. python bench/ros_faults.py [--runs 20] [--url ws://127.0.0.1:PORT]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import signal
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT))
from machine import machine_line  # type: ignore[import-not-found]  # noqa: E402

from tests.ros.conftest import profile_for  # noqa: E402
from tests.ros.test_ros_real_server import FORWARD  # noqa: E402
from waiterbt.cli import main as waiterbt  # noqa: E402

WORLD = ROOT / "missions" / "worlds" / "hallway.yaml"
IR = ROOT / "robots" / "ros2_ir.yaml"


class ProtocolRobot:
    """The protocol robot, seen as the bench needs it."""

    def __init__(self) -> None:
        from tests.ros.rosbridge_robot import RosbridgeRobot

        self.bot = RosbridgeRobot(WORLD, IR)
        self.bot.__enter__()
        self.url = self.bot.url
        self._since = 0

    def start_run(self) -> None:
        self._since = len(self.bot.commands)
        self._closes = len(self.bot.dropped)

    def moving(self) -> bool:
        return any(vx > 0 for _, _, vx, _ in self.bot.commands[self._since :])

    def silence(self, on: bool) -> None:
        self.bot.publishing = not on

    def last_cmd(self) -> Any:
        deadline = time.monotonic() + 5
        while len(self.bot.dropped) == self._closes and time.monotonic() < deadline:
            time.sleep(0.01)  # until the driver's link closed
        cmds = self.bot.commands[self._since :]
        return list(cmds[-1][2:]) if cmds else None

    def close(self) -> None:
        self.bot.__exit__(None, None, None)


class NodeRobot:
    """tests/ros2/robot_node.py behind a real rosbridge_server at ``url``."""

    def __init__(self, url: str, tmp: Path) -> None:
        from tests.ros2.conftest import RobotProcess

        self.url = url
        self.proc = RobotProcess(WORLD, IR, tmp / "state.json")
        # its stderr, read all along (a full pipe would stop the node)
        self.err: list[str] = []
        pipe = self.proc.proc.stderr
        threading.Thread(target=lambda: self.err.extend(pipe), daemon=True).start()

    def alive(self) -> str:
        code = self.proc.proc.poll()
        return "" if code is None else f"the robot node exited {code}: {''.join(self.err)[-300:]}"

    def start_run(self) -> None:
        self.proc.proc.send_signal(signal.SIGUSR2)
        time.sleep(0.3)
        # (a lost zero leaves the last command non-zero: count this run's commands)
        self._since = self.proc.state()["commands"]

    def moving(self) -> bool:
        state = self.proc.state()
        cmd = state["last_cmd"]
        return state["commands"] > self._since and bool(cmd and cmd[0] > 0)

    def silence(self, on: bool) -> None:
        self.proc.proc.send_signal(signal.SIGUSR1 if on else signal.SIGUSR2)

    def last_cmd(self) -> Any:
        time.sleep(0.5)  # anything still on its way through rosbridge and DDS
        return self.proc.state()["last_cmd"]

    def close(self) -> None:
        self.proc.stop()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--url", help="a real rosbridge_server's ws:// url")
    args = parser.parse_args(argv)
    print(machine_line())
    print(f"load average {os.getloadavg()[0]:.1f}")
    good, named_n, zero_n, took = 0, 0, 0, []
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        mission = tmp / "forward.yaml"
        mission.write_text(FORWARD)
        robot: Any = NodeRobot(args.url, tmp) if args.url else ProtocolRobot()
        profile = profile_for(IR, robot.url, tmp)
        where = f"an rclpy node behind rosbridge_server at {args.url}" if args.url else None
        print(f"robot: {where or 'the protocol robot'}")
        try:
            for run in range(args.runs):
                robot.start_run()
                stop = threading.Event()

                def silence(stop: threading.Event = stop) -> None:
                    while not stop.wait(0.02):
                        if robot.moving():
                            break
                    if not stop.wait(0.3):
                        robot.silence(True)

                watcher = threading.Thread(target=silence, daemon=True)
                watcher.start()
                err = io.StringIO()
                start = time.monotonic()
                with contextlib.redirect_stderr(err):
                    code = waiterbt(["run", str(mission), "--driver", "ros", "--robot",
                                     str(profile), "--quiet"])  # fmt: skip
                took.append(time.monotonic() - start)
                stop.set()
                watcher.join(5)
                last = robot.last_cmd()
                named = code == 3 and "/odom" in err.getvalue()
                zero = last in ([0.0, 0.0], (0.0, 0.0))
                named_n += named
                zero_n += zero
                good += named and zero
                print(f"run {run}: exit {code}, last command {last}  {err.getvalue().strip()[:90]}")
                if getattr(robot, "alive", lambda: "")():
                    print(robot.alive())
                    break
                robot.silence(False)
                time.sleep(0.2)
        finally:
            robot.close()
    print(f"{good} of {args.runs} runs: exit 3 naming /odom and the robot's last command zero")
    print(f"  ({named_n} exit 3 naming /odom, {zero_n} last command zero)")
    print(f"a run took {sum(took) / len(took):.1f} s; load average {os.getloadavg()[0]:.1f}")
    return 0 if good == args.runs else 1


if __name__ == "__main__":
    raise SystemExit(main())
