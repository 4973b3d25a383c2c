"""A ROS 2 robot behind rosbridge: ``--driver ros`` (optional extra ``ros``: roslibpy).

Every ROS 2 distribution ships ``rosbridge_server``, a JSON protocol over a WebSocket; this
driver speaks it with :mod:`roslibpy` (``docs/ros2.md``). Everything comes from the robot
profile's ``ros:`` section (:class:`~waiterbt.robot.profile.RosConfig`):

- the command: ``geometry_msgs/msg/Twist`` or ``TwistStamped`` on ``cmd_topic``, published on
  **every** tick (the base's own command timeout then stops a robot whose controller died),
  zero on every stop path and on close, and unadvertised at the end;
- the odometry: ``nav_msgs/msg/Odometry`` on ``odom_topic``, turned into the start frame (the
  robot starts at (0, 0) facing +x, as in the simulator);
- the ranges: one ``sensor_msgs/msg/Range`` topic per sensor, or one
  ``sensor_msgs/msg/LaserScan`` reduced to the profile's sensor bearings and fields of view
  (:func:`reduce_scan`), so a lidar robot has the same 8 directions.

Time: the loop ticks on the wall clock (the runner waits), or with ``use_sim_time`` on the
robot's ``/clock`` (``advance()`` waits for it, as a ROS node does in a simulation). A
reading's age comes from its header stamp; the robot's clock offset is measured from the
first messages and a robot whose clock is further than ``clock_tolerance`` from ours is
refused at open (clocks not synchronised, or a simulation without ``use_sim_time``).

Safety: odometry or ranges older than ``max_age``, a lost connection, or a topic of the
wrong type (as ``rosapi`` lists it at open, before the command is advertised; a ``status``
error from rosbridge; or a message without the type's fields) is a
:class:`~waiterbt.core.errors.DriverError` naming the topic: the driver commands zero while
the link is up and raises; later calls command zero and raise the same error again.

rosbridge's JSON turns ``inf`` and ``NaN`` into ``null`` (JSON has neither), so the ranges
and scans are subscribed with rosbridge's ``compression: "cbor"``: binary CBOR frames whose
floats are IEEE doubles (``-inf`` too close, ``+inf`` nothing seen, ``NaN`` no data, as REP
117 defines them), decoded here with :mod:`cbor2` (roslibpy has no binary frames). Only if
that hook cannot be installed does a range come as JSON, and then :class:`RangeDecoder` reads a
``null`` by the sensor's last reading (see its doc).

Start-up and shut-down follow what the real ``rosbridge_server`` does (``docs/ros2.md``):
before subscribing, the driver waits until ``rosapi`` lists every reading's topic with
publishers and the profile's type (rosbridge picks a subscription's QoS from the publishers
it has discovered when the ``subscribe`` comes: too early, and a best-effort publisher is
never heard); a topic still silent after half the wait is subscribed once more. On close, the
zero command is confirmed before the link goes: rosbridge handles a client's messages in
order on one thread and drops the unhandled ones when the client closes, so the driver waits
for the answer to a service call (``/rosapi/get_time``; any answer, even "does not exist",
comes only after the zero before it was handled), then unadvertises and closes.
"""

from __future__ import annotations

import contextlib
import logging
import math
import socket
import struct
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any
from urllib.parse import urlparse

import numpy as np

from waiterbt.core.errors import DriverError
from waiterbt.drivers.base import Driver
from waiterbt.robot.perception import Observation

if TYPE_CHECKING:
    from waiterbt.robot.profile import IRConfig, RobotProfile, RosConfig

ODOMETRY = "nav_msgs/msg/Odometry"
RANGE = "sensor_msgs/msg/Range"
LASER_SCAN = "sensor_msgs/msg/LaserScan"
CLOCK = "rosgraph_msgs/msg/Clock"
CLOCK_TOPIC = "/clock"
#: how long open() waits for the first message of every topic, at least (s)
FIRST_MESSAGE_TIMEOUT_S = 2.0
#: the service whose answer confirms, on close, that rosbridge handled the zero before it
CONFIRM_SERVICE = "/rosapi/get_time"
#: how long close() waits for that answer (s)
CONFIRM_TIMEOUT_S = 1.0
#: how long a reading topic that rosapi lists with another type is watched before that is a
#: fault (s): rosapi lists one type per topic, the first by name of every type on the graph,
#: and a publisher of another type that was replaced stays on the graph for about 10 s
#: (rosbridge's own ``unregister_timeout``)
STALE_TYPE_S = 12.0
#: rosbridge's typed arrays in CBOR (draft-ietf-cbor-array-tags; rosbridge packs them
#: little-endian): tag -> struct format of one element
CBOR_TYPED_ARRAYS = {
    64: "B", 69: "<H", 70: "<I", 71: "<Q", 72: "b", 77: "<h", 78: "<i", 79: "<q",
    85: "<f", 86: "<d",
}  # fmt: skip


_NO_ROSAPI = object()


def connect_error(url: str) -> DriverError:
    """The one line for a rosbridge that cannot be reached."""
    return DriverError(f"cannot reach rosbridge at {url}", None, "is rosbridge_server running?")


def stamp_s(header: Any) -> float | None:
    """A header's stamp in seconds (ROS 2 ``sec``/``nanosec``, ROS 1 ``secs``/``nsecs``), or
    None when the message is not stamped (zero)."""
    stamp = header.get("stamp") if isinstance(header, dict) else None
    if not isinstance(stamp, dict):
        return None
    sec = stamp.get("sec", stamp.get("secs", 0)) or 0
    nsec = stamp.get("nanosec", stamp.get("nsecs", 0)) or 0
    t = float(sec) + 1e-9 * float(nsec)
    return t if t > 0 else None


def to_stamp(t_s: float) -> dict[str, int]:
    """Seconds -> a ROS 2 ``builtin_interfaces/msg/Time``."""
    sec = math.floor(t_s)
    return {"sec": int(sec), "nanosec": min(int(round((t_s - sec) * 1e9)), 999_999_999)}


