"""A streaming MCAP writer: mcap's own records, a fast path for the messages.

:class:`mcap.writer.Writer` costs about 4 µs a message in Python (a record object, five
small writes, statistics), too much for the ten or so messages of a 20 Hz tick within the
recording budget (``docs/benchmarks.md``). :class:`McapStream` writes the same file
layout -- header, chunks each followed by its message indexes, data end, a summary with
schemas, channels, statistics and chunk indexes, summary offsets, footer -- with every
record but the messages built by mcap's record classes (:mod:`mcap.records`), and each
message appended to the open chunk with a single ``struct.pack`` -- or a tick's fixed-shape
messages as ready-made records, encoded together by one generated function
(:func:`~waiterbt.record.ros2msg.record_group`, :meth:`McapStream.records`).

Streaming: a chunk is written and the file flushed once it holds ``chunk_size`` bytes
(256 KiB, about 90 ticks of a simulated run) or ``flush_s`` wall seconds have passed, so
a run killed without warning keeps every chunk written so far (``mcap recover`` rebuilds
the summary); :meth:`close` finishes the file (the runner calls it however a run ends).
Chunks are not compressed (the ``mcap`` CLI's ``mcap compress`` does it afterwards); with
``crc=False`` they carry no CRC either (zero, which the MCAP specification reads as "not
computed"; the summary keeps its CRC): zlib's CRC-32 is a tenth of ``--record``'s cost
per tick (``docs/benchmarks.md``).
"""

from __future__ import annotations

import bisect
import struct
import time
import zlib
from array import array
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

import numpy as np
from mcap.data_stream import RecordBuilder
from mcap.opcode import Opcode
from mcap.records import (
    Channel,
    ChunkIndex,
    DataEnd,
    Footer,
    Header,
    Metadata,
    MetadataIndex,
    Schema,
    Statistics,
    SummaryOffset,
)
from mcap.writer import LIBRARY_IDENTIFIER

from waiterbt.record.ros2msg import RecordTemplate

MAGIC = b"\x89MCAP0\r\n"
_MESSAGE = struct.Struct("<BQHIQQ")  # opcode, record length, channel, sequence, log, publish
_MESSAGE_FIXED = 2 + 4 + 8 + 8
# opcode, length, start, end, uncompressed size, crc, compression "" (length 0), records size
_CHUNK_HEAD = struct.Struct("<BQQQQIIQ")
_CHUNK_FIXED = 8 + 8 + 8 + 4 + 4 + 8
_INDEX_HEAD = struct.Struct("<BQHI")  # opcode, length, channel, records size


