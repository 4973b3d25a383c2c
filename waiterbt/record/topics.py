"""A run as ROS 2 topics: what ``--record`` writes to MCAP and ``--live`` serves.

:class:`RosTopics` turns the runner's ticks into CDR-encoded ROS 2 messages and hands them
to a :class:`Sink` (the MCAP file, the Foxglove server). The topics (``docs/recording.md``):

=========================  ===================================  ============================
topic                      type                                 when
=========================  ===================================  ============================
``/cmd_vel``               ``geometry_msgs/msg/Twist``          every tick
``/odom``                  ``nav_msgs/msg/Odometry``            every tick (odom->base_link)
``/tf``                    ``tf2_msgs/msg/TFMessage``           every tick (+ map->odom, sim)
``/tf_static``             ``tf2_msgs/msg/TFMessage``           once: base_link->ir_0..ir_7
``/ir/range_0`` .. ``_7``  ``sensor_msgs/msg/Range``            each new IR frame
``/behavior_tree_log``     ``nav2_msgs/msg/BehaviorTreeLog``    ticks with status changes
``/behavior_tree``         ``std_msgs/msg/String``              once: the tree as XML
``/waiterbt/events``       ``std_msgs/msg/String``              each event
``/ground_truth/odom``     ``nav_msgs/msg/Odometry``            every tick (sim; map frame)
``/glass/slosh``           ``std_msgs/msg/Float64``             every tick (sim)
``/world``                 ``visualization_msgs/msg/MarkerArray``  the room each second, the
                                                                guests at 10 Hz (sim)
=========================  ===================================  ============================

Frames: ``map`` is the world file's frame, ``odom`` the start frame (the trace's frame: the
robot starts at its origin), ``base_link`` the robot (it never turns: the base is
omnidirectional and holds its heading), ``ir_<i>`` sensor ``i`` on the rim at its bearing,
its x axis along the beam. Ranges follow REP 117: ``-inf`` too close to measure, ``+inf``
nothing within range, NaN no reading. Times are ``epoch_ns`` plus the mission time.

``distro`` (``humble`` or ``jazzy``, :data:`~waiterbt.record.ros2msg.DISTROS`) picks the
definitions the messages are encoded by: Humble's ``Range`` has no ``variance`` and its
``BehaviorTreeStatusChange`` no ``uid`` (:mod:`waiterbt.record.ros2msg`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from waiterbt.drivers.simulated import Guests
from waiterbt.record.ros2msg import DEFAULT_DISTRO, CdrWriter, Layout, definitions
from waiterbt.record.tree_xml import tree_xml
from waiterbt.runtime.records import TickRecord
from waiterbt.runtime.transitions import Transition, tree_nodes

if TYPE_CHECKING:
    from waiterbt.runtime.view import RunView
    from waiterbt.world.model import World

#: the guests' markers are refreshed at this rate (Hz), the room's once a second
GUESTS_HZ = 10.0
ROOM_PERIOD_S = 1.0

Color = tuple[float, float, float, float]
_ZEROS36 = (0.0,) * 36
_WALL: Color = (0.55, 0.55, 0.55, 1.0)
_BLACK: Color = (0.12, 0.12, 0.12, 1.0)
_TABLE: Color = (0.82, 0.71, 0.55, 1.0)
_GUEST: Color = (0.89, 0.47, 0.76, 0.8)
_GOAL: Color = (1.0, 0.84, 0.0, 1.0)
_KEEP_OUT: Color = (0.9, 0.1, 0.1, 0.35)
_ROBOT: Color = (0.12, 0.47, 0.71, 0.6)
_CUBE, _SPHERE, _CYLINDER, _SPHERE_LIST = 1, 2, 3, 7


class Sink(Protocol):
    """Where the messages go: a channel per topic, then messages on it."""

    def channel(self, topic: str, type_name: str) -> int:
        """Register ``topic`` of ROS 2 type ``type_name`` (``pkg/msg/Type``); its id."""
        ...

    def message(self, channel: int, log_time_ns: int, data: bytes) -> None:
        """One CDR-encoded message."""
        ...

    def group(self, messages: Sequence[tuple[int, Layout]]) -> Callable[..., None]:
        """``write(t_ns, sec, nsec, *values)``: the fixed-shape ``messages`` (channel, layout)
        of one time at once, their values in turn (see :func:`split_group`)."""
        ...


def split_group(
    messages: Sequence[tuple[int, Layout]], message: Callable[[int, int, bytes], None]
) -> Callable[..., None]:
    """A group written message by message with ``message(channel, t_ns, data)``."""
    parts = []
    at = 0
    for channel, layout in messages:
        parts.append((channel, layout.compile(), layout.stamped, at, at + layout.positional))
        at += layout.positional

    def write(t_ns: int, sec: int, nsec: int, *values: Any) -> None:
        for channel, encode, stamped, a, b in parts:
            data = encode(sec, nsec, *values[a:b]) if stamped else encode(*values[a:b])
            message(channel, t_ns, data)

    return write


def _odometry(frame: str, child: str) -> Layout:
    """A planar Odometry (values ``x, y, vx, vy``), identity orientation."""
    layout = Layout().header(frame).string(child).var("dd").const("d", 0.0)
    layout.const("dddd", 0.0, 0.0, 0.0, 1.0).const("d" * 36, *_ZEROS36)
    return layout.var("dd").const("dddd", 0.0, 0.0, 0.0, 0.0).const("d" * 36, *_ZEROS36)


def _transforms(pairs: Sequence[tuple[str, str]]) -> Layout:
    """A TFMessage of translations (values ``x, y`` per (parent, child))."""
    layout = Layout().count(len(pairs))
    for parent, child in pairs:
        layout.header(parent).string(child).var("dd").const("d", 0.0)
        layout.const("dddd", 0.0, 0.0, 0.0, 1.0)
    return layout


def _quaternion(yaw: float) -> tuple[float, float, float, float]:
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def _marker(
    w: CdrWriter,
    frame: str,
    ns: str,
    marker_id: int,
    kind: int,
    position: tuple[float, float, float],
    scale: tuple[float, float, float],
    color: Color,
    yaw: float = 0.0,
    points: Sequence[tuple[float, float, float]] = (),
    frame_locked: bool = False,
) -> None:
    """One ``visualization_msgs/Marker`` (action ADD, forever), stamp 0: the latest tf."""
    w.header(0, frame).string(ns).i32(marker_id).i32(kind).i32(0)
    w.f64(*position, *_quaternion(yaw)).f64(*scale)
    for c in color:
        w.f32(c)
    w.i32(0).u32(0).boolean(frame_locked).points(points).u32(0)  # lifetime, points, colors
    w.string("").header(0, "").string("").u32(0)  # texture_resource, texture
    w.u32(0).string("").string("").string("").u32(0).boolean(False)  # uv ... mesh


def room_markers(world: World | None, zones: Sequence[tuple[float, ...]], robot_r: float) -> bytes:
    """The room as a MarkerArray in ``map``: walls, boxes, tables, goals, keep-out zones
    (given in the odom frame), and the robot's disc locked to ``base_link``."""
    from waiterbt.world.shapes import Box, Table

    items: list[tuple] = []
    if world is not None:
        for wall, ((x0, y0), (x1, y1)) in [(w, e) for w in world.walls() for e in w.segments()]:
            length = math.hypot(x1 - x0, y1 - y0)
            color = _BLACK if wall.black else _WALL
            mid = ((x0 + x1) / 2, (y0 + y1) / 2, 0.25)
            yaw = math.atan2(y1 - y0, x1 - x0)
            items.append(("walls", _CUBE, mid, (length, 0.05, 0.5), color, yaw))
        for obj in world.objects:
            color = _BLACK if obj.black else _WALL
            if isinstance(obj, Box):
                size = (obj.size[0], obj.size[1], 0.8)
                at = (obj.center[0], obj.center[1], 0.4)
                items.append(("boxes", _CUBE, at, size, color, math.radians(obj.angle_deg)))
            elif isinstance(obj, Table):
                at = (obj.center[0], obj.center[1], 0.375)
                d = 2 * obj.radius
                shade = _BLACK if obj.black else _TABLE
                items.append(("tables", _CYLINDER, at, (d, d, 0.75), shade, 0.0))
        for gx, gy in world.goals:
            items.append(("goals", _SPHERE, (gx, gy, 0.05), (0.15, 0.15, 0.15), _GOAL, 0.0))
    ox, oy = world.start if world is not None else (0.0, 0.0)
    for x0, y0, x1, y1 in zones:
        at = ((x0 + x1) / 2 + ox, (y0 + y1) / 2 + oy, 0.01)
        items.append(("keep_out", _CUBE, at, (x1 - x0, y1 - y0, 0.02), _KEEP_OUT, 0.0))
    w = CdrWriter().u32(len(items) + 1)
    for i, (ns, kind, at, size, color, yaw) in enumerate(items):
        _marker(w, "map", ns, i, kind, at, size, color, yaw)
    d = 2 * robot_r
    disc = (d, d, 0.3)
    _marker(w, "base_link", "robot", 0, _CYLINDER, (0, 0, 0.15), disc, _ROBOT, frame_locked=True)
    return w.bytes()


