"""What ``bench/ros_faults.py`` and ``bench/ros_closes.py`` share: their command line
(``--runs``, ``--url``), the machine line, and the robot behind ``--driver ros`` -- the
protocol robot ``tests/ros/rosbridge_robot.py`` in this process (default), or, with ``--url``,
the rclpy test robot ``tests/ros2/robot_node.py`` (started here) behind a real
``rosbridge_server`` already running at that url on this environment's ``ROS_DOMAIN_ID``."""

from __future__ import annotations

import argparse
import os
import signal
import sys
import tempfile
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT))
from machine import machine_line  # type: ignore[import-not-found]  # noqa: E402

from tests.ros.conftest import profile_for  # noqa: E402

WORLD = ROOT / "missions" / "worlds" / "hallway.yaml"
IR = ROOT / "robots" / "ros2_ir.yaml"


class ProtocolRobot:
    """The protocol robot, seen as the benches need it."""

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
        self.proc = RobotProcess(WORLD, IR, tmp / "state.json")  # (its stderr: a file)

    def alive(self) -> str:
        code = self.proc.proc.poll()
        said = self.proc.stderr_text()[-300:]
        return "" if code is None else f"the robot node exited {code}: {said}"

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


def arguments(doc: str, runs: int, argv: list[str] | None) -> argparse.Namespace:
    """``--runs`` (default ``runs``) and ``--url``, parsed; the machine line and the load
    average printed."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--runs", type=int, default=runs)
    parser.add_argument("--url", help="a real rosbridge_server's ws:// url")
    args = parser.parse_args(argv)
    print(machine_line())
    print(f"load average {os.getloadavg()[0]:.1f}")
    return args


@contextmanager
def robot(args: argparse.Namespace) -> Iterator[tuple[Any, Path, Path]]:
    """The robot ``args`` asks for: (robot, a temporary folder, the ros2_ir profile pointing
    at it), closed at the end."""
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        bot: Any = NodeRobot(args.url, tmp) if args.url else ProtocolRobot()
        try:
            yield bot, tmp, profile_for(IR, bot.url, tmp)
        finally:
            bot.close()
