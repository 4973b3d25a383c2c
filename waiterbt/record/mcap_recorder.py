"""``waiterbt run --record run.mcap``: the run as a rosbag2 recording in MCAP.

The file is what ``ros2 bag record`` would have written had the robot run ROS 2: profile
``ros2``, every message CDR-encoded, each channel's schema the full ``ros2msg`` definition
of its type (:mod:`waiterbt.record.ros2msg`), so Foxglove, Lichtblick, ``ros2 bag play``
and the ``mcap``/``rosbags`` readers open it with no ROS installation on either side. The
topics are those of :mod:`waiterbt.record.topics`. It streams: written chunk by chunk as the
run goes (:class:`~waiterbt.record.mcap_file.McapStream`), finished when the run ends,
however it ends.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from waiterbt.core.version import __version__
from waiterbt.record.mcap_file import McapStream
from waiterbt.record.ros2msg import (
    DEFAULT_DISTRO,
    Layout,
    definitions,
    record_template,
    schema_text,
)
from waiterbt.record.topics import RosTopics
from waiterbt.runtime.records import TickRecord

if TYPE_CHECKING:
    from waiterbt.runtime.view import RunView


class McapSink:
    """A :class:`~waiterbt.record.topics.Sink` writing to an MCAP file, each schema that of
    ROS 2 ``distro``."""

    def __init__(self, stream: McapStream, distro: str = DEFAULT_DISTRO):
        self.stream = stream
        self.distro = distro
        self._schemas: dict[str, int] = {}

    def message(self, channel: int, log_time_ns: int, data: bytes) -> None:
        self.stream.message(channel, log_time_ns, data)

    def group(self, messages: Sequence[tuple[int, Layout]]) -> Callable[..., None]:
        return self.stream.group(record_template(messages))

    def channel(self, topic: str, type_name: str) -> int:
        schema = self._schemas.get(type_name)
        if schema is None:
            text = schema_text(type_name, self.distro)
            schema = self.stream.schema(type_name, "ros2msg", text.encode())
            self._schemas[type_name] = schema
        return self.stream.channel(topic, schema)


class McapRecorder:
    """The ``--record`` recorder (:class:`~waiterbt.runtime.records.Recorder`).

    ``epoch_ns`` is the time of the run's first tick in the file (default: the wall clock
    when the run starts); every stamp is that plus the mission time. ``crc``: give each
    chunk its CRC-32 (off by default: see :mod:`waiterbt.record.mcap_file`). ``distro``:
    the ROS 2 distribution whose message definitions the file holds and whose encodings its
    messages have (``humble`` or ``jazzy``, the default; ``--ros-distro``).
    """

    wants_transitions = True

    def __init__(
        self,
        path: str | Path,
        epoch_ns: int | None = None,
        crc: bool = False,
        distro: str = DEFAULT_DISTRO,
    ):
        self.path = Path(path)
        self.epoch_ns = epoch_ns
        self.crc = crc
        definitions(distro)  # (a ValueError now for a distribution we have no definitions of)
        self.distro = distro
        self.stream: McapStream | None = None
        self.topics: RosTopics | None = None

    @classmethod
    def from_flag(cls, path: str, given: Mapping[str, Any]) -> McapRecorder:
        """The ``--record FILE.mcap`` recorder, with the definitions of ``--ros-distro``."""
        return cls(path, distro=given.get("ros_distro") or DEFAULT_DISTRO)

    def open(self, run: RunView) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        epoch = time.time_ns() if self.epoch_ns is None else self.epoch_ns
        # no chunk CRCs, as rosbag2's "fastwrite" preset: a tenth of the recording's cost
        self.stream = McapStream(self.path, library=f"waiterbt/{__version__}", crc=self.crc)
        self.stream.metadata(
            "waiterbt",
            {
                "mission": run.mission.name,
                "seed": str(run.seed),
                "driver": run.driver_name,
                "tick_hz": repr(run.mission.tick_hz),
                "epoch_ns": str(epoch),
                "origin": repr(tuple(run.world.start) if run.world else (0.0, 0.0)),
                "ros_distro": self.distro,
            },
        )
        self.topics = RosTopics(McapSink(self.stream, self.distro), epoch, self.distro)
        self.topics.open(run)

    def tick(self, run: RunView, record: TickRecord) -> None:
        assert self.topics is not None and self.stream is not None
        self.topics.tick(run, record)
        if run.ticks % 20 == 0:
            self.stream.tick()

    def close(self, run: RunView) -> None:
        if self.stream is None:
            return
        try:
            if self.topics is not None:
                self.topics.close(run)
        finally:
            self.stream.close()