def _guest_layout(groups: Sequence[tuple[float, int]], origin: tuple[float, float]) -> Layout:
    """The guests' MarkerArray, values ``sec, nsec, points, ...``: one SPHERE_LIST per guest
    radius, its points (the bytes of an (n, 3) float64 array) in the start frame (the
    marker's pose is the start's place in the map)."""
    layout = Layout().count(len(groups))
    for i, (radius, n) in enumerate(groups):
        d = 2 * radius
        layout.time().string("map").string("guests").const("iii", i, _SPHERE_LIST, 0)
        layout.const("ddddddd", *origin, 0.0, 0.0, 0.0, 0.0, 1.0).const("ddd", d, d, d)
        layout.const("ffff", *_GUEST).const("iI", 0, 0).const("?", False).count(n)
        layout.blob(24 * n)
        layout.count(0).string("").const("iI", 0, 0).string("").string("").count(0)
        layout.count(0).string("").string("").string("").count(0).const("?", False)
    return layout


def behavior_tree_log(
    t_ns: int,
    transitions: Sequence[Transition],
    names: dict[int, str],
    distro: str = DEFAULT_DISTRO,
) -> bytes:
    """One ``nav2_msgs/msg/BehaviorTreeLog`` (CDR), stamped ``t_ns``: each transition's node
    name (``names[uid]``), uid (Jazzy; Humble's message has none), previous and current
    status, as Nav2's ``bt_navigator`` publishes them."""
    with_uid = "uint16 uid" in definitions(distro)["nav2_msgs/msg/BehaviorTreeStatusChange"]
    changes = status_changes(transitions, names)
    w = CdrWriter().time(t_ns).u32(len(changes))
    for name, uid, previous, current in changes:
        w.time(t_ns).string(name)
        if with_uid:
            w.u16(uid)
        w.string(previous).string(current)
    return w.bytes()


