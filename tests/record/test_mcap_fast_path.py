"""The fast path of ``--record`` against a plain one: the same run written by
:class:`~waiterbt.record.mcap_recorder.McapRecorder` (message groups packed from templates,
``waiterbt/record/mcap_file.py``) and by a reference recorder -- the same topics, each
message encoded on its own by its :class:`~waiterbt.record.ros2msg.Layout` and written by
the ``mcap`` library's own :class:`mcap.writer.Writer` -- must hold the same messages in
the same order, byte for byte; and every message index entry of the fast file must point
at its message."""

from __future__ import annotations

import struct
from collections import defaultdict
from pathlib import Path
from typing import Any

import pytest

mcap_reader = pytest.importorskip("mcap.reader")
mcap_records = pytest.importorskip("mcap.records")
mcap_stream_reader = pytest.importorskip("mcap.stream_reader")
mcap_writer = pytest.importorskip("mcap.writer")
mcap_ros2_decoder = pytest.importorskip("mcap_ros2.decoder")

from waiterbt.mission import load_mission  # noqa: E402
from waiterbt.record.mcap_file import McapStream  # noqa: E402
from waiterbt.record.mcap_recorder import McapRecorder  # noqa: E402
from waiterbt.record.ros2msg import Layout, record_group, record_template, schema_text  # noqa: E402
from waiterbt.record.topics import RosTopics, split_group  # noqa: E402
from waiterbt.runtime.runner import Run, RunOptions  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
COCKTAIL = ROOT / "missions" / "cocktail.yaml"
EPOCH = 10**18


class _PlainSink:
    """A :class:`~waiterbt.record.topics.Sink` writing each message with mcap's Writer."""

    def __init__(self, writer: Any):
        self.writer = writer
        self.schemas: dict[str, int] = {}

    def channel(self, topic: str, type_name: str) -> int:
        if type_name not in self.schemas:
            data = schema_text(type_name).encode()
            self.schemas[type_name] = self.writer.register_schema(type_name, "ros2msg", data)
        return self.writer.register_channel(topic, "cdr", self.schemas[type_name])

    def message(self, channel: int, log_time_ns: int, data: bytes) -> None:
        self.writer.add_message(channel, log_time_ns, data, log_time_ns, sequence=0)

    def group(self, messages: Any) -> Any:
        return split_group(messages, self.message)


class _PlainRecorder:
    """The topics of ``--record`` written the plain way."""

    wants_transitions = True

    def __init__(self, path: Path):
        self.path = path

    def open(self, run: Any) -> None:
        self.file = self.path.open("wb")
        self.writer = mcap_writer.Writer(self.file)
        self.writer.start(profile="ros2", library="reference")
        self.topics = RosTopics(_PlainSink(self.writer), EPOCH)
        self.topics.open(run)

    def tick(self, run: Any, record: Any) -> None:
        self.topics.tick(run, record)

    def close(self, run: Any) -> None:
        self.topics.close(run)
        self.writer.finish()
        self.file.close()


def _messages(path: Path) -> list[tuple[str, int, int, int, bytes]]:
    """Every message in file order: (topic, log time, publish time, sequence, data)."""
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f)
        return [
            (channel.topic, m.log_time, m.publish_time, m.sequence, bytes(m.data))
            for _schema, channel, m in reader.iter_messages(log_time_order=False)
        ]


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    """One 40 s cocktail run recorded by both recorders, with small chunks (many of them)."""
    out = tmp_path_factory.mktemp("fast")
    fast = McapRecorder(out / "fast.mcap", epoch_ns=EPOCH)
    plain = _PlainRecorder(out / "plain.mcap")
    # both see the very same ticks: one run, two recorders
    recorders: list[Any] = [fast, plain]
    run = Run(load_mission(COCKTAIL), RunOptions(duration_s=40, recorders=recorders))
    opened = McapStream.__init__

    def small_chunks(self: McapStream, *args: Any, **kwargs: Any) -> None:
        opened(self, *args, **{**kwargs, "chunk_size": 20_000})

    McapStream.__init__ = small_chunks  # type: ignore[method-assign]
    try:
        run.execute()
    finally:
        McapStream.__init__ = opened  # type: ignore[method-assign]
    return out / "fast.mcap", out / "plain.mcap", run.ticks


