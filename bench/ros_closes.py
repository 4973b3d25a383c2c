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

import os
import time

# (run as a script, bench/ is on the path; _ros_common puts the repository there too)
from _ros_common import arguments, robot  # type: ignore[import-not-found]

from waiterbt.drivers.ros import RosDriver
from waiterbt.robot.profile import load_robot


def main(argv: list[str] | None = None) -> int:
    args = arguments(__doc__ or "", 15, argv)
    zeros, confirmed = 0, 0
    with robot(args) as (bot, _, path):
        profile = load_robot(path)
        for run in range(args.runs):
            bot.start_run()
            driver = RosDriver.open(profile)
            for _ in range(10):
                driver.read()
                driver.command(0.05, 0.0)
                time.sleep(0.05)
            driver.close()
            last = bot.last_cmd()
            zero = last in ([0.0, 0.0], (0.0, 0.0))
            zeros += zero
            confirmed += bool(getattr(driver, "zero_confirmed", False))
            print(f"close {run}: the robot's last command {last}")
    print(f"the zero reached the robot in {zeros} of {args.runs} closes")
    print(f"(the driver saw its round trip answered in {confirmed} of {args.runs})")
    print(f"load average {os.getloadavg()[0]:.1f}")
    return 0 if zeros == args.runs else 1


if __name__ == "__main__":
    raise SystemExit(main())
