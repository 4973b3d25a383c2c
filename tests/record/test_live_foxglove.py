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
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest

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
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("Node.js and npm are needed to run the Foxglove client")
    folder = Path(request.config.cache.mkdir("foxglove-client"))
    modules = folder / "node_modules"
    if not (modules / "@foxglove" / "rosmsg2-serialization").is_dir():
        try:
            subprocess.run(
                [npm, "install", "--prefix", str(folder), "--no-audit", "--no-fund", *PACKAGES],
                capture_output=True,
                timeout=INSTALL_TIMEOUT_S,
                check=True,
            )
        except (subprocess.SubprocessError, OSError) as exc:
            pytest.skip(f"npm could not install the Foxglove client: {exc}")
    return modules


def test_the_open_source_foxglove_client_decodes_every_channel(tmp_path, node_modules):
    proc = subprocess.Popen(
        [sys.executable, "-m", "waiterbt", "run", str(ROOT / "missions" / "cocktail.yaml"),
         "--live", "0", "--speed", "1", "--duration", "120", "--quiet"],
        cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        line = proc.stderr.readline() if proc.stderr else ""
        match = re.match(r"live: (ws://127\.0\.0\.1:\d+) ", line)
        assert match, line
        done = subprocess.run(
            ["node", str(CLIENT), match.group(1), "5"],
            env={**os.environ, "NODE_PATH": str(node_modules)},
            capture_output=True, text=True, timeout=60,
        )  # fmt: skip
    finally:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=20)
        finally:
            if proc.poll() is None:
                proc.kill()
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