def test_the_same_messages_in_the_same_order_byte_for_byte(both):
    fast, plain, ticks = both
    got, want = _messages(fast), _messages(plain)
    assert len(want) > 7 * ticks  # five topics each tick, the ranges, the guests ...
    assert {m[0] for m in want} >= {"/cmd_vel", "/world", "/ir/range_7", "/behavior_tree_log"}
    assert got == want


def test_every_message_decodes_with_mcap_ros2(both):
    fast, _plain, _ticks = both
    factory = mcap_ros2_decoder.DecoderFactory()
    decoders: dict[str, Any] = {}
    counts: dict[str, int] = defaultdict(int)
    with fast.open("rb") as f:
        reader = mcap_reader.make_reader(f)
        for schema, channel, message in reader.iter_messages():
            if channel.topic not in decoders:
                decoders[channel.topic] = factory.decoder_for("cdr", schema)
            decoders[channel.topic](message.data)
            counts[channel.topic] += 1
        summary = reader.get_summary()
    assert summary is not None and summary.statistics is not None
    by_topic = {c.topic: c.id for c in summary.channels.values()}
    stats = summary.statistics.channel_message_counts
    assert {t: stats[by_topic[t]] for t in counts} == dict(counts)
    assert len(summary.chunk_indexes) > 20  # the small chunks: many of them


def test_each_message_index_entry_points_at_its_message(both):
    fast, _plain, _ticks = both
    chunks = 0
    with fast.open("rb") as f:
        records = list(mcap_stream_reader.StreamReader(f, emit_chunks=True).records)
    chunk = None
    for record in records:
        if isinstance(record, mcap_records.Chunk):
            chunk, chunks = record, chunks + 1
            # every message of the chunk, by channel: (log time, offset), in file order
            found: dict[int, list[tuple[int, int]]] = defaultdict(list)
            at, data = 0, chunk.data
            while at < len(data):
                opcode, length = struct.unpack_from("<BQ", data, at)
                if opcode == 0x05:
                    channel, _seq, log_time = struct.unpack_from("<HIQ", data, at + 9)
                    found[channel].append((log_time, at))
                    assert chunk.message_start_time <= log_time <= chunk.message_end_time
                at += 9 + length
        elif isinstance(record, mcap_records.MessageIndex):
            assert chunk is not None
            assert record.records == found.pop(record.channel_id)
            if not found:
                chunk = None
    assert chunks > 20


def test_a_template_gives_the_encoders_bytes():
    """:func:`record_template` against :func:`record_group`'s encoder, with named stamps,
    float32s, a blob and constants between them."""
    np = pytest.importorskip("numpy")
    layouts = [
        (3, Layout().header("odom").var("dd").const("ddd", 1.5, 0.0, -2.0).var("f")),
        (7, Layout().var("d")),
        (9, Layout().count(2).time().string("map").blob(48).const("?", True).var("ff")),
    ]
    encode, offsets = record_group(layouts)
    template = record_template(layouts)
    assert template.offsets == offsets
    values = (EPOCH + 123, 1_000_000_123, 456, 0.1, -2.5e300, 3.25, 7.0, b"\x01" * 48, 1.0, 2.0)
    want = encode(*values)
    row = np.frombuffer(template.values.pack(*values), np.uint8)
    got = np.frombuffer(template.template, np.uint8).copy()
    got[template.dst] = row[template.src]
    assert got.tobytes() == want
    assert template.template != want  # the values are not in the template