class McapStream:
    """Writes an MCAP file as messages come (see the module docstring)."""

    def __init__(
        self,
        path: str | Path,
        profile: str = "ros2",
        library: str = "",
        chunk_size: int = 256 * 1024,
        flush_s: float = 1.0,
        crc: bool = True,
    ):
        self.path = Path(path)
        self._file: BinaryIO = self.path.open("wb")
        self.chunk_size = chunk_size
        self.flush_s = flush_s
        #: False: chunks carry no CRC (0, "not computed" in the MCAP specification)
        self.crc = crc
        self._schemas: list[Schema] = []
        self._channels: list[Channel] = []
        self._counts: list[int] = [0]  # per channel id (ids from 1)
        #: the open chunk's records but the groups' (:meth:`group`), as they came
        self._chunk = bytearray()
        self._index: list[array[int]] = [array("Q")]  # per channel id: time, offset, ...
        #: the open chunk's group records, in order: place in ``_chunk`` * 256 + group
        self._inserts = array("q")
        #: bytes in the open chunk, the groups' records included
        self._size = [0]
        self._groups: list[_Group] = []
        self._chunk_start = -1
        self._chunk_end = 0
        self._start_time = -1
        self._end_time = 0
        self._chunk_indexes: list[ChunkIndex] = []
        self._metadata_indexes: list[MetadataIndex] = []
        self._chunk_count = 0
        self._last_flush = time.monotonic()
        self._closed = False
        self._offset = 0
        lib = f"{library} {LIBRARY_IDENTIFIER}".strip()
        self._write_records(MAGIC, Header(profile=profile, library=lib))

    # --- what the file holds ---------------------------------------------------------------
    def schema(self, name: str, encoding: str, data: bytes) -> int:
        """Register a schema; returns its id."""
        schema = Schema(id=len(self._schemas) + 1, name=name, encoding=encoding, data=data)
        self._schemas.append(schema)
        self._write_records(b"", schema)
        return schema.id

    def channel(self, topic: str, schema_id: int, encoding: str = "cdr") -> int:
        """Register a channel; returns its id."""
        channel = Channel(
            id=len(self._channels) + 1,
            topic=topic,
            message_encoding=encoding,
            metadata={},
            schema_id=schema_id,
        )
        self._channels.append(channel)
        self._counts.append(0)
        self._index.append(array("Q"))
        self._write_records(b"", channel)
        return channel.id

    def metadata(self, name: str, data: dict[str, str]) -> None:
        self._finish_chunk()
        builder = RecordBuilder()
        Metadata(name=name, metadata=data).write(builder)
        record = builder.end()
        self._metadata_indexes.append(
            MetadataIndex(offset=self._offset, length=len(record), name=name)
        )
        self._raw(record)

    def message(self, channel_id: int, log_time: int, data: bytes) -> None:
        """Append one message (log and publish time ``log_time``, ns) to the open chunk."""
        if log_time > self._chunk_end:
            self._chunk_end = log_time
        if self._chunk_start < 0 or log_time < self._chunk_start:
            self._chunk_start = log_time
        chunk = self._chunk
        index = self._index[channel_id]
        index.append(log_time)
        index.append(len(chunk))
        chunk += _MESSAGE.pack(
            Opcode.MESSAGE, _MESSAGE_FIXED + len(data), channel_id, 0, log_time, log_time
        )
        chunk += data
        self._size[0] += _MESSAGE_FIXED + 9 + len(data)
        if self._size[0] >= self.chunk_size:
            self._finish_chunk()

    def group(self, template: RecordTemplate) -> Callable[..., None]:
        """``write(t, *values)``: append one time's fixed-shape records (``template``, from
        :func:`~waiterbt.record.ros2msg.record_template`; ``t`` the log time in ns, then
        the values of ``template.values`` but ``t``).

        A write packs only the values, one ``struct`` call, and notes the place; the open
        chunk's records of each group are built from the template in one ``numpy`` step
        when the chunk is written (the bytes are those of one encoder per write: see
        :func:`~waiterbt.record.ros2msg.record_group`), in the order they came."""
        if len(self._groups) >= 256:
            raise ValueError("at most 256 record groups")
        group = _Group(template, len(self._groups))
        self._groups.append(group)
        pack, rows, times, inserts = template.values.pack, group.rows, group.times, self._inserts
        chunk, size, limit, gid, step = (
            self._chunk,
            self._size,
            self.chunk_size,
            group.id,
            group.size,
        )

        def write(t: int, *values: Any) -> None:
            nonlocal rows
            rows += pack(t, *values)  # in place: one method call less than extend()
            times.append(t)
            inserts.append(len(chunk) << 8 | gid)
            size[0] += step
            if size[0] >= limit:
                self._finish_chunk()

        return write

    def tick(self) -> None:
        """Write the open chunk if it is ``flush_s`` wall seconds old (call now and then)."""
        if self._size[0] and time.monotonic() - self._last_flush >= self.flush_s:
            self._finish_chunk()

    # --- the file ----------------------------------------------------------------------------
    def _write_records(self, prefix: bytes, *records: Header | Schema | Channel) -> None:
        """Schemas and channels go into the open chunk when there is one, as mcap does."""
        builder = RecordBuilder()
        for record in records:
            record.write(builder)
        data = builder.end()
        if self._size[0] and not prefix:
            self._chunk += data
            self._size[0] += len(data)
        else:
            self._raw(prefix + data)

    def _raw(self, data: bytes | bytearray) -> None:
        self._file.write(data)
        self._offset += len(data)

    def _finish_chunk(self) -> None:
        raw = self._chunk
        times = [g.times for g in self._groups if g.times]
        if self._chunk_start < 0 and not times:  # no message yet
            return
        chunk_start, chunk_end = self._chunk_start, self._chunk_end
        for group_times in times:
            low, high = _span(group_times)
            chunk_start = low if chunk_start < 0 else min(chunk_start, low)
            chunk_end = max(chunk_end, high)
        chunk, index = self._chunk_records()
        size = len(chunk)
        # a Chunk record (mcap.records.Chunk), uncompressed: its head, then the records as
        # they are, without copying them
        head = _CHUNK_HEAD.pack(
            Opcode.CHUNK,
            _CHUNK_FIXED + size,
            chunk_start,
            chunk_end,
            size,
            zlib.crc32(chunk) if self.crc else 0,
            0,
            size,
        )
        chunk_offset = self._offset
        self._raw(head)
        self._raw(chunk)
        index_start = self._offset
        parts: list[bytes] = []
        offsets: dict[int, int] = {}
        at = index_start
        for channel_id, records in enumerate(index):
            n = len(records) // 2
            if not n:
                continue
            self._counts[channel_id] += n
            # a MessageIndex record (mcap.records.MessageIndex): (log time, offset) pairs
            record = _INDEX_HEAD.pack(Opcode.MESSAGE_INDEX, 6 + 16 * n, channel_id, 16 * n)
            offsets[channel_id] = at
            at += len(record) + 16 * n
            parts += (record, records.tobytes())
        index_data = b"".join(parts)
        self._raw(index_data)
        self._chunk_indexes.append(
            ChunkIndex(
                message_start_time=chunk_start,
                message_end_time=chunk_end,
                chunk_start_offset=chunk_offset,
                chunk_length=len(head) + size,
                message_index_offsets=offsets,
                message_index_length=len(index_data),
                compression="",
                compressed_size=size,
                uncompressed_size=size,
            )
        )
        if self._start_time < 0:
            self._start_time = chunk_start
        self._start_time = min(self._start_time, chunk_start)
        self._end_time = max(self._end_time, chunk_end)
        self._chunk_count += 1
        # cleared in place: the groups' writers hold these
        del raw[:]
        del self._inserts[:]
        for group in self._groups:
            group.clear()
        self._size[0] = 0
        self._index = [array("Q") for _ in self._index]
        self._chunk_start, self._chunk_end = -1, 0
        self._file.flush()
        self._last_flush = time.monotonic()

    def _chunk_records(self) -> tuple[bytes | bytearray, list[Any]]:
        """The open chunk's records, the groups' put in their places, and each channel's
        message index ((log time, offset) pairs, as uint64 values)."""
        raw = self._chunk
        if not self._inserts:
            return raw, list(self._index)
        groups = self._groups
        codes = np.frombuffer(self._inserts, np.int64)
        at_raw = codes >> 8  # each group record's place among the other records
        which = codes & 0xFF
        sizes = np.array([g.size for g in groups], np.int64)[which]
        after = np.cumsum(sizes)  # group bytes up to each group record, itself included
        final = at_raw + (after - sizes)  # each group record's offset in the chunk
        places = at_raw.tolist()
        # the chunk: the other records cut where group records go between them
        blocks = [g.block() for g in groups]
        rows = [0] * len(groups)
        pieces: list[bytes | memoryview] = []
        view = memoryview(raw)
        last = 0
        for place, gid, size in zip(places, which.tolist(), sizes.tolist(), strict=True):
            if place > last:
                pieces.append(view[last:place])
                last = place
            row = rows[gid]
            rows[gid] = row + size
            pieces.append(blocks[gid][row : row + size])
        pieces.append(view[last:])
        chunk = b"".join(pieces)
        del pieces, view  # the chunk's buffer is free again
        index: list[Any] = list(self._index)
        shared: dict[int, list[np.ndarray]] = {}
        # the other records move by the group bytes placed before them
        moved = after.tolist()
        for channel_id, pairs in enumerate(self._index):
            for k in range(1, len(pairs), 2):
                placed = bisect.bisect_right(places, pairs[k])
                if placed:
                    pairs[k] += moved[placed - 1]
            if pairs:
                shared[channel_id] = [np.frombuffer(pairs, np.uint64)]
        for group in groups:
            if group.times:
                mine = final[which == group.id].astype(np.uint64)
                for channel_id, pairs_np in group.index(mine):
                    if channel_id in shared:
                        shared[channel_id].append(pairs_np)
                    else:
                        index[channel_id] = pairs_np
        for channel_id, parts in shared.items():
            if len(parts) > 1:  # a channel both in a group and not: in file order
                pairs_np = np.concatenate(parts).reshape(-1, 2)
                order = np.argsort(pairs_np[:, 1], kind="stable")
                index[channel_id] = pairs_np[order].reshape(-1)
        return chunk, index

    def close(self) -> None:
        """Write the last chunk and the summary, and close the file. Safe to call twice."""
        if self._closed:
            return
        self._closed = True
        try:
            self._finish_chunk()
            self._write_summary()
        finally:
            self._file.close()

    def _write_summary(self) -> None:
        builder = RecordBuilder()
        DataEnd(data_section_crc=0).write(builder)
        self._raw(builder.end())
        summary_start = self._offset
        summary = RecordBuilder()
        offsets: list[SummaryOffset] = []

        def group(opcode: Opcode, records: list) -> None:
            start = summary.count
            for record in records:
                record.write(summary)
            if records:
                offsets.append(SummaryOffset(opcode, summary_start + start, summary.count - start))

        statistics = Statistics(
            attachment_count=0,
            channel_count=len(self._channels),
            channel_message_counts={c.id: self._counts[c.id] for c in self._channels},
            chunk_count=self._chunk_count,
            message_count=sum(self._counts),
            message_end_time=self._end_time,
            message_start_time=max(self._start_time, 0),
            metadata_count=len(self._metadata_indexes),
            schema_count=len(self._schemas),
        )
        group(Opcode.SCHEMA, self._schemas)
        group(Opcode.CHANNEL, self._channels)
        group(Opcode.STATISTICS, [statistics])
        group(Opcode.CHUNK_INDEX, self._chunk_indexes)
        group(Opcode.METADATA_INDEX, self._metadata_indexes)
        offset_start = summary_start + summary.count
        for offset in offsets:
            offset.write(summary)
        summary_data = summary.end()
        crc = zlib.crc32(summary_data)
        footer_head = struct.pack("<BQQQ", Opcode.FOOTER, 20, summary_start, offset_start)
        crc = zlib.crc32(footer_head, crc)
        self._raw(summary_data)
        builder = RecordBuilder()
        Footer(
            summary_start=summary_start, summary_offset_start=offset_start, summary_crc=crc
        ).write(builder)
        self._raw(builder.end() + MAGIC)