def _typed_arrays(value: Any) -> Any:
    """rosbridge's typed arrays (tagged little-endian byte strings) -> lists of numbers,
    through dicts and lists (after decoding: cbor2's tag hook changed its arguments
    between versions)."""
    import cbor2

    if isinstance(value, dict):
        return {k: _typed_arrays(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_typed_arrays(v) for v in value]
    if isinstance(value, cbor2.CBORTag):
        fmt = CBOR_TYPED_ARRAYS.get(value.tag)
        data = value.value
        if fmt is None or not isinstance(data, (bytes, bytearray)):
            return value
        size = struct.calcsize(fmt)
        if len(data) % size:
            raise ValueError(f"CBOR typed array (tag {value.tag}) of {len(data)} bytes")
        return list(struct.unpack(f"<{len(data) // size}{fmt[-1]}", data))
    return value


def decode_cbor(payload: bytes) -> dict[str, Any]:
    """One binary rosbridge frame (``compression: "cbor"``) -> the protocol message, with
    rosbridge's typed arrays as lists and its floats as they were (``-inf``, ``inf``, ``nan``)."""
    import cbor2

    message = _typed_arrays(cbor2.loads(payload))
    if not isinstance(message, dict):
        raise ValueError("a CBOR frame that is not a map")
    return message


def _number(value: Any) -> float:
    """A message float: a JSON number, or ``null`` (rosbridge's inf/NaN) as NaN."""
    if value is None:
        return math.nan
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise TypeError(f"not a number: {value!r}")
    return float(value)


class RangeDecoder:
    """One ``sensor_msgs/msg/Range`` reading -> waiterbt's range for one sensor.

    REP 117: ``-inf`` too close, ``+inf`` nothing seen, ``NaN`` invalid. Finite values outside
    the message's ``[min_range, max_range]`` are discarded (NaN), as the message's definition
    says. The profile's own limits then apply (as in the simulator). ``null`` (rosbridge JSON)
    is "too close" if the last finite reading was in the near half of the span, else "nothing
    seen" (also before any finite reading: taking it as "too close" would hold for ever a
    robot whose sensor sees nothing at the start, as the hallway's forward sensors do).
    """

    def __init__(self, ir: IRConfig):
        self.min_m = ir.min_range_m
        self.max_m = ir.max_range_m
        self.last_m = math.inf

    def __call__(self, msg: dict[str, Any]) -> float:
        raw = msg["range"]
        low = _number(msg.get("min_range", 0.0))
        high = _number(msg.get("max_range", math.inf))
        if raw is None:
            near = self.last_m < 0.5 * (self.min_m + self.max_m)
            return -math.inf if near else math.inf
        r = _number(raw)
        if math.isfinite(r):
            if (math.isfinite(low) and r < low) or (math.isfinite(high) and r > high):
                return math.nan
            self.last_m = r
            return _limits(r, self.min_m, self.max_m)
        return r


def _limits(r: float, min_m: float, max_m: float) -> float:
    if r < min_m:
        return -math.inf
    if r > max_m:
        return math.inf
    return r


@dataclass(frozen=True)
class ScanGeometry:
    """Where the virtual sensors sit and look, and where the lidar sits, in the base frame."""

    sensors: np.ndarray  # (N, 2) each sensor's position on the rim
    bearings: np.ndarray  # (N,) rad
    half_fov: float  # rad
    offset: tuple[float, float]  # the lidar's origin
    yaw: float  # the lidar's mounting yaw, rad
    min_m: float
    max_m: float

    @classmethod
    def of(cls, robot: RobotProfile) -> ScanGeometry:
        b = np.radians(np.asarray(robot.ir.bearings_deg, dtype=float))
        rim = robot.radius_m * np.column_stack([np.cos(b), np.sin(b)])
        return cls(
            sensors=rim,
            bearings=b,
            half_fov=math.radians(robot.ir.fov_deg) / 2,
            offset=robot.ros.scan_offset_m,
            yaw=math.radians(robot.ros.scan_yaw_deg),
            min_m=robot.ir.min_range_m,
            max_m=robot.ir.max_range_m,
        )


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def reduce_scan(msg: dict[str, Any], geo: ScanGeometry) -> tuple[float, ...]:
    """A ``sensor_msgs/msg/LaserScan`` -> one range per virtual sensor.

    Each sensor at its place on the rim sees the scan's points inside its cone (its bearing
    +- half its field of view); its range is the distance from the sensor to the nearest one,
    then the profile's limits (below ``min_range``: ``-inf``, beyond ``max_range``: ``+inf``).
    Rays without a point count by their direction (REP 117): any ``-inf`` ray in the cone
    makes it ``-inf`` (too close); otherwise a ``+inf`` or ``null`` ray (no return) makes an
    empty cone ``+inf``; finite values outside ``[range_min, range_max]`` and ``NaN`` are
    discarded, and a cone with nothing left is ``NaN`` (no data).
    """
    raw = msg["ranges"]
    if not isinstance(raw, list):
        raise TypeError("'ranges' is not a list")
    r = np.array([math.inf if v is None else v for v in raw], dtype=float)
    n = len(r)
    out = [math.nan] * len(geo.bearings)
    if n == 0:
        return tuple(out)
    angles = geo.yaw + _number(msg["angle_min"]) + _number(msg["angle_increment"]) * np.arange(n)
    low, high = _number(msg["range_min"]), _number(msg["range_max"])
    finite = np.isfinite(r)
    valid = finite & (r >= low) & (r <= high)
    c, s = np.cos(angles), np.sin(angles)
    # the direction of each ray, for rays without a point (+-inf)
    ray_in = np.abs(_wrap(angles[None, :] - geo.bearings[:, None])) <= geo.half_fov
    too_close = (ray_in & (r == -np.inf)).any(axis=1)
    no_return = (ray_in & (r == np.inf)).any(axis=1)
    # the points of valid rays, seen from each sensor
    idx = np.flatnonzero(valid)
    px = geo.offset[0] + r[idx] * c[idx]
    py = geo.offset[1] + r[idx] * s[idx]
    dx = px[None, :] - geo.sensors[:, 0:1]
    dy = py[None, :] - geo.sensors[:, 1:2]
    dist = np.hypot(dx, dy)
    # inside the cone: the angle to the bearing is at most half the field of view
    along = dx * np.cos(geo.bearings)[:, None] + dy * np.sin(geo.bearings)[:, None]
    dist = np.where(along >= dist * math.cos(geo.half_fov), dist, np.inf)
    nearest = dist.min(axis=1) if len(idx) else np.full(len(geo.bearings), np.inf)
    for i in range(len(out)):
        if too_close[i]:
            out[i] = -math.inf
        elif math.isfinite(nearest[i]):
            out[i] = _limits(float(nearest[i]), geo.min_m, geo.max_m)
        elif no_return[i]:
            out[i] = math.inf
    return tuple(out)


def _yaw(q: dict[str, Any]) -> float:
    x, y, z, w = (_number(q.get(k, 0.0)) for k in ("x", "y", "z", "w"))
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


@dataclass
class Reading:
    """The newest message of one topic: its stamp (robot clock) and when it came (ours)."""

    stamp: float | None
    received: float


def reading_age(at: Reading | None, offset: float | None, now: float) -> float:
    """How old a reading is (s) by our clock: by its stamp once the clock offset is known
    (``offset``: min(received - stamp)), else by when it came; inf when none came."""
    if at is None:
        return math.inf
    if at.stamp is None or offset is None:
        return now - at.received
    return now - (at.stamp + offset)


def topics_of(cfg: RosConfig, clock: bool = True) -> list[tuple[str, str]]:
    """(topic, message kind) of every topic a profile reads: ``/clock`` first with
    ``use_sim_time`` (unless ``clock`` is False), the odometry, then the scan or the ranges."""
    names = [(CLOCK_TOPIC, CLOCK)] if clock and cfg.use_sim_time else []
    names.append((cfg.odom_topic, ODOMETRY))
    if cfg.source == "scan":
        names.append((cfg.scan_topic, LASER_SCAN))
    else:
        names += [(t, RANGE) for t in cfg.range_topics]
    return names


def readings_of(
    cfg: RosConfig, odom_at: Reading | None, range_at: Sequence[Reading | None]
) -> list[tuple[str, str, Reading | None]]:
    """(topic, message kind, newest reading) of every topic a profile reads (no clock)."""
    readings = [odom_at, *(range_at[:1] if cfg.source == "scan" else range_at)]
    return [(t, k, r) for (t, k), r in zip(topics_of(cfg, clock=False), readings, strict=True)]


def start_frame_observation(
    t: float,
    ranges: Sequence[float],
    odom: tuple[float, float, float, float, float],
    origin: tuple[float, float, float],
) -> Observation:
    """The odometry (x, y, yaw, body vx, vy) in the frame the robot started in (``origin``:
    x, y, yaw there), with ``ranges``, as the runner reads it."""
    x, y, yaw, vx, vy = odom
    x0, y0, yaw0 = origin
    c, s = math.cos(yaw0), math.sin(yaw0)
    dx, dy = x - x0, y - y0
    turn = yaw - yaw0  # the twist is in the body frame
    ct, st = math.cos(turn), math.sin(turn)
    return Observation(
        t=t,
        ranges=tuple(ranges),
        pose=(c * dx + s * dy, -s * dx + c * dy),
        velocity=(ct * vx - st * vy, st * vx + ct * vy),
    )


class RosReadings(Driver):
    """What the rosbridge and the native ROS 2 driver keep of a robot's topics alike, and
    what they make of it: the newest odometry and ranges with their stamps, the robot's clock
    offset, a fault a callback saw; which topics have not spoken yet, whether a reading is
    stale, and the observation in the start frame. ``device`` names the link in errors
    (``rosbridge ws://...``, ``ros2``)."""

    #: track the robot's clock offset from the stamps (off where the stamps are our clock)
    measure_offset = True

    def __init__(self, robot: RobotProfile, device: str):
        self.robot = robot
        self.cfg: RosConfig = robot.ros
        self.device = device
        self.sensors = len(robot.ir.bearings_deg)
        self.max_age_s = self.cfg.max_age_s
        self.fault: DriverError | None = None
        self._async_fault: DriverError | None = None
        self._closed = False
        self._sim_now: float | None = None  # the robot's /clock, with use_sim_time
        self._offset: float | None = None  # min(received - stamp): the clock offset
        self._odom: tuple[float, float, float, float, float] | None = None  # x y yaw vx vy
        self._odom_at: Reading | None = None
        self._origin: tuple[float, float, float] | None = None
        self._ranges = [math.nan] * self.sensors
        self._range_at: list[Reading | None] = [None] * self.sensors
        self._decoders = [RangeDecoder(robot.ir) for _ in range(self.sensors)]
        self._geometry = ScanGeometry.of(robot)
        self._cmd: Any = None
        self._t0 = time.monotonic()
        self._next_tick: float | None = None  # with use_sim_time: the next tick's clock
        self._sim_start: float | None = None
        self.last_command: tuple[float, float] | None = None

    def _now(self) -> float:
        """Our clock, on the robot's time base: the wall (epoch) or the robot's /clock."""
        if self.cfg.use_sim_time:
            return self._sim_now if self._sim_now is not None else 0.0
        return time.time()

    def _missing(self) -> list[str]:
        """The topics (and /clock, on simulated time) no message has come on yet."""
        cfg = self.cfg
        missing = []
        if cfg.use_sim_time and self._sim_now is None:
            missing.append(CLOCK_TOPIC)
        if self._odom_at is None:
            missing.append(cfg.odom_topic)
        if cfg.source == "scan":
            if self._range_at[0] is None:
                missing.append(cfg.scan_topic)
        else:
            missing += [t for t, r in zip(cfg.range_topics, self._range_at) if r is None]
        return missing

    def _set_fault(self, exc: DriverError) -> None:
        """Keep the first fault a callback saw; the tick raises it."""
        if self._async_fault is None:
            self._async_fault = exc

    def _received(self, stamp: float | None, topic: str) -> Reading:
        """A message stamped ``stamp`` (robot clock) came now. Tracks the clock offset, the
        smallest ``received - stamp`` so far (the offset plus the link's fastest delivery):
        one beyond ``clock_tolerance`` either way is a fault, at open or mid-run (a clock
        that jumps)."""
        now = self._now()
        if stamp is not None and self.measure_offset:
            lag = now - stamp
            if self._offset is None or lag < self._offset:
                self._offset = lag
                if abs(lag) > self.cfg.clock_tolerance_s:
                    self._set_fault(self._clock_fault(lag, topic))
        return Reading(stamp, now)

    def _clock_fault(self, offset: float, topic: str) -> DriverError:
        """A robot clock too far from ours: its stamps would say nothing about ages."""
        way = "behind" if offset > 0 else "ahead of"
        hint = (
            "the robot runs on simulated time: set 'use_sim_time: true' in the ros section"
            if offset > 1e6 and not self.cfg.use_sim_time
            else "synchronise the clocks (chrony/NTP) or raise ros.clock_tolerance"
        )
        return DriverError(
            self.device,
            topic,
            f"the robot's clock is {abs(offset):.3f} s {way} ours "
            f"(limit {self.cfg.clock_tolerance_s:g} s): {hint}",
        )

    def _check_fresh(self) -> None:
        """Raise for a fault seen by a callback, or for data older than ``max_age``."""
        if self._async_fault is not None:
            raise self._async_fault
        now = self._now()
        for topic, kind, at in readings_of(self.cfg, self._odom_at, self._range_at):
            age = reading_age(at, self._offset, now)
            if age > self.max_age_s:
                raise DriverError(
                    self.device, topic, f"no {kind} for {age:.2f} s (limit {self.max_age_s:g} s)"
                )

    def _observation(self) -> Observation:
        """The newest readings in the start frame, ``t`` in s since open (on the robot's
        clock with use_sim_time)."""
        assert self._odom is not None and self._origin is not None
        if self.cfg.use_sim_time:
            t = (self._sim_now or 0.0) - (self._sim_start or 0.0)
        else:
            t = time.monotonic() - self._t0
        return start_frame_observation(t, self._ranges, self._odom, self._origin)


class RosDriver(RosReadings):
    """Drives a ROS 2 robot through rosbridge; see the module doc."""

    name = "ros"

    def __init__(self, robot: RobotProfile, ros: Any):
        super().__init__(robot, f"rosbridge {robot.ros.url}")
        self.url = self.cfg.url
        self.ros = ros
        # re-entrant: a callback that holds it may report a fault (``_set_fault`` takes it)
        self._lock = threading.RLock()
        self._clock_moved = threading.Condition(self._lock)
        self._topics: list[Any] = []
        # topic -> (roslibpy topic, kind, handler, in CBOR): for a second subscribe
        self._subs: dict[str, tuple[Any, str, Callable[[dict[str, Any]], None], bool]] = {}
        self._cbor = False  # binary CBOR frames are decoded (the hook is installed)
        self._rosapi = False  # rosapi answered at open
        # topic -> the nodes rosapi lists as its publishers (None: /rosapi/publishers failed)
        self._publishers: dict[str, list[str] | None] = {}
        self._resubscribed: list[str] = []
        #: whether close() saw rosbridge answer after the zero (None: not closed, or no link)
        self.zero_confirmed: bool | None = None

    # --- opening -----------------------------------------------------------------------------
    @classmethod
    def open(cls, robot: RobotProfile, world: Any = None, seed: int = 0) -> RosDriver:
        """Connect to rosbridge, subscribe and wait for the first message of every topic.
        ``world`` and ``seed`` are the simulator's and are ignored here."""
        cfg = robot.ros
        _reachable(cfg.url, cfg.connect_timeout_s)
        ros = _connect(cfg.url, cfg.connect_timeout_s)
        driver = cls(robot, ros)
        try:
            driver._start()
        except BaseException:
            driver.close()
            raise
        return driver

    def _start(self) -> None:
        import roslibpy  # type: ignore[import-untyped]

        cfg = self.cfg
        self.ros.on("close", self._on_close)
        self.ros.factory.on_ready(self._install_hooks)
        self._await_graph()
        self._cmd = roslibpy.Topic(
            self.ros, cfg.cmd_topic, cfg.cmd_type, queue_size=1, reconnect_on_close=False
        )
        self._cmd.advertise()
        if cfg.use_sim_time:
            self._subscribe(CLOCK_TOPIC, CLOCK, self._on_clock)
        self._subscribe(cfg.odom_topic, ODOMETRY, self._on_odom)
        # the ranges in CBOR: its floats keep -inf (too close) apart from +inf (nothing seen)
        if cfg.source == "scan":
            self._subscribe(cfg.scan_topic, LASER_SCAN, self._on_scan, cbor=True)
        else:
            for i, topic in enumerate(cfg.range_topics):
                self._subscribe(topic, RANGE, self._range_handler(i), cbor=True)
        self._wait_first()  # (raises a clock too far from ours, seen in the first stamps)
        if not cfg.use_sim_time:  # (on simulated time a command would start a step early)
            self._publish(0.0, 0.0)
        with self._lock:
            self._t0 = time.monotonic()
            if cfg.use_sim_time:
                self._sim_start = self._next_tick = self._sim_now

    def _expected(self) -> list[tuple[str, str]]:
        """(topic, type) of the command and of every reading, as the profile has them."""
        cfg = self.cfg
        return [(cfg.cmd_topic, cfg.cmd_type), *topics_of(cfg, clock=False)]

    def _await_graph(self) -> None:
        """Before the command is advertised and anything subscribed: wait (up to
        ``connect_timeout``) until ``rosapi`` lists every reading's topic with publishers,
        and every topic with the profile's type.

        Why: rosbridge chooses a subscription's QoS from the publishers *it* has discovered
        when the ``subscribe`` comes (reliable when it knows none), and a reliable
        subscription never hears a best-effort publisher (a sensor's usual QoS); and
        ``rosapi`` lists one type per topic (the first by name of every type on the graph),
        so a publisher of another type that was just replaced shows for about 10 s: a
        reading listed with another type is watched up to :data:`STALE_TYPE_S` before it is a
        fault, the command topic up to ``connect_timeout`` (a wrong ``cmd_type`` must stop
        the run soon). The real rosbridge_server answers a wrong type with no ``status``:
        this check is what finds it. Without rosapi nothing is waited for (the fields of the
        messages are checked instead)."""
        cfg = self.cfg
        start = time.monotonic()
        readings = [t for t, _ in topics_of(cfg, clock=False)]
        while True:
            listed = _listed_topics(self.ros, None)
            if listed is None:  # no rosapi
                return
            self._rosapi = True
            now = time.monotonic() - start
            wrong = [(t, k, listed[t]) for t, k in self._expected() if listed.get(t, k) != k]
            unlisted = [t for t in readings if t not in listed]
            for topic in readings:
                # (asked until it lists some; not again once it failed to answer: None)
                if topic in listed and self._publishers.get(topic, []) == []:
                    self._publishers[topic] = _publishers_of(self.ros, topic)
            silent = [t for t in readings if t in listed and self._publishers.get(t) == []]
            for topic, kind, have in wrong:
                limit = cfg.connect_timeout_s if topic == cfg.cmd_topic else STALE_TYPE_S
                if now > limit:
                    raise DriverError(
                        f"rosbridge {self.url}",
                        topic,
                        f"rosapi lists it as {have}, not {kind} (for {limit:g} s; rosapi shows "
                        f"one type per topic: if a {have} publisher was replaced just now, "
                        "it can stay on the graph about 10 s, run again)",
                    )
            if not wrong and not unlisted and not silent:
                return
            # (a wrong type is waited for to its own limit)
            if now > cfg.connect_timeout_s and (unlisted or silent) and not wrong:
                raise DriverError(
                    f"rosbridge {self.url}",
                    ", ".join(unlisted + silent),
                    f"no publisher on the graph (rosapi lists none after "
                    f"{cfg.connect_timeout_s:g} s): is the robot's driver running?",
                )
            time.sleep(0.1)

    def _subscribe(
        self,
        topic: str,
        kind: str,
        handler: Callable[[dict[str, Any]], None],
        cbor: bool = False,
    ) -> None:
        import roslibpy

        # queue_length 0: rosbridge sends each message as it comes, queueing none
        sub = roslibpy.Topic(self.ros, topic, kind, queue_length=0, reconnect_on_close=False)
        if cbor and self._cbor:
            sub.compression = "cbor"  # (roslibpy's own check knows only png and none)
        sub.subscribe(self._guard(topic, kind, handler))
        self._topics.append(sub)
        self._subs[topic] = (sub, kind, handler, cbor)

    def _resubscribe(self, topic: str) -> None:
        """Subscribe ``topic`` once more: rosbridge drops its subscriber when the last client
        unsubscribes, and makes a new one, with the QoS of the publishers it knows now."""
        sub, kind, handler, cbor = self._subs[topic]
        with contextlib.suppress(Exception):
            sub.unsubscribe()
        self._topics.remove(sub)
        self._subscribe(topic, kind, handler, cbor)
        self._resubscribed.append(topic)

    def _topic_names(self) -> list[str]:
        cfg = self.cfg
        names = [cfg.odom_topic]
        names += [cfg.scan_topic] if cfg.source == "scan" else list(cfg.range_topics)
        return ([CLOCK_TOPIC] if cfg.use_sim_time else []) + names

    def _wait_first(self) -> None:
        """Until every topic has spoken once; a topic still silent after half the wait is
        subscribed once more (:meth:`_resubscribe`). A DriverError names those that did not,
        with what rosapi says of their publishers."""
        wait_s = max(FIRST_MESSAGE_TIMEOUT_S, 5 * self.max_age_s)
        start = time.monotonic()
        again = False
        while True:
            with self._lock:
                if self._async_fault is not None:
                    raise self._async_fault
                missing = self._missing()
            if not missing:
                return
            elapsed = time.monotonic() - start
            if not again and elapsed > wait_s / 2:
                again = True
                for topic in missing:
                    if topic in self._subs:
                        self._resubscribe(topic)
            if elapsed > wait_s:
                raise DriverError(
                    f"rosbridge {self.url}", ", ".join(missing), self._silence(wait_s, missing)
                )
            time.sleep(0.01)

    def _silence(self, wait_s: float, missing: list[str]) -> str:
        """Why no message came, as far as rosapi can tell."""
        if not self._rosapi:
            return (
                f"no message within {wait_s:g} s, and no rosapi to ask whether it is "
                "published (try: waiterbt probe ros --robot FILE)"
            )
        published = [t for t in missing if self._publishers.get(t)]
        if self._publishers and all(self._publishers.get(t) is None for t in missing):
            return (
                f"no message within {wait_s:g} s (subscribed twice; rosapi could not say "
                "who publishes it)"
            )
        if len(published) == len(missing):
            return (
                f"no message within {wait_s:g} s though rosapi lists publishers of it "
                "(subscribed twice): rosbridge subscribes with the QoS of the publishers it "
                "has discovered, and a reliable subscription never hears a best-effort "
                "publisher; restart rosbridge_server, or check 'ros2 topic info -v'"
            )
        return f"no message within {wait_s:g} s and no publisher of it on the graph (rosapi)"

    def _received(self, stamp: float | None, topic: str) -> Reading:
        """As :meth:`RosReadings._received`; but with ``use_sim_time``, a stamped message that
        comes before the first ``/clock`` (rosbridge keeps no order between topics) is taken
        as received at its stamp, the simulation's clock, instead of at 0."""
        if self.cfg.use_sim_time and self._sim_now is None and stamp is not None:
            return Reading(stamp, stamp)
        return super()._received(stamp, topic)

    # --- callbacks (rosbridge's thread) ------------------------------------------------------
    def _guard(
        self, topic: str, kind: str, handler: Callable[[dict[str, Any]], None]
    ) -> Callable[[dict[str, Any]], None]:
        def on_message(msg: dict[str, Any]) -> None:
            try:
                handler(msg)
            except (KeyError, TypeError, ValueError, AttributeError) as exc:
                self._set_fault(
                    DriverError(
                        f"rosbridge {self.url}",
                        topic,
                        f"a message that is not a {kind} ({type(exc).__name__}: {exc})",
                    )
                )

        return on_message

    def _stamped(self, msg: dict[str, Any], topic: str) -> Reading:
        """When the message was measured and received (:meth:`_received`). Lock held."""
        return self._received(stamp_s(msg.get("header")), topic)

    def _on_odom(self, msg: dict[str, Any]) -> None:
        pose = msg["pose"]["pose"]
        x = _number(pose["position"]["x"])
        y = _number(pose["position"]["y"])
        yaw = _yaw(pose["orientation"])
        twist = msg["twist"]["twist"]["linear"]
        vx, vy = _number(twist["x"]), _number(twist["y"])
        with self._lock:
            self._odom_at = self._stamped(msg, self.cfg.odom_topic)
            self._odom = (x, y, yaw, vx, vy)
            if self._origin is None:
                self._origin = (x, y, yaw)

    def _range_handler(self, i: int) -> Callable[[dict[str, Any]], None]:
        decode = self._decoders[i]
        topic = self.cfg.range_topics[i]

        def on_range(msg: dict[str, Any]) -> None:
            r = decode(msg)
            with self._lock:
                self._range_at[i] = self._stamped(msg, topic)
                self._ranges[i] = r

        return on_range

    def _on_scan(self, msg: dict[str, Any]) -> None:
        ranges = reduce_scan(msg, self._geometry)
        with self._lock:
            at = self._stamped(msg, self.cfg.scan_topic)
            self._range_at = [at] * self.sensors
            self._ranges = list(ranges)

    def _on_clock(self, msg: dict[str, Any]) -> None:
        clock = msg["clock"]
        t = _number(clock["sec"]) + 1e-9 * _number(clock["nanosec"])
        with self._clock_moved:
            self._sim_now = t
            self._clock_moved.notify_all()

    def _on_close(self, *args: Any) -> None:
        if not self._closed:
            self._set_fault(DriverError(f"rosbridge {self.url}", None, "lost the connection"))

    def _install_hooks(self, proto: Any) -> Any:
        """Hooks roslibpy lacks, on its protocol object: a handler for rosbridge's ``status``
        op (it logs "no handler"; the real rosbridge_server sends none, a wrong type is found
        from rosapi instead), and binary CBOR frames (:func:`install_cbor`)."""
        handlers = getattr(proto, "_message_handlers", None)
        if not isinstance(handlers, dict):
            return proto
        handlers["status"] = self._on_status

        def unreadable(exc: Exception) -> None:
            self._set_fault(
                DriverError(
                    f"rosbridge {self.url}",
                    None,
                    f"a frame that cannot be read ({type(exc).__name__}: {exc})",
                )
            )

        self._cbor = install_cbor(proto, unreadable)
        return proto

    def _on_status(self, message: dict[str, Any]) -> None:
        """rosbridge reports a refused subscribe or publish (a wrong type) with an error."""
        if message.get("level") != "error":
            return
        text = str(message.get("msg", ""))
        ident = str(message.get("id", ""))
        topics = [t for t in (self.cfg.cmd_topic, *self._topic_names()) if t in ident + text]
        self._set_fault(
            DriverError(
                f"rosbridge {self.url}", topics[0] if topics else None, f"rosbridge says: {text}"
            )
        )

    def _set_fault(self, exc: DriverError) -> None:
        with self._clock_moved:
            super()._set_fault(exc)
            self._clock_moved.notify_all()

    # --- the tick ----------------------------------------------------------------------------
    def read(self) -> Observation:
        """The newest ranges (m), odometry pose (m) and velocity (m/s) in the start frame,
        ``t`` in s since open. DriverError (after commanding zero) on stale data or a fault."""
        self._raise_if_failed()
        try:
            return self._observe()
        except DriverError as exc:
            self._fail(exc)

    def _observe(self) -> Observation:
        with self._lock:
            self._check_fresh()
            return self._observation()

    def command(self, vx: float, vy: float) -> None:
        """Publish the body velocity (m/s) -- only while every reading is fresh."""
        self._raise_if_failed()
        if not (math.isfinite(vx) and math.isfinite(vy)):
            self._fail(DriverError(f"rosbridge {self.url}", None, f"command ({vx}, {vy})"))
        try:
            with self._lock:
                self._check_fresh()
        except DriverError as exc:
            self._fail(exc)
        self._publish(vx, vy)

    def advance(self, dt_s: float) -> None:
        """With ``use_sim_time``: wait until the robot's clock reaches the next tick. On the
        wall clock: nothing (the runner waits)."""
        if not self.cfg.use_sim_time or self._closed:
            return
        self._raise_if_failed()
        wait_s = max(FIRST_MESSAGE_TIMEOUT_S, 5 * self.max_age_s)
        with self._clock_moved:
            self._next_tick = (self._next_tick or 0.0) + dt_s
            target = self._next_tick - 1e-6  # stamps are whole nanoseconds
            ok = self._clock_moved.wait_for(
                lambda: self._async_fault is not None or (self._sim_now or 0.0) >= target,
                timeout=wait_s,
            )
        if not ok:
            self._fail(
                DriverError(
                    f"rosbridge {self.url}", CLOCK_TOPIC, f"the clock stood for {wait_s:g} s"
                )
            )

    def stop(self) -> None:
        """Publish zero if the link is up. Never raises."""
        with contextlib.suppress(Exception):
            self._publish(0.0, 0.0)

    def close(self) -> None:
        """Zero, confirmed; then unadvertise, unsubscribe, disconnect. Safe to call twice.

        rosbridge drops what a client sent and it has not yet handled when the client
        closes (the zero among it, most of the time), and handles the rest in order: so
        the zero is followed by a service call, whose answer (any answer) says the zero
        was handled, before the link goes. The base's own command timeout covers a link that
        is already gone."""
        if self._closed:
            return
        self._closed = True
        with contextlib.suppress(Exception):
            self._publish(0.0, 0.0)
        with contextlib.suppress(Exception):
            if self._cmd is not None and self.ros.is_connected:
                self.zero_confirmed = _round_trip(self.ros, CONFIRM_TIMEOUT_S)
        with contextlib.suppress(Exception):
            if self._cmd is not None and self.ros.is_connected:
                self._cmd.unadvertise()
        for sub in self._topics:
            with contextlib.suppress(Exception):
                if self.ros.is_connected:
                    sub.unsubscribe()
        with contextlib.suppress(Exception):
            self.ros.close()

    def _publish(self, vx: float, vy: float) -> None:
        if self._cmd is None or not self.ros.is_connected:
            return
        import roslibpy

        twist: dict[str, Any] = {
            "linear": {"x": float(vx), "y": float(vy), "z": 0.0},
            "angular": {"x": 0.0, "y": 0.0, "z": 0.0},
        }
        if self.cfg.cmd_type.endswith("TwistStamped"):
            with self._lock:
                now = self._now()
            msg: dict[str, Any] = {
                "header": {"stamp": to_stamp(now), "frame_id": self.cfg.frame_id},
                "twist": twist,
            }
        else:
            msg = twist
        self._cmd.publish(roslibpy.Message(msg))
        self.last_command = (float(vx), float(vy))


def install_cbor(proto: Any, unreadable: Callable[[Exception], None]) -> bool:
    """Let roslibpy's protocol object take binary frames, which it refuses: rosbridge's
    ``compression: "cbor"`` answers, decoded with cbor2 (:func:`decode_cbor`) and handed to
    roslibpy's own handlers (text frames go on as before). ``unreadable`` gets what a frame
    that cannot be read raised. False when it cannot be installed (then ask for JSON)."""
    handlers = getattr(proto, "_message_handlers", None)
    text_frame = getattr(proto, "on_message", None)
    if not isinstance(handlers, dict) or text_frame is None:
        return False
    try:
        import cbor2  # noqa: F401 - the ros extra's (roslibpy's autobahn needs it too)
        import roslibpy
    except ImportError:  # pragma: no cover - then the ranges come as JSON
        return False

    def on_frame(payload: bytes, is_binary: bool) -> None:
        try:
            if not is_binary:
                text_frame(payload)
                return
            message = decode_cbor(payload)
            handler = handlers.get(message.get("op"))
            if handler is not None:
                handler(roslibpy.Message(message))
        except Exception as exc:  # noqa: BLE001 - a frame that cannot be read is a fault
            unreadable(exc)

    proto.onMessage = on_frame
    return True


def _reachable(url: str, timeout_s: float) -> None:
    """A quick TCP check, so a refused or unroutable rosbridge fails at once and clearly."""
    parsed = urlparse(url)
    port = parsed.port or (443 if parsed.scheme == "wss" else 80)
    try:
        with socket.create_connection((parsed.hostname or "localhost", port), timeout=timeout_s):
            pass
    except OSError as exc:
        raise connect_error(url) from exc


def _connect(url: str, timeout_s: float) -> Any:
    """An open roslibpy connection (asyncio transport) that does not reconnect by itself."""
    try:
        import roslibpy
    except ImportError as exc:  # pragma: no cover - the extra is missing
        raise DriverError("ros", None, "needs roslibpy: pip install 'waiterbt[ros]'") from exc
    # roslibpy logs a dropped link with tracebacks; here a fault is one DriverError line
    logger = logging.getLogger("roslibpy")
    if not any(isinstance(h, logging.NullHandler) for h in logger.handlers):
        logger.addHandler(logging.NullHandler())
    logger.propagate = False
    try:
        ros = roslibpy.Ros(url, transport="asyncio")
    except TypeError:  # roslibpy before 2.1: the Twisted transport
        ros = roslibpy.Ros(url)
    try:
        ros.run(timeout=timeout_s)
    except Exception as exc:
        with contextlib.suppress(Exception):
            ros.close()
        raise connect_error(url) from exc
    # a lost link is a fault: never reconnect behind the runner's back
    ros.factory.maxRetries = 0
    return ros


@dataclass
class TopicReport:
    """What ``waiterbt probe ros`` found on one configured topic."""

    topic: str
    expected: str
    listed: str | None  # the type rosapi lists, None when not listed (or no rosapi)
    messages: int = 0
    rate_hz: float = 0.0
    error: str | None = None  # a status error or a message without the type's fields

    @property
    def ok(self) -> bool:
        return self.messages > 0 and self.error is None


def probe_topics(
    robot: RobotProfile, seconds: float, show: Callable[[str], None]
) -> list[TopicReport]:
    """Listen to every configured topic for ``seconds``; ``show`` gets a live line of ranges
    and odometry about twice a second. Sends nothing. DriverError if rosbridge is unreachable."""
    import roslibpy

    cfg = robot.ros
    _reachable(cfg.url, cfg.connect_timeout_s)
    ros = _connect(cfg.url, cfg.connect_timeout_s)
    try:
        listed = _listed_topics(ros)
        reports = {t: TopicReport(t, kind, listed.get(t)) for t, kind in topics_of(cfg)}
        cmd = TopicReport(cfg.cmd_topic, cfg.cmd_type, listed.get(cfg.cmd_topic))
        latest: dict[str, Any] = {"pose": None, "ranges": [math.nan] * len(robot.ir.bearings_deg)}
        decoders = [RangeDecoder(robot.ir) for _ in robot.ir.bearings_deg]
        geometry = ScanGeometry.of(robot)
        lock = threading.Lock()

        def status(message: dict[str, Any]) -> None:
            text = str(message.get("msg", ""))
            for t, report in reports.items():
                if t in str(message.get("id", "")) + text:
                    report.error = f"rosbridge says: {text}"

        def handler(topic: str, kind: str) -> Callable[[dict[str, Any]], None]:
            def on_message(msg: dict[str, Any]) -> None:
                report = reports[topic]
                with lock:
                    report.messages += 1
                    try:
                        if kind == ODOMETRY:
                            p = msg["pose"]["pose"]["position"]
                            latest["pose"] = (_number(p["x"]), _number(p["y"]))
                        elif kind == LASER_SCAN:
                            latest["ranges"] = list(reduce_scan(msg, geometry))
                        elif kind == RANGE:
                            i = list(cfg.range_topics).index(topic)
                            latest["ranges"][i] = decoders[i](msg)
                    except (KeyError, TypeError, ValueError) as exc:
                        report.error = f"not a {kind} ({type(exc).__name__}: {exc})"

            return on_message

        cbor = {"ok": False}

        def unreadable(exc: Exception) -> None:
            for report in reports.values():
                if report.expected in (RANGE, LASER_SCAN):
                    report.error = f"a frame that cannot be read ({type(exc).__name__}: {exc})"

        def install(proto: Any) -> Any:
            if isinstance(getattr(proto, "_message_handlers", None), dict):
                proto._message_handlers["status"] = status
            cbor["ok"] = install_cbor(proto, unreadable)
            return proto

        ros.factory.on_ready(install)
        subs = []
        for topic, kind in topics_of(cfg):
            sub = roslibpy.Topic(ros, topic, kind, queue_length=0, reconnect_on_close=False)
            if cbor["ok"] and kind in (RANGE, LASER_SCAN):
                sub.compression = "cbor"  # -inf stays -inf (as in the driver)
            sub.subscribe(handler(topic, kind))
            subs.append(sub)
        start = time.monotonic()
        while (elapsed := time.monotonic() - start) < seconds:
            time.sleep(min(0.5, max(0.0, seconds - elapsed)))
            with lock:
                pose, ranges = latest["pose"], list(latest["ranges"])
            where = "odometry -" if pose is None else f"odometry ({pose[0]:.3f}, {pose[1]:.3f})"
            show(
                f"{time.monotonic() - start:5.1f} s  {where}  ranges "
                + " ".join(f"{_fmt(r):>6}" for r in ranges)
            )
        for sub in subs:
            with contextlib.suppress(Exception):
                sub.unsubscribe()
        elapsed = time.monotonic() - start
        for report in reports.values():
            report.rate_hz = report.messages / elapsed if elapsed > 0 else 0.0
        return [cmd, *reports.values()]
    finally:
        with contextlib.suppress(Exception):
            ros.close()


def _listed_topics(ros: Any, unanswered: Any = _NO_ROSAPI) -> Any:
    """Topic -> type from rosapi (``/rosapi/topics``), or ``unanswered`` (``{}`` unless told)
    when rosapi does not answer."""
    import roslibpy

    service = roslibpy.Service(ros, "/rosapi/topics", "rosapi_msgs/srv/Topics")
    try:
        values = service.call(roslibpy.ServiceRequest({}), timeout=2.0)
        return dict(zip(values["topics"], values["types"]))
    except Exception:
        return {} if unanswered is _NO_ROSAPI else unanswered


def _publishers_of(ros: Any, topic: str) -> list[str] | None:
    """The nodes rosapi lists as publishing ``topic`` (``/rosapi/publishers``), or None when
    it does not answer (then nobody can tell: not waited for)."""
    import roslibpy

    service = roslibpy.Service(ros, "/rosapi/publishers", "rosapi_msgs/srv/Publishers")
    try:
        values = service.call(roslibpy.ServiceRequest({"topic": topic}), timeout=2.0)
        return [str(p) for p in values["publishers"]]
    except Exception:
        return None


def _round_trip(ros: Any, timeout_s: float) -> bool:
    """Call :data:`CONFIRM_SERVICE` and wait for its answer: True once rosbridge answered
    (a result or an error: either comes only after every message sent before it was
    handled), False after ``timeout_s``."""
    import roslibpy

    answered = threading.Event()
    service = roslibpy.Service(ros, CONFIRM_SERVICE, "rosapi_msgs/srv/GetTime")
    service.call(
        roslibpy.ServiceRequest({}),
        callback=lambda *_: answered.set(),
        errback=lambda *_: answered.set(),
    )
    return answered.wait(timeout_s)


def _fmt(value: float) -> str:
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return f"{value:.3f}"


def nudge(
    robot: RobotProfile,
    distance_m: float = 0.05,
    speed_m_s: float = 0.02,
    opener: Callable[[RobotProfile], Any] | None = None,
) -> tuple[float, float]:
    """The probe's spin test: drive ``distance_m`` forward at ``speed_m_s`` through the driver
    (every safety check on; ``opener`` opens another one than this, e.g. ``--driver ros2``'s),
    stop, and return how far the odometry says it moved."""
    driver = (opener or RosDriver.open)(robot)
    try:
        dt = 0.05
        start = driver.read().pose
        for _ in range(round(distance_m / speed_m_s / dt)):
            t = time.monotonic()
            driver.read()
            driver.command(speed_m_s, 0.0)
            driver.advance(dt)
            if not driver.cfg.use_sim_time:
                time.sleep(max(0.0, t + dt - time.monotonic()))
        for _ in range(round(0.5 / dt)):  # stand still, and let the base settle
            driver.command(0.0, 0.0)
            driver.advance(dt)
            if not driver.cfg.use_sim_time:
                time.sleep(dt)
        end = driver.read().pose
        return end[0] - start[0], end[1] - start[1]
    finally:
        driver.close()
