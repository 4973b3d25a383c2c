"""A robot behind a rosbridge v2 server, for the ``ros`` driver's tests.

Written from rosbridge_suite's ``ROSBRIDGE_PROTOCOL.md`` (the v2.0 protocol: JSON objects with
an ``op``) and from what its ``rosbridge_server`` 2.1 does (its ``websocket_handler.py``,
``capabilities/`` and ``internal/``), not from the driver: a WebSocket server (``websockets``)
on 127.0.0.1 handling ``advertise``, ``unadvertise``, ``publish``, ``subscribe``,
``unsubscribe``, ``set_level`` and ``call_service`` (rosapi's ``/rosapi/topics``,
``/rosapi/publishers``, ``/rosapi/get_time``). As the real server:

- a client's messages are handled in order by a worker, a little after the socket read them,
  and those not yet handled when the client closes are **dropped** (``IncomingQueue.finish``):
  a zero command sent just before closing is lost unless the client waited for an answer;
- it **never sends ``status``**: a refusal (a topic established with another type,
  publishing to a topic not advertised, a message that does not conform) is only logged
  (:attr:`RosbridgeRobot.refusals`);
- its JSON encoder sends the floats ``inf``, ``-inf`` and ``NaN`` as ``null``; a
  subscription with ``compression: "cbor"`` gets binary CBOR frames with IEEE doubles and the
  float arrays as little-endian typed arrays (tag 85), as ``cbor_conversion.py`` packs them;
- a subscription's QoS is chosen from the publishers rosbridge has discovered when the
  ``subscribe`` comes: before ``bridge_discovery_s``, a best-effort topic (the ranges and the
  scan) is subscribed reliable and never hears a message;
- rosapi lists one type per topic, the first by name of all on the graph, and rosbridge
  refuses a subscribe or advertise whose type is not that first one: a ``lingering``
  publisher of another type (as one that was replaced stays on the graph, e.g. for
  rosbridge's 10 s ``unregister_timeout``) shows for ``linger_s``.

The robot it plays is the test plant (``tests/plant.py``), which imports nothing from
waiterbt: its own room, omni base with motor lag and ray casting, read from the world file and
the robot profile with PyYAML. ``/cmd_vel`` drives it, and it publishes
``nav_msgs/msg/Odometry`` (in an odometry frame rotated and shifted from the start, as a real
robot's odometry starts where it booted; no drift) and either one ``sensor_msgs/msg/Range``
per IR sensor (REP 117: ``-inf`` too close, ``+inf`` nothing seen, sent as ``null``) or a
``sensor_msgs/msg/LaserScan`` ray-cast from its true place.

Two clocks: ``"wall"`` (the robot moves in real time, stamps are the epoch; optionally offset
to play a robot whose clock is wrong) and ``"lockstep"`` (a simulation on ``/clock``: each
``/cmd_vel`` received moves the robot and its clock on by one control period, then it
publishes its sensors and ``/clock`` -- the closed loop runs as fast as the messages go, and
the driver runs with ``use_sim_time``).

    with RosbridgeRobot(WORLD_FILE, PROFILE_FILE) as robot:
        ... ws://127.0.0.1:{robot.port} ...
        robot.commands  # every /cmd_vel handled: (wall s it came, sim s, vx, vy)
"""

from __future__ import annotations

import asyncio
import collections
import contextlib
import json
import math
import struct
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cbor2
from websockets.asyncio.server import ServerConnection, serve
from websockets.exceptions import ConnectionClosed

from tests.plant import SCAN_RAYS, Base, Profile, Room, scan_ranges

ODOMETRY = "nav_msgs/msg/Odometry"
RANGE = "sensor_msgs/msg/Range"
LASER_SCAN = "sensor_msgs/msg/LaserScan"
CLOCK = "rosgraph_msgs/msg/Clock"
TWIST = "geometry_msgs/msg/Twist"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
#: the float32 sequences of the messages published here (``sensor_msgs/msg/LaserScan``'s):
#: rosbridge's CBOR packs a ``sequence<float>`` as a typed array, tag 85 (float32 LE)
FLOAT32_SEQUENCES = ("ranges", "intensities")


