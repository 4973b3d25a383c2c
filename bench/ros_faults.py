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

import contextlib
import io
import os
import threading
import time

# (run as a script, bench/ is on the path; _ros_common puts the repository there too)
from _ros_common import arguments, robot  # type: ignore[import-not-found]

from tests.ros.conftest import FORWARD, run_cli


def main(argv: list[str] | None = None) -> int:
    args = arguments(__doc__ or "", 20, argv)
    good, named_n, zero_n, took = 0, 0, 0, []
    with robot(args) as (bot, tmp, profile):
        mission = tmp / "forward.yaml"
        mission.write_text(FORWARD)
        where = f"an rclpy node behind rosbridge_server at {args.url}" if args.url else None
        print(f"robot: {where or 'the protocol robot'}")
        for run in range(args.runs):
            bot.start_run()
            stop = threading.Event()

            def silence(stop: threading.Event = stop) -> None:
                while not stop.wait(0.02):
                    if bot.moving():
                        break
                if not stop.wait(0.3):
                    bot.silence(True)

            watcher = threading.Thread(target=silence, daemon=True)
            watcher.start()
            err = io.StringIO()
            start = time.monotonic()
            with contextlib.redirect_stderr(err):
                code, _ = run_cli(tmp, "ros", mission, profile)
            took.append(time.monotonic() - start)
            stop.set()
            watcher.join(5)
            last = bot.last_cmd()
            named = code == 3 and "/odom" in err.getvalue()
            zero = last in ([0.0, 0.0], (0.0, 0.0))
            named_n += named
            zero_n += zero
            good += named and zero
            print(f"run {run}: exit {code}, last command {last}  {err.getvalue().strip()[:90]}")
            if getattr(bot, "alive", lambda: "")():
                print(bot.alive())
                break
            bot.silence(False)
            time.sleep(0.2)
    print(f"{good} of {args.runs} runs: exit 3 naming /odom and the robot's last command zero")
    print(f"  ({named_n} exit 3 naming /odom, {zero_n} last command zero)")
    print(f"a run took {sum(took) / len(took):.1f} s; load average {os.getloadavg()[0]:.1f}")
    return 0 if good == args.runs else 1


if __name__ == "__main__":
    raise SystemExit(main())
