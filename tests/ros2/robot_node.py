"""A ROS 2 test robot for ``--driver ros2``: an rclpy node with physics of its own.

Run as a subprocess by the tests (``python tests/ros2/robot_node.py --world W --profile P
--state S``), on the ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE it is given. It imports
nothing from waiterbt: the world and the robot (radius, sensors, topics) are read from the
YAML files with PyYAML, and the physics and ray casting are the test plant's
(``tests/plant.py``), so the driver is checked against a robot that is not our simulator.

- Base: a disc that translates (omni wheels), its velocity following the last ``cmd_vel``
  with a first-order lag (``sim.motor_lag`` of the profile, 0.1 s by default), integrated
  exactly per step. A step that would overlap a box or a wall stops the disc at contact (found
  by bisection) and counts a touch when it was not touching before.
- Sensors: either one ``sensor_msgs/msg/Range`` per IR sensor (on the rim at its bearing,
  5 rays across its field of view, the nearest hit, a new frame of all sensors every
  ``sensors / ir.rate`` s) or a 720-ray ``sensor_msgs/msg/LaserScan`` from the centre (every
  ``sensors / ir.rate`` s). REP 117: a range below the minimum is published as ``-inf``,
  nothing within the maximum as ``+inf``.
- Odometry: ``nav_msgs/msg/Odometry`` in an odometry frame turned by 30 degrees and shifted
  from the start (a real robot's odometry starts where it booted), twist in the body frame.
  SIGUSR1 silences it (a stale-odometry fault), SIGUSR2 lets it speak again.
- Clocks: ``wall`` (physics at 100 Hz, odometry at 50 Hz, epoch stamps) or ``lockstep``
  (publishes ``/clock``; each ``cmd_vel`` received moves the robot on by one ``--tick``, then
  it publishes its readings and the clock; every 0.2 s without a command it publishes them
  again unchanged, so a driver can open).

The state file (JSON, replaced atomically after every command and at exit) has the pose in
the start frame, the touches, the last command and when the odometry was silenced.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # run as a script by the tests
from tests.plant import SCAN_RAYS, Base, Profile, Room, scan_ranges  # noqa: E402

ODOM_YAW = math.radians(30.0)
ODOM_SHIFT = (1.0, -2.0)


class RobotNode:
    """The ROS side: subscriptions, publishers, clocks."""

    def __init__(self, args: argparse.Namespace):
        self.writes = itertools.count()  # the state file's writes (write_state)
        import rclpy
        from geometry_msgs.msg import Twist, TwistStamped
        from nav_msgs.msg import Odometry
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        from rclpy.signals import SignalHandlerOptions
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import LaserScan, Range

        self.args = args
        self.profile = Profile.load(args.profile)
        self.frame_s = self.profile.frame_s
        self.world = Room.load(args.world)
        self.base = Base(self.world, self.profile.radius, self.profile.motor_lag_s)
        self.scan = self.profile.scan

        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
        self.rclpy = rclpy
        self.node = rclpy.create_node("test_robot")
        qos = QoSProfile(depth=5, reliability=ReliabilityPolicy.RELIABLE)
        cmd_type = args.cmd_type or self.profile.cmd_type
        self.stamped_cmd = cmd_type.endswith("TwistStamped")
        cmd_class = TwistStamped if self.stamped_cmd else Twist
        self.node.create_subscription(cmd_class, self.profile.cmd_topic, self.on_cmd, qos)
        odom_class = Odometry
        if args.wrong_odom_type:
            from geometry_msgs.msg import PoseStamped

            odom_class = PoseStamped
        self.odom_pub = self.node.create_publisher(odom_class, self.profile.odom_topic, qos)
        self.Odometry, self.Range, self.LaserScan, self.Clock = Odometry, Range, LaserScan, Clock
        if self.scan:
            self.scan_pub = self.node.create_publisher(LaserScan, self.profile.scan_topic, qos)
        else:
            topics = self.profile.range_topics
            self.range_pubs = [self.node.create_publisher(Range, t, qos) for t in topics]
        self.lockstep = args.clock == "lockstep"
        self.clock_pub = self.node.create_publisher(Clock, "/clock", qos) if self.lockstep else None
        self.t = 1000.0 if self.lockstep else time.time()  # the robot's clock, s
        self.next_frame = self.t
        self.last_cmd: list[float] | None = None
        self.commands = 0
        self.moving_since: float | None = None  # wall s of the first non-zero command
        self.silenced_at: float | None = None
        self.silent = False
        self.last_odom_wall: float | None = None
        self.first_zero_after_silence: float | None = None
        self.last_cmd_wall = 0.0
        self.running = True
        if self.lockstep:
            self.node.create_timer(0.2, self.idle)
        else:
            self.node.create_timer(0.01, self.physics)
            self.node.create_timer(0.02, self.publish_odom)

    # --- commands ----------------------------------------------------------------------------
    def on_cmd(self, msg: Any) -> None:
        twist = msg.twist if self.stamped_cmd else msg
        vx, vy = float(twist.linear.x), float(twist.linear.y)
        now = time.time()
        self.base.ux, self.base.uy = vx, vy
        self.last_cmd = [vx, vy]
        self.commands += 1
        self.last_cmd_wall = now
        if (vx or vy) and self.moving_since is None:
            self.moving_since = now
        zero = vx == 0.0 and vy == 0.0
        if zero and self.silenced_at is not None and self.first_zero_after_silence is None:
            self.first_zero_after_silence = now
        if self.lockstep:
            self.base.step(self.args.tick)
            self.t += self.args.tick
            self.publish_readings()
        self.write_state()

    def idle(self) -> None:
        if time.time() - self.last_cmd_wall > 0.2:
            self.publish_readings(frame=True)

    def physics(self) -> None:
        now = time.time()
        self.base.step(max(0.0, now - self.t))
        self.t = now
        if self.t >= self.next_frame:
            self.next_frame = max(self.next_frame + self.frame_s, self.t)
            self.publish_frame()

    def publish_readings(self, frame: bool = False) -> None:
        """Lock step: odometry, a sensor frame when one is due, then the clock."""
        self.publish_odom()
        if frame or self.t >= self.next_frame - 1e-9:
            if self.t >= self.next_frame - 1e-9:
                self.next_frame += self.frame_s
            self.publish_frame()
        clock = self.Clock()
        clock.clock = self.stamp()
        assert self.clock_pub is not None
        self.clock_pub.publish(clock)

    # --- readings ----------------------------------------------------------------------------
    def stamp(self) -> Any:
        from builtin_interfaces.msg import Time

        t = self.t if self.lockstep else time.time()
        sec = math.floor(t)
        return Time(sec=int(sec), nanosec=min(int((t - sec) * 1e9), 999_999_999))

    def silence(self, silent: bool) -> None:
        """SIGUSR1: the odometry falls silent now; SIGUSR2: it speaks again."""
        self.silent = silent
        self.silenced_at = time.time() if silent else None
        self.first_zero_after_silence = None
        self.write_state()

    def silenced(self) -> bool:
        if self.silent:
            return True
        after = self.args.silence_odom_after
        if after is None or self.moving_since is None:
            return False
        if time.time() - self.moving_since >= after:
            if self.silenced_at is None:
                self.silenced_at = time.time()
            return True
        return False

    def publish_odom(self) -> None:
        if self.silenced():
            return
        b = self.base
        if self.args.wrong_odom_type:  # the wrong type on the odometry topic
            from geometry_msgs.msg import PoseStamped

            wrong = PoseStamped()
            wrong.header.stamp = self.stamp()
            self.odom_pub.publish(wrong)
            return
        sx, sy = self.world.start
        rx, ry = b.x - sx, b.y - sy
        c, s = math.cos(ODOM_YAW), math.sin(ODOM_YAW)
        msg = self.Odometry()
        msg.header.stamp = self.stamp()
        msg.header.frame_id = "odom"
        msg.child_frame_id = "base_link"
        msg.pose.pose.position.x = ODOM_SHIFT[0] + c * rx - s * ry
        msg.pose.pose.position.y = ODOM_SHIFT[1] + s * rx + c * ry
        msg.pose.pose.orientation.z = math.sin(ODOM_YAW / 2)
        msg.pose.pose.orientation.w = math.cos(ODOM_YAW / 2)
        msg.twist.twist.linear.x, msg.twist.twist.linear.y = b.vx, b.vy  # body = start frame
        self.odom_pub.publish(msg)
        self.last_odom_wall = time.time()

    def publish_frame(self) -> None:
        b = self.base
        if self.scan:
            msg = self.LaserScan()
            msg.header.stamp = self.stamp()
            msg.header.frame_id = "laser"
            msg.angle_min = -math.pi
            msg.angle_increment = 2 * math.pi / SCAN_RAYS
            msg.angle_max = msg.angle_min + msg.angle_increment * (SCAN_RAYS - 1)
            msg.range_min, msg.range_max = 0.05, 12.0
            msg.ranges = scan_ranges(self.world, b.x, b.y, msg.range_max)
            self.scan_pub.publish(msg)
            return
        p = self.profile
        for r, pub in zip(p.ir_ranges(self.world, b.x, b.y), self.range_pubs):
            msg = self.Range()
            msg.header.stamp = self.stamp()
            msg.radiation_type = self.Range.INFRARED
            msg.field_of_view = p.fov
            msg.min_range, msg.max_range = p.min_range, p.max_range
            msg.range = r
            pub.publish(msg)

    # --- state -------------------------------------------------------------------------------
    def write_state(self) -> None:
        sx, sy = self.world.start
        state = {
            "pose": [self.base.x - sx, self.base.y - sy],
            "touches": self.base.touches,
            "last_cmd": self.last_cmd,
            "commands": self.commands,
            "silenced_at": self.silenced_at,
            "last_odom_wall": self.last_odom_wall,
            "first_zero_after_silence": self.first_zero_after_silence,
        }
        # a file of its own for each write: silence() writes from the SIGUSR1 handler, which can
        # interrupt a write in progress -- with one shared temporary file the interrupted write
        # went on into the file the handler had just renamed into place, leaving the handler's
        # state with the tail of the longer one after it (a reader's JSONDecodeError)
        tmp = f"{self.args.state}.{next(self.writes)}.tmp"  # next(): one call, not split
        Path(tmp).write_text(json.dumps(state))
        os.replace(tmp, self.args.state)

    def spin(self) -> None:
        self.write_state()
        while self.running:
            self.rclpy.spin_once(self.node, timeout_sec=0.05)
        for _ in range(20):  # whatever came before the stop
            self.rclpy.spin_once(self.node, timeout_sec=0.0)
        self.write_state()
        self.node.destroy_node()
        self.rclpy.try_shutdown()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--world", required=True)
    parser.add_argument("--profile", required=True)
    parser.add_argument("--state", required=True)
    parser.add_argument("--clock", choices=("wall", "lockstep"), default="wall")
    parser.add_argument("--tick", type=float, default=0.05, help="lockstep: s per command")
    parser.add_argument("--cmd-type", help="subscribe to the command as this type instead")
    parser.add_argument(
        "--wrong-odom-type",
        action="store_true",
        help="publish geometry_msgs/msg/PoseStamped on the odometry topic",
    )
    parser.add_argument(
        "--silence-odom-after", type=float, help="stop odometry S wall s after first motion"
    )
    args = parser.parse_args()
    robot = RobotNode(args)

    def stop(*_: Any) -> None:
        robot.running = False

    signal.signal(signal.SIGTERM, stop)
    signal.signal(signal.SIGUSR1, lambda *_: robot.silence(True))
    signal.signal(signal.SIGUSR2, lambda *_: robot.silence(False))
    signal.signal(signal.SIGINT, stop)
    robot.spin()


if __name__ == "__main__":
    main()
