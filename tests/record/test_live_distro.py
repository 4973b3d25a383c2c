"""``--live --ros-distro humble``: the channels have Humble's schemas and their messages
decode with rosbags' own Humble definitions (not the schemas sent)."""

from __future__ import annotations

import json
import os
import re
import signal
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

ws_client = pytest.importorskip("websockets.sync.client")
pytest.importorskip("foxglove")
typesys = pytest.importorskip("rosbags.typesys")

ROOT = Path(__file__).resolve().parents[2]
WANTED = ("/ir/range_0", "/cmd_vel")


def test_live_serves_humble_schemas_and_messages(tmp_path):
    proc = subprocess.Popen(
        [sys.executable, "-m", "waiterbt", "run", str(ROOT / "missions" / "cocktail.yaml"),
         "--live", "0", "--speed", "2", "--duration", "120", "--quiet",
         "--ros-distro", "humble", "--summary", str(tmp_path / "s.json")],
        cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        line = proc.stderr.readline() if proc.stderr else ""
        match = re.match(r"live: ws://127\.0\.0\.1:(\d+) ", line)
        assert match, line
        store = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)
        channels: dict[int, dict] = {}
        subscribed: dict[int, dict] = {}
        got: dict[str, list] = {topic: [] for topic in WANTED}
        with ws_client.connect(
            f"ws://127.0.0.1:{match.group(1)}", subprotocols=["foxglove.sdk.v1"], open_timeout=10
        ) as ws:
            deadline = time.monotonic() + 30
            while not all(got.values()):
                assert time.monotonic() < deadline, f"got {[(k, len(v)) for k, v in got.items()]}"
                frame = ws.recv(timeout=10)
                if isinstance(frame, str):
                    msg = json.loads(frame)
                    if msg["op"] == "advertise":
                        channels.update({c["id"]: c for c in msg["channels"]})
                        new = [c for c in msg["channels"] if c["topic"] in WANTED]
                        subs = [{"id": 100 + c["id"], "channelId": c["id"]} for c in new]
                        subscribed.update({100 + c["id"]: c for c in new})
                        if subs:
                            ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                    continue
                opcode, sub_id, _log_time = struct.unpack_from("<BIQ", frame)
                assert opcode == 1
                channel = subscribed[sub_id]
                data = frame[13:]
                kind = channel["schemaName"]
                msg = store.deserialize_cdr(data, kind)
                assert len(store.serialize_cdr(msg, kind)) == len(data)  # every byte read
                got[channel["topic"]].append(msg)
        topics = {c["topic"]: c for c in channels.values()}
        assert "float32 variance" not in topics["/ir/range_0"]["schema"]
        assert "float32 range\n" in topics["/ir/range_0"]["schema"]
        log = topics["/behavior_tree_log"]["schema"]
        assert "MSG: nav2_msgs/BehaviorTreeStatusChange\n" in log and "uid" not in log
        assert got["/ir/range_0"][0].radiation_type == 1  # INFRARED
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        try:
            assert proc.wait(timeout=20) in (0, 130)
        finally:
            if proc.poll() is None:
                proc.kill()
