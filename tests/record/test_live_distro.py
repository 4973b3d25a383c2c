"""``--live --ros-distro humble``: the channels have Humble's schemas and their messages
decode with rosbags' own Humble definitions (not the schemas sent)."""

from __future__ import annotations

import pytest

from tests.record.live_helpers import live_run, receive

pytest.importorskip("websockets.sync.client")
pytest.importorskip("foxglove")
typesys = pytest.importorskip("rosbags.typesys")

WANTED = ("/ir/range_0", "/cmd_vel")


def test_live_serves_humble_schemas_and_messages(tmp_path):
    store = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)

    def decode(channel: dict, data: bytes):
        kind = channel["schemaName"]
        msg = store.deserialize_cdr(data, kind)
        assert len(store.serialize_cdr(msg, kind)) == len(data)  # every byte read
        return msg

    with live_run("--ros-distro", "humble", "--summary", str(tmp_path / "s.json")) as url:
        topics, got = receive(url, WANTED, decode)
    assert "float32 variance" not in topics["/ir/range_0"]["schema"]
    assert "float32 range\n" in topics["/ir/range_0"]["schema"]
    log = topics["/behavior_tree_log"]["schema"]
    assert "MSG: nav2_msgs/BehaviorTreeStatusChange\n" in log and "uid" not in log
    assert got["/ir/range_0"][0].radiation_type == 1  # INFRARED
