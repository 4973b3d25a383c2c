"""``waiterbt run ... --live [PORT]``: the run's topics served live to Foxglove or Lichtblick.

A Foxglove WebSocket server (the ``foxglove-sdk`` package) on ``127.0.0.1``, behind a relay
that speaks both names of its protocol (``foxglove.sdk.v1`` for Foxglove's app,
``foxglove.websocket.v1`` for the open-source ``@foxglove/ws-protocol`` client and
Lichtblick: :mod:`waiterbt.record.ws_relay`), serving the channels ``--record`` writes
(:mod:`waiterbt.record.topics`), each with its ROS 2 type as a ``ros2msg`` schema and CDR
messages -- so a viewer decodes them exactly as it decodes a rosbag2 file, and the layout
``docs/foxglove-layout.json`` serves both. A simulated run goes as fast as the CPU allows
unless ``--realtime`` or ``--speed`` paces it; hardware always runs in real time.

A WebSocket has no latched topics: the messages sent once (``/tf_static``, the tree on
``/behavior_tree``) are sent again every wall second, so a viewer that connects late still
gets them. The server stops when the run ends.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

from waiterbt.core.errors import UsageError
from waiterbt.record.ros2msg import DEFAULT_DISTRO, Layout, definitions, schema_text
from waiterbt.record.topics import RosTopics, split_group
from waiterbt.runtime.records import TickRecord

if TYPE_CHECKING:
    from waiterbt.runtime.view import RunView

DEFAULT_PORT = 8765
LATCHED = ("/tf_static", "/behavior_tree")
RESEND_S = 1.0


class LiveSink:
    """A :class:`~waiterbt.record.topics.Sink` logging to foxglove-sdk channels, each schema
    that of ROS 2 ``distro``."""

    def __init__(self, context: Any, distro: str = DEFAULT_DISTRO):
        self.context = context
        self.distro = distro
        self.channels: list[Any] = []
        self.latched: dict[int, tuple[int, bytes]] = {}
        self._latched_ids: set[int] = set()

    def channel(self, topic: str, type_name: str) -> int:
        import foxglove

        schema = foxglove.Schema(
            name=type_name, encoding="ros2msg", data=schema_text(type_name, self.distro).encode()
        )
        channel = foxglove.Channel(
            topic, schema=schema, message_encoding="cdr", context=self.context
        )
        self.channels.append(channel)
        index = len(self.channels) - 1
        if topic in LATCHED:
            self._latched_ids.add(index)
        return index

    def message(self, channel: int, log_time_ns: int, data: bytes) -> None:
        if channel in self._latched_ids:
            self.latched[channel] = (log_time_ns, data)
        self.channels[channel].log(data, log_time=log_time_ns)

    def group(self, messages: Sequence[tuple[int, Layout]]) -> Callable[..., None]:
        return split_group(messages, self.message)

    def resend_latched(self) -> None:
        for channel, (t_ns, data) in self.latched.items():
            self.channels[channel].log(data, log_time=t_ns)

    def close(self) -> None:
        for channel in self.channels:
            channel.close()


class LiveRecorder:
    """The ``--live`` recorder (:class:`~waiterbt.runtime.records.Recorder`).

    ``announce`` is called with the server's ``ws://`` address once it listens (the port
    actually bound: 0 asks for a free one). ``distro``: the ROS 2 distribution whose message
    definitions the channels have (``--ros-distro``; the same as ``--record``'s).
    """

    wants_transitions = True

    def __init__(
        self,
        port: int = DEFAULT_PORT,
        host: str = "127.0.0.1",
        announce: Callable[[str], None] | None = None,
        distro: str = DEFAULT_DISTRO,
    ):
        definitions(distro)  # (a ValueError now for a distribution we have no definitions of)
        self.distro = distro
        self.port = port
        self.host = host
        self.announce = announce
        self.server: Any = None
        self.relay: Any = None
        self.sink: LiveSink | None = None
        self.topics: RosTopics | None = None
        self._resent = 0.0

    @classmethod
    def from_flag(cls, port: int, given: Mapping[str, Any]) -> LiveRecorder:
        """The ``waiterbt run --live [PORT]`` recorder: it says on stderr where it serves.

        Raises:
            UsageError: ``port`` is not a port number, or foxglove-sdk is not installed.
        """
        if not 0 <= port <= 65535:
            raise UsageError(f"--live: {port} is not a port number")
        try:
            import foxglove  # noqa: F401 - the live extra
        except ImportError:
            raise UsageError("--live needs foxglove-sdk: pip install 'waiterbt[live]'") from None
        return cls(port, announce=_announce, distro=given.get("ros_distro") or DEFAULT_DISTRO)

    def open(self, run: RunView) -> None:
        import foxglove

        from waiterbt.record.ws_relay import Relay

        context = foxglove.Context()
        # the SDK's own server on a free loopback port; viewers come through the relay
        self.server = foxglove.start_server(
            name=f"waiterbt {run.mission.name}", host="127.0.0.1", port=0, context=context
        )
        self.relay = Relay(self.host, self.port, f"ws://127.0.0.1:{self.server.port}").start()
        self.port = self.relay.port
        self.sink = LiveSink(context, self.distro)
        self.topics = RosTopics(self.sink, time.time_ns(), self.distro)
        self.topics.open(run)
        self._resent = time.monotonic()
        if self.announce is not None:
            self.announce(f"ws://{self.host}:{self.port}")

    def tick(self, run: RunView, record: TickRecord) -> None:
        assert self.topics is not None and self.sink is not None
        self.topics.tick(run, record)
        now = time.monotonic()
        if now - self._resent >= RESEND_S:
            self._resent = now
            self.sink.resend_latched()

    def close(self, run: RunView) -> None:
        try:
            if self.topics is not None:
                self.topics.close(run)
            if self.sink is not None:
                self.sink.close()
        finally:
            if self.relay is not None:
                self.relay.stop()
                self.relay = None
            if self.server is not None:
                self.server.stop()
                self.server = None


def _announce(url: str) -> None:
    print(f"live: {url} (open it in Foxglove or Lichtblick; layout: docs/foxglove-layout.json)",
          file=sys.stderr, flush=True)  # fmt: skip