def status_changes(
    transitions: Sequence[Transition], names: dict[int, str]
) -> list[tuple[str, int, str, str]]:
    """A ``BehaviorTreeLog``'s ``event_log``: (node name, uid, previous, current status)."""
    return [(names[tr.uid], tr.uid, tr.previous, tr.status) for tr in transitions]


def behavior_tree_log_json(
    t_ns: int, transitions: Sequence[Transition], names: dict[int, str]
) -> bytes:
    """The same message as :func:`behavior_tree_log` (Jazzy's fields, by their names) as JSON
    in a ``std_msgs/msg/String`` (CDR), for a graph without ``nav2_msgs``."""
    sec, nanosec = divmod(t_ns, 1_000_000_000)
    stamp = {"sec": sec, "nanosec": nanosec}
    log = {
        "timestamp": stamp,
        "event_log": [
            {
                "timestamp": stamp,
                "node_name": name,
                "uid": uid,
                "previous_status": previous,
                "current_status": current,
            }
            for name, uid, previous, current in status_changes(transitions, names)
        ],
    }
    return CdrWriter().string(json.dumps(log, separators=(",", ":"))).bytes()


class RosTopics:
    """Writes a run to a :class:`Sink` as the topics of the module docstring, with the
    message definitions of ROS 2 ``distro``."""

    def __init__(self, sink: Sink, epoch_ns: int = 0, distro: str = DEFAULT_DISTRO):
        self.sink = sink
        self.epoch_ns = epoch_ns
        self.distro = distro
        self.range_variance = "variance" in definitions(distro)["sensor_msgs/msg/Range"]
        self.sim = False
        self._last_ranges: object = None
        self._last_truth: tuple[float, float] | None = None
        self._last_t_ns = epoch_ns
        self._ticks = 0

    def _ch(self, topic: str, type_name: str) -> int:
        return self.sink.channel(topic, type_name)

    def open(self, run: RunView) -> None:
        """Register the channels; write the static transforms, the tree and the room."""
        robot, ir = run.robot, run.robot.ir
        sim = run.sim
        self.sim = sim is not None
        self.dt = run.dt
        world = run.world if self.sim else None
        self.origin = world.start if world is not None else (0.0, 0.0)
        self.c_cmd = self._ch("/cmd_vel", "geometry_msgs/msg/Twist")
        self.c_odom = self._ch("/odom", "nav_msgs/msg/Odometry")
        self.c_tf = self._ch("/tf", "tf2_msgs/msg/TFMessage")
        self.c_tf_static = self._ch("/tf_static", "tf2_msgs/msg/TFMessage")
        self.c_ranges = [
            self._ch(f"/ir/range_{i}", "sensor_msgs/msg/Range") for i in range(len(ir.bearings_deg))
        ]
        self.c_log = self._ch("/behavior_tree_log", "nav2_msgs/msg/BehaviorTreeLog")
        self.c_tree = self._ch("/behavior_tree", "std_msgs/msg/String")
        self.c_events = self._ch("/waiterbt/events", "std_msgs/msg/String")
        if self.sim:
            self.c_truth = self._ch("/ground_truth/odom", "nav_msgs/msg/Odometry")
            self.c_slosh = self._ch("/glass/slosh", "std_msgs/msg/Float64")
            self.c_world = self._ch("/world", "visualization_msgs/msg/MarkerArray")
        # every tick: write_tick(t, sec, nsec, cmd vx, vy, odom x, y, vx, vy, tf x, y
        # [, map->odom dx, dy, true x, y, vx, vy, slosh])
        frames = [("odom", "base_link")] + ([("map", "odom")] if self.sim else [])
        per_tick = [
            (self.c_cmd, Layout().var("dd").const("dddd", 0.0, 0.0, 0.0, 0.0)),
            (self.c_odom, _odometry("odom", "base_link")),
            (self.c_tf, _transforms(frames)),
        ]
        if self.sim:
            per_tick += [
                (self.c_truth, _odometry("map", "base_link")),
                (self.c_slosh, Layout().var("d")),
            ]
        self.write_tick = self.sink.group(per_tick)
        variance = ir.noise_sigma_m**2
        fov = math.radians(ir.fov_deg)
        # each new IR frame: write_ranges(t, sec, nsec, range_0, ..., range_7)
        ranges = []
        for i, channel in enumerate(self.c_ranges):
            layout = (
                Layout().header(f"ir_{i}").const("Bfff", 1, fov, ir.min_range_m, ir.max_range_m)
            )
            layout.var("f")
            if self.range_variance:  # (Jazzy's; Humble's Range has no variance)
                layout.const("f", variance)
            ranges.append((channel, layout))
        self.write_ranges = self.sink.group(ranges)
        nodes = tree_nodes(run.tree)
        self.names = {n.uid: n.name for n in nodes}
        self.serve_uids = {n.uid for n in nodes if getattr(n.behaviour, "TYPE", "") == "serve"}
        t0 = self.epoch_ns
        static = CdrWriter().u32(len(ir.bearings_deg))
        for i, bearing in enumerate(ir.bearings_deg):
            b = math.radians(bearing)
            static.header(t0, "base_link").string(f"ir_{i}")
            static.f64(robot.radius_m * math.cos(b), robot.radius_m * math.sin(b), 0.1)
            static.f64(*_quaternion(b))
        self.sink.message(self.c_tf_static, t0, static.bytes())
        xml = tree_xml(run.tree, run.mission.name)
        self.sink.message(self.c_tree, t0, CdrWriter().string(xml).bytes())
        if sim is not None:
            # the keep-out zones of the tree's e-stop guards (their rules: robot/corridor.py)
            zones = [z for rule in run.ctx.guard.clear_rules() for z in rule.zones]
            self.room = room_markers(world, zones, robot.radius_m)
            self.guest_every = max(1, round(1.0 / GUESTS_HZ / run.dt))
            # the room goes with every n-th guests' message, about once a second
            self.room_every = self.guest_every * max(1, round(ROOM_PERIOD_S * GUESTS_HZ))
            self.driver = sim
            guests = sim.guests().places
            radii: dict[float, list[int]] = {}
            for k, r in enumerate(guests[:, 2].tolist()):
                radii.setdefault(r, []).append(k)
            # each radius' rows; None when all guests have one size (no copy needed)
            self.guest_groups: list[np.ndarray | None] = [np.array(ks) for ks in radii.values()]
            if len(radii) == 1:
                self.guest_groups = [None]
            # the guests: a fixed-shape message (their number never changes in a run)
            self.write_guests = (
                self.sink.group(
                    [
                        (
                            self.c_world,
                            _guest_layout([(r, len(k)) for r, k in radii.items()], self.origin),
                        )
                    ]
                )
                if len(guests)
                else None
            )

    def tick(self, run: RunView, record: TickRecord) -> None:
        """One tick's messages (fixed-shape groups written in one call each)."""
        t_ns = self.epoch_ns + round(record.t * 1e9)
        self._last_t_ns = t_ns
        sec, nsec = divmod(t_ns, 1_000_000_000)
        obs = record.obs
        x, y = obs.pose
        vx, vy = obs.velocity
        cx, cy = record.cmd
        truth = record.truth
        if truth is not None:
            ox, oy = self.origin
            tx, ty = truth.x + ox, truth.y + oy
            last = self._last_truth or (tx, ty)
            self._last_truth = (tx, ty)
            dt = self.dt
            self.write_tick(
                t_ns, sec, nsec, cx, cy, x, y, vx, vy, x, y, tx - x, ty - y,
                tx, ty, (tx - last[0]) / dt, (ty - last[1]) / dt, truth.slosh_ratio,
            )  # fmt: skip
            if self._ticks % self.guest_every == 0:
                self._world(t_ns, sec, nsec)
        else:
            self.write_tick(t_ns, sec, nsec, cx, cy, x, y, vx, vy, x, y)
        ranges = obs.ranges
        if ranges is not self._last_ranges:
            self._last_ranges = ranges
            self.write_ranges(t_ns, sec, nsec, *ranges)
        if record.transitions:
            self._log(t_ns, record)
        for event in record.events:
            self.event(t_ns, event)
        self._ticks += 1

    def _world(self, t_ns: int, sec: int, nsec: int) -> None:
        """The guests, and once a second the room."""
        if self._ticks % self.room_every == 0:
            self.sink.message(self.c_world, t_ns, self.room)
        if self.write_guests is None:
            return
        now = self.driver.guests()
        if now.present is not None:  # some come late or leave early
            self.sink.message(self.c_world, t_ns, self._present_guests(t_ns, now))
        else:
            # rows (x, y, radius): a sphere of the guest's size standing on the floor
            guests = now.places
            groups = self.guest_groups
            if groups[0] is None:  # one size: the rows as they are
                self.write_guests(t_ns, sec, nsec, guests.tobytes())
            else:
                self.write_guests(t_ns, sec, nsec, *(guests[g].tobytes() for g in groups))

    def _present_guests(self, t_ns: int, now: Guests) -> bytes:
        """The guests' MarkerArray when some come late or leave: the same SPHERE_LISTs as
        the fixed-shape message, holding only the guests in the room now (slower: it is
        written field by field, 10 times a second, only in such worlds)."""
        guests, present = now.places, now.present
        assert present is not None
        rows: list[list[int]] = [
            list(range(len(guests))) if g is None else [int(k) for k in g]
            for g in self.guest_groups
        ]
        w = CdrWriter().u32(len(rows))
        for i, ks in enumerate(rows):
            d = 2 * float(guests[ks[0], 2])
            pts = [(float(guests[k, 0]), float(guests[k, 1]), float(guests[k, 2])) for k in ks]
            pts = [p for k, p in zip(ks, pts) if present[k]]
            w.header(t_ns, "map").string("guests").i32(i).i32(_SPHERE_LIST).i32(0)
            w.f64(*self.origin, 0.0, 0.0, 0.0, 0.0, 1.0).f64(d, d, d)
            for c in _GUEST:
                w.f32(c)
            w.i32(0).u32(0).boolean(False).points(pts).u32(0)
            w.string("").header(0, "").string("").u32(0)
            w.u32(0).string("").string("").string("").u32(0).boolean(False)
        return w.bytes()

    def _log(self, t_ns: int, record: TickRecord) -> None:
        data = behavior_tree_log(t_ns, record.transitions, self.names, self.distro)
        self.sink.message(self.c_log, t_ns, data)
        # the serve node emits "serve" itself when it starts (a tick event, recorded with the
        # others); its end is read from the tree
        for tr in record.transitions:
            if tr.uid in self.serve_uids and tr.previous == "RUNNING":
                self.event(t_ns, "served")

    def event(self, t_ns: int, text: str) -> None:
        """One ``/waiterbt/events`` message."""
        self.sink.message(self.c_events, t_ns, CdrWriter().string(text).bytes())

    def close(self, run: RunView) -> None:
        """The run's outcome as a last event."""
        self.event(self._last_t_ns, f"outcome {run.status}")