def _span(times: array[int]) -> tuple[int, int]:
    """The earliest and the latest of ``times``."""
    values = np.frombuffer(times, np.uint64)
    return int(values.min()), int(values.max())


class _Group:
    """One :meth:`McapStream.group`'s writes in the open chunk: the packed values, the times."""

    def __init__(self, template: RecordTemplate, gid: int):
        self.template = template
        self.id = gid
        self.size = len(template.template)
        self.rows = bytearray()
        self.times = array("Q")
        self._template = np.frombuffer(template.template, np.uint8)
        self._width = template.values.size
        # the values' bytes as runs: (first byte in a record, in a values row, length)
        runs: list[list[int]] = []
        for d, v in zip(template.dst, template.src, strict=True):
            if runs and runs[-1][0] + runs[-1][2] == d and runs[-1][1] + runs[-1][2] == v:
                runs[-1][2] += 1
            else:
                runs.append([d, v, 1])
        self._runs = [(slice(d, d + n), slice(v, v + n)) for d, v, n in runs]
        self._channels = np.array([c for c, _ in template.offsets], np.int64)
        self._offsets = np.array([o for _, o in template.offsets], np.uint64)

    def block(self) -> memoryview:
        """The records of every write, one after the other."""
        n = len(self.times)
        block = np.empty((n, self.size), np.uint8)
        block[:] = self._template
        values = np.frombuffer(self.rows, np.uint8).reshape(n, self._width)
        for to, of in self._runs:
            block[:, to] = values[:, of]
        return block.reshape(-1).data

    def index(self, offsets: np.ndarray) -> list[tuple[int, np.ndarray]]:
        """Each channel's (log time, offset) pairs, given each write's offset in the chunk."""
        pairs = np.empty((len(self._offsets), len(offsets), 2), np.uint64)
        pairs[:, :, 0] = np.frombuffer(self.times, np.uint64)
        pairs[:, :, 1] = offsets + self._offsets[:, None]
        return [(int(c), pairs[k].reshape(-1)) for k, c in enumerate(self._channels.tolist())]

    def clear(self) -> None:
        del self.rows[:]
        del self.times[:]
