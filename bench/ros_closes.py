"""Does the zero survive the close? ``--driver ros`` opened, driven at 5 cm/s for 0.5 s, closed;
then the command the robot received last. N times.

rosbridge_server drops what a client sent and it has not handled when the client closes;
the driver confirms its zero with a round trip before it closes (``docs/ros2.md``).
Against the protocol robot (default) or, with ``--url``, a real ``rosbridge_server`` on this
environment's ``ROS_DOMAIN_ID`` with the rclpy test robot ``tests/ros2/robot_node.py``
(started here).

    PYTHONPATH=. python bench/ros_closes.py [--runs 15] [--url ws://127.0.0.1:PORT]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT))
from machine import machine_line  # type: ignore[import-not-found]  # noqa: E402
from ros_faults import IR, NodeRobot, ProtocolRobot  # type: ignore[import-not-found]  # noqa: E402

from tests.ros.conftest import profile_for  # noqa: E402
from waiterbt.drivers.ros import RosDriver  # noqa: E402
from waiterbt.robot.profile import load_robot  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=15)
    parser.add_argument("--url", help="a real rosbridge_server's ws:// url")
    args = parser.parse_args(argv)
    print(machine_line())
    print(f"load average {os.getloadavg()[0]:.1f}")
    zeros, confirmed = 0, 0
    with tempfile.TemporaryDirectory() as tmp_dir:
        tmp = Path(tmp_dir)
        robot: Any = NodeRobot(args.url, tmp) if args.url else ProtocolRobot()
        try:
            profile = load_robot(profile_for(IR, robot.url, tmp))
            for run in range(args.runs):
                robot.start_run()
                driver = RosDriver.open(profile)
                for _ in range(10):
                    driver.read()
                    driver.command(0.05, 0.0)
                    time.sleep(0.05)
                driver.close()
                last = robot.last_cmd()
                zero = last in ([0.0, 0.0], (0.0, 0.0))
                zeros += zero
                confirmed += bool(getattr(driver, "zero_confirmed", False))
                print(f"close {run}: the robot's last command {last}")
        finally:
            robot.close()
    print(f"the zero reached the robot in {zeros} of {args.runs} closes")
    print(f"(the driver saw its round trip answered in {confirmed} of {args.runs})")
    print(f"load average {os.getloadavg()[0]:.1f}")
    return 0 if zeros == args.runs else 1


if __name__ == "__main__":
    raise SystemExit(main())