def _types_of(schema_name: str, text: str) -> dict[str, Any]:
    """rosbags' own parse of a ``ros2msg`` schema: the type, then each ``MSG:`` section."""
    typesys = pytest.importorskip("rosbags.typesys")
    sections = text.split("=" * 80 + "\n")
    types = dict(typesys.get_types_from_msg(sections[0], schema_name))
    for section in sections[1:]:
        head, _, body = section.partition("\n")
        assert head.startswith("MSG: ")
        package, name = head[len("MSG: ") :].split("/")
        types.update(typesys.get_types_from_msg(body, f"{package}/msg/{name}"))
    return types


def _same(ours: Any, theirs: Any, where: str) -> None:
    """rosbags' message ``ours`` equals mcap_ros2's ``theirs``, field by field."""
    import dataclasses
    import math

    np = pytest.importorskip("numpy")
    if dataclasses.is_dataclass(ours):
        for f in dataclasses.fields(ours):
            if f.name.startswith("__") or f.name.isupper():  # the type's name, constants
                continue
            _same(getattr(ours, f.name), getattr(theirs, f.name), f"{where}.{f.name}")
    elif isinstance(ours, (list, np.ndarray)):
        assert len(ours) == len(theirs), where
        for k, (a, b) in enumerate(zip(list(ours), list(theirs), strict=True)):
            _same(a.item() if isinstance(a, np.generic) else a, b, f"{where}[{k}]")
    elif isinstance(ours, float) and math.isnan(ours):
        assert math.isnan(theirs), where
    else:
        assert ours == theirs, where


def test_a_second_reader_rosbags_decodes_the_same(both):
    """rosbags parses each channel's schema text in the file with its own .msg parser and
    decodes the CDR itself: a few messages of every topic equal what mcap_ros2 decodes."""
    typesys = pytest.importorskip("rosbags.typesys")
    fast, _plain, _ticks = both
    factory = mcap_ros2_decoder.DecoderFactory()
    store = typesys.get_typestore(typesys.Stores.EMPTY)
    picked: dict[str, list[tuple[Any, bytes]]] = defaultdict(list)
    with fast.open("rb") as f:
        for schema, channel, message in mcap_reader.make_reader(f).iter_messages():
            picked[channel.topic].append((schema, bytes(message.data)))
    assert len(picked) == 18
    registered: set[str] = set()
    for topic, messages in picked.items():
        schema = messages[0][0]
        if schema.name not in registered:
            store.register(_types_of(schema.name, schema.data.decode()))
            registered.add(schema.name)
        decode = factory.decoder_for("cdr", schema)
        n = len(messages)
        for k in sorted({0, n // 3, n // 2, n - 1}):
            data = messages[k][1]
            _same(store.deserialize_cdr(data, schema.name), decode(data), f"{topic}[{k}]")


@pytest.mark.parametrize("crc", [True, False])
def test_chunk_crcs_when_asked_for_and_zero_otherwise(tmp_path, crc):
    """With ``crc`` each chunk carries zlib's CRC-32 of its records (mcap's reader checks
    it); without, zero: "not computed" in the MCAP specification."""
    import zlib

    path = tmp_path / "crc.mcap"
    stream = McapStream(path, chunk_size=4000, crc=crc)
    channel = stream.channel(
        "/x", stream.schema("std_msgs/msg/Float64", "ros2msg", b"float64 data\n")
    )
    write = stream.group(record_template([(channel, Layout().var("d"))]))
    for k in range(1000):
        write(EPOCH + k, float(k))
    stream.close()
    with path.open("rb") as f:  # read through, the CRCs checked
        reader = mcap_stream_reader.StreamReader(f, validate_crcs=True)
        values = [r.data for r in reader.records if isinstance(r, mcap_records.Message)]
    assert len(values) == 1000
    with path.open("rb") as f:
        reader = mcap_stream_reader.StreamReader(f, emit_chunks=True)
        chunks = [r for r in reader.records if isinstance(r, mcap_records.Chunk)]
    assert len(chunks) > 5
    for chunk in chunks:
        assert chunk.uncompressed_crc == (zlib.crc32(chunk.data) if crc else 0)