def _json(value: Any) -> Any:
    """Message values as rosbridge's JSON has them: non-finite floats become null."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json(v) for v in value]
    return value


def _cbor(value: Any, key: str = "") -> Any:
    """Message values as rosbridge's CBOR has them: floats as they are (IEEE), float32
    sequences as typed arrays."""
    if isinstance(value, dict):
        return {k: _cbor(v, k) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        if key in FLOAT32_SEQUENCES:
            return cbor2.CBORTag(85, struct.pack(f"<{len(value)}f", *value))
        return [_cbor(v) for v in value]
    return value


def _stamp(t: float) -> dict[str, int]:
    sec = math.floor(t)
    return {"sec": int(sec), "nanosec": min(round((t - sec) * 1e9), 999_999_999)}


@dataclass
class _Subscription:
    topic: str
    heard: bool  # False: subscribed reliable to a best-effort publisher, hears nothing
    compression: str


@dataclass(eq=False)
class _Client:
    ws: ServerConnection
    subscriptions: dict[str, _Subscription] = field(default_factory=dict)  # id -> it
    advertised: dict[str, str] = field(default_factory=dict)  # topic -> type
    # what the socket read and the worker has not yet handled: (when it came, the message)
    inbox: asyncio.Queue[tuple[float, dict[str, Any]]] = field(default_factory=asyncio.Queue)


class RosbridgeRobot:
    """The simulated robot behind a rosbridge server; see the module doc."""

    def __init__(
        self,
        world: str | Path,
        robot: str | Path,
        *,
        clock: str = "wall",
        tick_s: float = 0.05,
        odom_type: str = ODOMETRY,
        odom_hz: float = 50.0,
        scan_hz: float = 10.0,
        scan_offset: tuple[float, float] = (0.0, 0.0),
        odom_start: tuple[float, float, float] = (2.0, -1.0, 0.5),
        clock_offset_s: float = 0.0,
        handle_delay_s: float | None = None,
        rosapi: bool = True,
        bridge_discovery_s: float = 0.0,
        rosapi_discovery_s: float = 0.0,
        lingering: dict[str, str] | None = None,
        linger_s: float = 10.0,
        sim_start_s: float = 0.0,
        clock_silent_s: float = 0.0,
    ):
        """``world``: a world file (written out, not randomised); ``robot``: a profile file.
        ``handle_delay_s``: how long after it came a client's message is handled (20 ms on
        the wall clock, 2 ms in lock step: a slower step would slow the closed loop);
        ``rosapi``: whether rosapi's services are there; ``bridge_discovery_s`` and
        ``rosapi_discovery_s``: when (s after start) rosbridge's and rosapi's nodes discover
        the robot's publishers; ``lingering``: topic -> another type on the graph for the
        first ``linger_s`` s; ``sim_start_s``: the simulated clock's start (lockstep; a
        simulator's is rarely 0); ``clock_silent_s``: no ``/clock`` until that long after
        the first subscribe to it, while the sensors speak (rosbridge keeps no order between
        topics)."""
        if clock not in ("wall", "lockstep"):
            raise ValueError(clock)
        self.profile = Profile.load(robot)
        self.room = Room.load(world)
        self.base = Base(self.room, self.profile.radius, self.profile.motor_lag_s)
        self.clock = clock
        self.tick_s = tick_s
        self.odom_start = odom_start
        self.clock_offset_s = clock_offset_s
        self.odom_period = 1.0 / odom_hz
        self.scan_period = 1.0 / scan_hz
        self.scan_offset = scan_offset
        self.frame_s = self.profile.frame_s
        p = self.profile
        # what the robot publishes: topic -> type
        self.topics: dict[str, str] = {p.odom_topic: odom_type}
        if p.scan:
            self.topics[p.scan_topic] = LASER_SCAN
        else:
            self.topics.update({t: RANGE for t in p.range_topics})
        if clock == "lockstep":
            self.topics["/clock"] = CLOCK
        self.cmd_topic = p.cmd_topic
        self.cmd_type = p.cmd_type
        # the sensors publish best effort (qos_profile_sensor_data), the odometry reliable
        self.best_effort = {t for t, k in self.topics.items() if k in (RANGE, LASER_SCAN)}
        if handle_delay_s is None:
            handle_delay_s = 0.02 if clock == "wall" else 0.002
        self.handle_delay_s = handle_delay_s
        self.rosapi = rosapi
        self.publishers_service = True  # False: /rosapi/publishers "does not exist"
        self.bridge_discovery_s = bridge_discovery_s
        self.rosapi_discovery_s = rosapi_discovery_s
        self.lingering = dict(lingering or {})
        self.linger_s = linger_s
        self._started = time.monotonic()
        # knobs and records for the tests (set and read from the test's thread)
        self.publishing = True  # False: the odometry falls silent
        self.commands: list[tuple[float, float, float, float]] = []
        self.ops: list[tuple[str, str]] = []  # (op, topic) of every client message read
        self.handled: list[tuple[str, str]] = []  # (op, topic) of those handled
        self.dropped: list[int] = []  # per closed client: messages dropped unhandled
        self.refusals: list[str] = []  # what rosbridge_server would log (it sends no status)
        # (topic, type, queue_length, compression) of every subscribe handled
        self.subscribes: list[tuple[str, Any, Any, str]] = []
        self.last_odom_wall: float | None = None
        self.sim_t = sim_start_s
        self.clock_silent_s = clock_silent_s
        self._clock_subscribed: float | None = None
        self._clients: set[_Client] = set()
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None
        self._wake: asyncio.Event | None = None  # a command came (lockstep)
        self._pending: collections.deque[tuple[float, float]] = collections.deque()
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self.error: BaseException | None = None  # the robot's own failure, for the tests
        self.port = 0
        self._last = {"odom": -math.inf, "scan": -1.0, "frame": -1.0}

    # --- life ---------------------------------------------------------------------------------
    def __enter__(self) -> RosbridgeRobot:
        self._started = time.monotonic()
        self._thread = threading.Thread(target=self._run, name="rosbridge-robot", daemon=True)
        self._thread.start()
        if not self._ready.wait(10):
            raise RuntimeError("the rosbridge robot did not start")
        if self._error is not None:
            raise self._error
        return self

    def __exit__(self, *exc: Any) -> None:
        if self._loop is not None and self._stop is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
        if self._thread is not None:
            self._thread.join(10)

    @property
    def url(self) -> str:
        return f"ws://127.0.0.1:{self.port}"

    def drop_clients(self) -> None:
        """Close every client connection, as a rosbridge that dies or a Wi-Fi link lost."""
        assert self._loop is not None

        async def close_all() -> None:
            for client in list(self._clients):
                await client.ws.close()

        asyncio.run_coroutine_threadsafe(close_all(), self._loop).result(5)

    def wait_for_op(self, op: str, timeout_s: float = 5.0) -> bool:
        """Wait until a client has sent ``op`` (e.g. the driver's closing ``unadvertise``),
        handled or not."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if any(o == op for o, _ in self.ops):
                return True
            time.sleep(0.01)
        return False

    def truth_collisions(self) -> int:
        """Times the robot came into contact with something."""
        return self.base.touches

    def true_pose(self) -> tuple[float, float]:
        """The robot's true place in the start frame."""
        return self.base.x - self.room.start[0], self.base.y - self.room.start[1]

    def true_distance(self) -> float:
        """How far the robot truly went (m)."""
        return self.base.distance_m

    def _run(self) -> None:
        try:
            asyncio.run(self._main())
        except BaseException as exc:  # reported to the test through __enter__ or the records
            self._error = exc
            self._ready.set()

    async def _main(self) -> None:
        self._loop = asyncio.get_running_loop()
        self._stop = asyncio.Event()
        self._wake = asyncio.Event()
        async with serve(self._serve, "127.0.0.1", 0) as server:
            self.port = next(iter(server.sockets)).getsockname()[1]
            self._ready.set()
            physics = asyncio.create_task(
                self._lockstep() if self.clock == "lockstep" else self._realtime()
            )
            physics.add_done_callback(self._physics_done)
            await self._stop.wait()
            physics.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await physics

    def _physics_done(self, task: asyncio.Task[None]) -> None:
        if not task.cancelled() and task.exception() is not None:
            self.error = task.exception()

    # --- the protocol -------------------------------------------------------------------------
    async def _serve(self, ws: ServerConnection) -> None:
        """One client. As in rosbridge_server: the socket's reader only queues each message
        (``on_message`` -> ``IncomingQueue.push``); another worker handles them in order,
        each ``handle_delay_s`` after it came; when the client closes, what is still queued
        is dropped unhandled (``IncomingQueue.finish``)."""
        client = _Client(ws)
        self._clients.add(client)
        worker = asyncio.create_task(self._worker(client))
        try:
            async for text in ws:
                message = self._parse(text)
                if message is not None:
                    self.ops.append((str(message["op"]), str(message.get("topic", ""))))
                    client.inbox.put_nowait((time.monotonic(), message))
        except ConnectionClosed:
            pass
        finally:
            self._clients.discard(client)
            dropped = client.inbox.qsize()
            self.dropped.append(dropped)
            worker.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await worker

    def _parse(self, text: str | bytes) -> dict[str, Any] | None:
        try:
            message = json.loads(text)
        except ValueError:
            self.refusals.append("message is not JSON")
            return None
        if not isinstance(message, dict) or "op" not in message:
            self.refusals.append("message has no 'op'")
            return None
        return message

    async def _worker(self, client: _Client) -> None:
        while True:
            came, message = await client.inbox.get()
            await asyncio.sleep(max(0.0, came + self.handle_delay_s - time.monotonic()))
            self.handled.append((str(message["op"]), str(message.get("topic", ""))))
            await self._handle(client, message, came)

    def _now(self) -> float:
        return time.monotonic() - self._started

    def graph_types(self, topic: str) -> list[str]:
        """Every type on the graph for ``topic``, by name (the ROS 2 graph's order): the
        robot's, a lingering one's while it lingers."""
        types = set()
        if topic == self.cmd_topic:
            types.add(self.cmd_type)
        elif topic in self.topics and self._now() >= self.rosapi_discovery_s:
            types.add(self.topics[topic])
        linger = self.lingering.get(topic)
        if linger is not None and self._now() < self.linger_s:
            types.add(linger)
        return sorted(types)

    def _refuse(self, text: str) -> None:
        """rosbridge_server logs a refusal on its node's logger and sends the client nothing
        (no ``status``)."""
        self.refusals.append(text)

    async def _handle(self, client: _Client, m: dict[str, Any], came: float) -> None:
        op, topic, ident = m["op"], str(m.get("topic", "")), m.get("id")
        if op == "advertise":
            kind = str(m.get("type", ""))
            types = self.graph_types(topic)
            if types and types[0] != kind:  # (rosbridge compares the first type only)
                self._refuse(
                    f"Tried to register topic {topic} with type {kind} but it is already "
                    f"established with type {types[0]}"
                )
                return
            client.advertised[topic] = kind
        elif op == "unadvertise":
            client.advertised.pop(topic, None)
        elif op == "publish":
            await self._publish_in(client, topic, m.get("msg"), came)
        elif op == "subscribe":
            self.subscribes.append(
                (topic, m.get("type"), m.get("queue_length"), m.get("compression", "none"))
            )
            if topic == "/clock" and self._clock_subscribed is None:
                self._clock_subscribed = time.monotonic()
            wanted = m.get("type")
            types = self.graph_types(topic)
            if wanted is not None and types and types[0] != wanted:
                self._refuse(
                    f"Tried to register topic {topic} with type {wanted} but it is already "
                    f"established with type {types[0]}"
                )
                return
            # the QoS: best effort only if rosbridge has discovered a best-effort publisher
            # by now; a reliable subscription never hears a best-effort publisher
            heard = topic not in self.best_effort or self._now() >= self.bridge_discovery_s
            key = str(ident if ident is not None else topic)
            client.subscriptions[key] = _Subscription(
                topic, heard, str(m.get("compression", "none"))
            )
        elif op == "unsubscribe":
            if ident is not None:
                client.subscriptions.pop(str(ident), None)
            else:
                for key in [k for k, s in client.subscriptions.items() if s.topic == topic]:
                    del client.subscriptions[key]
        elif op in ("set_level", "set_status_level"):
            pass
        elif op == "call_service":
            await self._call_service(client, m)
        else:
            self._refuse(f"unknown operation '{op}'")

    async def _publish_in(self, client: _Client, topic: str, msg: Any, came: float) -> None:
        if topic not in client.advertised:
            self._refuse(f"cannot publish to {topic}: not advertised")
            return
        if topic != self.cmd_topic:
            return
        twist = msg.get("twist") if self.cmd_type == TWIST_STAMPED and msg else msg
        try:
            vx = float(twist["linear"]["x"])
            vy = float(twist["linear"]["y"])
            if self.cmd_type == TWIST_STAMPED:
                msg["header"]["stamp"]["sec"]  # noqa: B018 - the field must be there
        except (KeyError, TypeError, ValueError):
            self._refuse(f"message on {topic} does not conform to {self.cmd_type}")
            return
        self.commands.append((came, self.sim_t, vx, vy))  # (when it came: the driver's time)
        self.base.ux, self.base.uy = vx, vy
        if self._wake is not None and self.clock == "lockstep":
            self._pending.append((vx, vy))
            self._wake.set()

    async def _call_service(self, client: _Client, m: dict[str, Any]) -> None:
        """rosapi's services (when ``rosapi``): topics with the first type of each, the
        publishers of a topic, the time. Anything else, or without rosapi: "does not exist"
        (``result: false``), as rosbridge answers a service that is not on the graph."""
        service = m.get("service")
        args = m.get("args") or {}
        reply: dict[str, Any] = {"op": "service_response", "service": service}
        if m.get("id") is not None:
            reply["id"] = m["id"]
        names = [t for t in sorted(set(self.topics) | {self.cmd_topic} | set(self.lingering))]
        names = [t for t in names if self.graph_types(t)]
        if self.rosapi and service == "/rosapi/topics":
            types = [self.graph_types(t)[0] for t in names]
            reply.update(values={"topics": names, "types": types}, result=True)
        elif self.rosapi and self.publishers_service and service == "/rosapi/publishers":
            topic = str(args.get("topic", "")) if isinstance(args, dict) else ""
            seen = topic in self.topics and self._now() >= self.rosapi_discovery_s
            reply.update(values={"publishers": ["/robot"] if seen else []}, result=True)
        elif self.rosapi and service == "/rosapi/get_time":
            reply.update(values={"time": _stamp(time.time())}, result=True)
        else:
            reply.update(values=f"Service {service} does not exist", result=False)
        await self._send(client, reply)

    async def _send(self, client: _Client, message: dict[str, Any]) -> None:
        with contextlib.suppress(ConnectionClosed):
            await client.ws.send(json.dumps(message, allow_nan=False))

    async def _out(self, topic: str, msg: dict[str, Any]) -> None:
        """Publish ``msg`` on ``topic`` to every client whose subscription hears it: as JSON
        (rosbridge's encoder: non-finite floats as null) or, with ``compression: "cbor"``,
        as a binary CBOR frame (IEEE doubles; float arrays as little-endian typed arrays)."""
        frames: dict[str, str | bytes] = {}
        for client in list(self._clients):
            for sub in list(client.subscriptions.values()):
                if sub.topic != topic or not sub.heard:
                    continue
                cbor = sub.compression in ("cbor", "cbor-raw")
                kind = "cbor" if cbor else "json"
                if kind not in frames:
                    body = {"op": "publish", "topic": topic}
                    if cbor:
                        frames[kind] = cbor2.dumps({**body, "msg": _cbor(msg)})
                    else:
                        frames[kind] = json.dumps({**body, "msg": _json(msg)}, allow_nan=False)
                with contextlib.suppress(ConnectionClosed):
                    await client.ws.send(frames[kind])

    # --- the robot ----------------------------------------------------------------------------
    async def _realtime(self) -> None:
        """The robot in real time: 100 Hz physics, sensors at their rates."""
        h = 0.01
        start = time.monotonic()
        k = 0
        while True:
            k += 1
            await asyncio.sleep(max(0.0, start + k * h - time.monotonic()))
            self.base.step(h)
            self.sim_t = k * h
            await self._sensors(time.time() + self.clock_offset_s, force=False)

    async def _lockstep(self) -> None:
        """A simulation on /clock: one control period per command received."""
        assert self._wake is not None
        while True:
            if not self._pending:
                self._wake.clear()
                try:
                    await asyncio.wait_for(self._wake.wait(), 0.02)
                except asyncio.TimeoutError:
                    await self._clock_out()
                    await self._sensors(self.sim_t, force=True)  # idle: say it again
                continue
            self.base.ux, self.base.uy = self._pending.popleft()
            self.base.step(self.tick_s)
            self.sim_t = round(self.sim_t + self.tick_s, 9)
            # the sensors first: a node that wakes on the clock finds this step's data
            await self._sensors(self.sim_t, force=False)
            await self._clock_out()

    async def _clock_out(self) -> None:
        since = self._clock_subscribed
        if self.clock_silent_s <= 0 or (
            since is not None and time.monotonic() - since >= self.clock_silent_s
        ):
            await self._out("/clock", {"clock": _stamp(self.sim_t)})

    async def _sensors(self, stamp_t: float, force: bool) -> None:
        t, p = self.sim_t, self.profile
        if self.publishing and (force or t - self._last["odom"] >= self.odom_period - 1e-9):
            self._last["odom"] = t
            await self._out(p.odom_topic, self._odometry(stamp_t))
            self.last_odom_wall = time.monotonic()
        if p.scan:
            scan = math.floor(t / self.scan_period + 1e-9)
            if force or scan != self._last["scan"]:
                self._last["scan"] = scan
                await self._out(p.scan_topic, self._scan(stamp_t))
        else:
            frame = math.floor(t / self.frame_s + 1e-9)
            if force or frame != self._last["frame"]:
                self._last["frame"] = frame
                measured = stamp_t - (t - frame * self.frame_s)
                ranges = p.ir_ranges(self.room, self.base.x, self.base.y)
                for i, (topic, r) in enumerate(zip(p.range_topics, ranges)):
                    await self._out(topic, self._range(i, r, measured))

    def _odometry(self, stamp_t: float) -> dict[str, Any]:
        x0, y0, yaw0 = self.odom_start
        px, py = self.true_pose()  # no drift: the odometry frame is the start frame, moved
        c, s = math.cos(yaw0), math.sin(yaw0)
        vx, vy = self.base.vx, self.base.vy  # the body frame is the start frame (no turning)
        return {
            "header": {"stamp": _stamp(stamp_t), "frame_id": "odom"},
            "child_frame_id": "base_link",
            "pose": {
                "pose": {
                    "position": {"x": x0 + c * px - s * py, "y": y0 + s * px + c * py, "z": 0.0},
                    "orientation": {
                        "x": 0.0,
                        "y": 0.0,
                        "z": math.sin(yaw0 / 2),
                        "w": math.cos(yaw0 / 2),
                    },
                },
                "covariance": [0.0] * 36,
            },
            "twist": {
                "twist": {
                    "linear": {"x": vx, "y": vy, "z": 0.0},
                    "angular": {"x": 0.0, "y": 0.0, "z": 0.0},
                },
                "covariance": [0.0] * 36,
            },
        }

    def _range(self, i: int, r: float, stamp_t: float) -> dict[str, Any]:
        p = self.profile
        return {
            "header": {"stamp": _stamp(stamp_t), "frame_id": f"ir_{i}"},
            "radiation_type": 1,  # INFRARED
            "field_of_view": p.fov,
            "min_range": p.min_range,
            "max_range": p.max_range,
            "range": r,
            "variance": 0.0,
        }

    def _scan(self, stamp_t: float) -> dict[str, Any]:
        """A 360-degree scan from the lidar's true place (the plant's rays)."""
        n, range_min, range_max = SCAN_RAYS, 0.05, 12.0
        x, y = self.base.x + self.scan_offset[0], self.base.y + self.scan_offset[1]
        ranges = scan_ranges(self.room, x, y, range_max)
        return {
            "header": {"stamp": _stamp(stamp_t), "frame_id": "laser"},
            "angle_min": -math.pi,
            "angle_max": math.pi - 2 * math.pi / n,
            "angle_increment": 2 * math.pi / n,
            "time_increment": 0.0,
            "scan_time": self.scan_period,
            "range_min": range_min,
            "range_max": range_max,
            "ranges": ranges,
            "intensities": [],
        }
