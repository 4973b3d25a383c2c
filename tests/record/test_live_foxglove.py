"""``--live`` with the clients users use: the open-source Foxglove client
(``@foxglove/ws-protocol`` from npm, as Lichtblick uses it; it asks for the subprotocol
``foxglove.websocket.v1``) subscribes to every channel, and Foxglove's own ROS 2 reader
(``@foxglove/rosmsg`` + ``@foxglove/rosmsg2-serialization``) decodes every message.

The packages are installed with npm, at the versions below, into pytest's cache folder on
first use (as the yaml-language-server test does); the test is skipped, with the reason, where
Node.js or npm is missing or the install fails.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

from tests.conftest import npm_install
from tests.record.live_helpers import live_run

pytest.importorskip("foxglove")

ROOT = Path(__file__).resolve().parents[2]
CLIENT = Path(__file__).with_name("foxglove_client.js")
#: the npm packages the test runs, pinned
PACKAGES = (
    "@foxglove/ws-protocol@0.8.0",
    "ws@8.23.4",
    "@foxglove/rosmsg@5.0.5",
    "@foxglove/rosmsg2-serialization@3.1.0",
)
INSTALL_TIMEOUT_S = 300


@pytest.fixture(scope="module")
def node_modules(request) -> Path:
    folder = Path(request.config.cache.mkdir("foxglove-client"))
    modules = folder / "node_modules"
    ready = modules / "@foxglove" / "rosmsg2-serialization"
    why_not = npm_install(folder, PACKAGES, ready, INSTALL_TIMEOUT_S)
    if why_not:
        pytest.skip(f"the Foxglove client: {why_not}")
    return modules


def test_the_open_source_foxglove_client_decodes_every_channel(tmp_path, node_modules):
    with live_run(speed="1") as url:
        done = subprocess.run(
            ["node", str(CLIENT), url, "5"],
            env={**os.environ, "NODE_PATH": str(node_modules)},
            capture_output=True, text=True, timeout=60,
        )  # fmt: skip
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out["protocol"] == "foxglove.websocket.v1"
    assert out["errors"] == []
    topics = {topic for topic, _, _ in out["channels"]}
    assert {"/cmd_vel", "/odom", "/tf", "/tf_static", "/behavior_tree", "/behavior_tree_log",
            "/glass/slosh", "/world", *(f"/ir/range_{i}" for i in range(8))} <= topics  # fmt: skip
    assert all(encoding == "cdr" for _, encoding, _ in out["channels"])
    # every channel but the events (a run may have none in 5 s) came and decoded
    quiet = topics - set(out["decoded"])
    assert quiet <= {"/waiterbt/events"}, quiet
    decoded = out["decoded"]
    assert abs(decoded["/cmd_vel"]["first"]["linear"]["x"]) <= 0.1
    first_range = decoded["/ir/range_0"]["first"]
    assert first_range["radiation_type"] == 1 and first_range["max_range"] == pytest.approx(1.2)
    assert decoded["/behavior_tree_log"]["count"] >= 1
    statuses = {e["current_status"] for e in decoded["/behavior_tree_log"]["first"]["event_log"]}
    assert statuses <= {"IDLE", "RUNNING", "SUCCESS", "FAILURE"}
    assert decoded["/odom"]["count"] >= 40  # 20 Hz for most of 5 s
