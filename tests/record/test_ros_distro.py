"""``--record --ros-distro humble|jazzy``: a recording a reader of that distribution decodes.

Every message of every topic is decoded by ``rosbags`` with its own typestore of the
distribution (``Stores.ROS2_HUMBLE`` / ``ROS2_JAZZY``: definitions rosbags generated from
the distributions' interface packages), never with the schemas in the file. ``nav2_msgs``
is in neither store: its two types are registered here from the ``.msg`` files of
navigation2's ``humble`` and ``jazzy`` branches (Humble's ``BehaviorTreeStatusChange`` has
no ``uid``).
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import pytest

mcap_reader = pytest.importorskip("mcap.reader")
typesys = pytest.importorskip("rosbags.typesys")

from waiterbt.cli import main  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
COCKTAIL = ROOT / "missions" / "cocktail.yaml"

#: navigation2's nav2_msgs/msg/BehaviorTree{StatusChange,Log}.msg, comments left out
NAV2 = {
    "humble": {
        "nav2_msgs/msg/BehaviorTreeStatusChange": (
            "builtin_interfaces/Time timestamp\nstring node_name\n"
            "string previous_status\nstring current_status\n"
        ),
    },
    "jazzy": {
        "nav2_msgs/msg/BehaviorTreeStatusChange": (
            "builtin_interfaces/Time timestamp\nstring node_name\nuint16 uid\n"
            "string previous_status\nstring current_status\n"
        ),
    },
}
LOG = "builtin_interfaces/Time timestamp\nnav2_msgs/BehaviorTreeStatusChange[] event_log\n"
STORES = {"humble": "ROS2_HUMBLE", "jazzy": "ROS2_JAZZY"}


def typestore(distro: str):
    store = typesys.get_typestore(getattr(typesys.Stores, STORES[distro]))
    types = {}
    for name, text in {**NAV2[distro], "nav2_msgs/msg/BehaviorTreeLog": LOG}.items():
        types.update(typesys.get_types_from_msg(text, name))
    store.register(types)
    return store


def read(path: Path) -> tuple[dict[str, str], dict[str, list[bytes]], dict[str, str], dict]:
    """Each topic's type, its messages' bytes, each schema's text, the metadata."""
    types: dict[str, str] = {}
    raw: dict[str, list[bytes]] = defaultdict(list)
    schemas: dict[str, str] = {}
    with path.open("rb") as f:
        reader = mcap_reader.make_reader(f)
        metadata = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert channel.message_encoding == "cdr" and schema.encoding == "ros2msg"
            types[channel.topic] = schema.name
            schemas[schema.name] = schema.data.decode()
            raw[channel.topic].append(message.data)
    return types, raw, schemas, metadata


def record(tmp_path: Path, *distro: str) -> Path:
    out = tmp_path / f"run-{'-'.join(distro) or 'default'}.mcap"
    args = ["run", str(COCKTAIL), "--quiet", "--duration", "4", "--record", str(out)]
    code = main([*args, *(["--ros-distro", *distro] if distro else [])])
    assert code == 0
    return out


def decode_all(store, types, raw) -> tuple[dict[str, int], dict[str, str]]:
    """How many messages of each topic the store decoded; the topics it failed on, why."""
    decoded: dict[str, int] = {}
    failed: dict[str, str] = {}
    for topic, messages in raw.items():
        for data in messages:
            try:
                msg = store.deserialize_cdr(data, types[topic])
                # every byte read: a longer message than the definition is no message of it
                again = store.serialize_cdr(msg, types[topic])
                if len(again) != len(data):
                    raise ValueError(f"{len(data)} bytes, the definition takes {len(again)}")
            except Exception as exc:  # noqa: BLE001 - reported per topic
                failed.setdefault(topic, f"{type(exc).__name__}: {exc}")
            else:
                decoded[topic] = decoded.get(topic, 0) + 1
    return decoded, failed


class _Recordings(dict):
    """Each distro's recording ("": without the flag), made when first asked for."""

    def __init__(self, tmp: Path):
        super().__init__()
        self.tmp = tmp

    def __missing__(self, distro: str) -> Path:
        self[distro] = path = record(self.tmp, *([distro] if distro else []))
        return path


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    return _Recordings(tmp_path_factory.mktemp("distro"))


@pytest.mark.parametrize("distro", ["humble", "jazzy"])
def test_every_message_of_every_topic_decodes_with_that_distro_s_own_definitions(
    recordings, distro
):
    types, raw, schemas, metadata = read(recordings[distro])
    assert metadata["waiterbt"]["ros_distro"] == distro
    assert len(types) == 18  # every topic of docs/recording.md, the simulation's included
    decoded, failed = decode_all(typestore(distro), types, raw)
    assert failed == {}
    assert decoded == {topic: len(messages) for topic, messages in raw.items()}
    assert decoded["/ir/range_0"] > 10 and decoded["/behavior_tree_log"] > 1
    assert decoded["/world"] > 10


@pytest.mark.parametrize("distro", ["humble", "jazzy"])
def test_the_schemas_in_the_file_are_that_distro_s_definitions(recordings, distro):
    """Each schema in the file, parsed by rosbags, is the store's type: fields and constants
    (Jazzy's Marker has ARROW_STRIP, Humble's not; Humble's Range has no variance)."""
    _types, _raw, schemas, _metadata = read(recordings[distro])
    store = typestore(distro)
    for name, text in schemas.items():
        sections = text.split("=" * 80 + "\n")
        parsed = typesys.get_types_from_msg(sections[0], name)
        for section in sections[1:]:
            head, _, body = section.partition("\n")
            pkg, _, short = head.removeprefix("MSG: ").partition("/")
            parsed.update(typesys.get_types_from_msg(body, f"{pkg}/msg/{short}"))
        for type_name, (consts, fields) in parsed.items():
            ours = ([tuple(c) for c in consts], [tuple(f) for f in fields])
            theirs = store.fielddefs[type_name]
            assert ours == ([tuple(c) for c in theirs[0]], [tuple(f) for f in theirs[1]]), type_name


def test_the_default_is_jazzy(recordings):
    _types, _raw, default, _ = read(recordings[""])
    _types, _raw, jazzy, _ = read(recordings["jazzy"])
    assert default == jazzy
    assert "float32 variance" in default["sensor_msgs/msg/Range"]


def test_a_humble_reader_fails_on_the_jazzy_recording_s_ranges_and_tree_log(recordings):
    """Why the flag: the recording without it (Jazzy's, all there was before it) fails
    Humble's definitions on every Range (Jazzy added ``variance``) and on the tree's log
    (Jazzy added ``uid``); every other topic reads."""
    types, raw, _schemas, _ = read(recordings[""])
    decoded, failed = decode_all(typestore("humble"), types, raw)
    assert sorted(failed) == sorted([f"/ir/range_{i}" for i in range(8)] + ["/behavior_tree_log"])
    assert "/cmd_vel" in decoded and "/world" in decoded and "/odom" in decoded


def test_an_unknown_distro_is_a_usage_error(tmp_path, capsys):
    args = ["run", str(COCKTAIL), "--quiet", "--duration", "1", "--record", str(tmp_path / "x")]
    with pytest.raises(SystemExit) as exc:
        main([*args, "--ros-distro", "iron"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--ros-distro" in err and "humble" in err and "Traceback" not in err
