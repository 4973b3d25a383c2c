"""The ``--live`` tests' shared mechanics: a simulated cocktail serving on a free port of
127.0.0.1, and a Foxglove WebSocket client that subscribes to some topics and decodes a
message of each (``tests/record/test_live.py``, ``test_live_distro.py``,
``test_live_foxglove.py``)."""

from __future__ import annotations

import json
import os
import re
import signal
import struct
import subprocess
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]


@contextmanager
def live_run(*options: str, speed: str = "2") -> Iterator[str]:
    """``waiterbt run missions/cocktail.yaml --live 0 --speed SPEED --duration 120 --quiet
    OPTIONS`` in a subprocess: yields the ``ws://`` url it serves on; stops it with SIGINT
    at the end, and it must exit 0 or 130."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "waiterbt", "run", str(ROOT / "missions" / "cocktail.yaml"),
         "--live", "0", "--speed", speed, "--duration", "120", "--quiet", *options],
        cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        line = proc.stderr.readline() if proc.stderr else ""
        match = re.match(r"live: (ws://127\.0\.0\.1:\d+) ", line)
        assert match, line
        yield match.group(1)
    finally:
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
        try:
            assert proc.wait(timeout=20) in (0, 130)
        finally:
            if proc.poll() is None:
                proc.kill()


def receive(
    url: str, wanted: Sequence[str], decode: Callable[[dict, bytes], Any]
) -> tuple[dict[str, dict], dict[str, list]]:
    """Subscribe (``foxglove.sdk.v1``) to the ``wanted`` topics as they are advertised and
    ``decode(channel, payload)`` their messages until each has one, within 30 s: (every
    advertised channel by topic, the decoded messages by topic)."""
    from websockets.sync.client import connect

    channels: dict[int, dict] = {}
    subscribed: dict[int, dict] = {}
    got: dict[str, list] = {topic: [] for topic in wanted}
    with connect(url, subprotocols=["foxglove.sdk.v1"], open_timeout=10) as ws:
        assert ws.subprotocol == "foxglove.sdk.v1"
        deadline = time.monotonic() + 30
        while not all(got.values()):
            assert time.monotonic() < deadline, f"got {[(k, len(v)) for k, v in got.items()]}"
            frame = ws.recv(timeout=10)
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg["op"] == "advertise":
                    channels.update({c["id"]: c for c in msg["channels"]})
                    new = [c for c in msg["channels"] if c["topic"] in wanted]
                    subs = [{"id": 100 + c["id"], "channelId": c["id"]} for c in new]
                    subscribed.update({100 + c["id"]: c for c in new})
                    if subs:
                        ws.send(json.dumps({"op": "subscribe", "subscriptions": subs}))
                continue
            # a binary MessageData frame: opcode 1, subscription id, log time, payload
            opcode, sub_id, _log_time = struct.unpack_from("<BIQ", frame)
            assert opcode == 1
            channel = subscribed[sub_id]
            got[channel["topic"]].append(decode(channel, frame[13:]))
    return {c["topic"]: c for c in channels.values()}, got
