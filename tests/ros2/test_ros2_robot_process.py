"""The test robot's subprocess (``tests/ros2/conftest.py``): a node that writes more on
stderr than a pipe holds goes on running, and what it wrote can be shown."""

from __future__ import annotations

import pytest

from tests.ros2 import conftest
from tests.ros2.conftest import RobotProcess

#: 256 KiB on stderr (a pipe holds 64 KiB), then the state file, then it waits for SIGTERM
CHATTY = """\
import json, os, signal, sys, time
state = sys.argv[sys.argv.index("--state") + 1]
sys.stderr.write("chatty node\\n" + "x" * 256 * 1024 + "\\n")
sys.stderr.flush()
with open(state + ".new", "w") as f:  # (whole, as robot_node.py writes it)
    json.dump({"said": True}, f)
os.replace(state + ".new", state)
signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))
while True:
    time.sleep(0.05)
"""


def test_a_node_saying_more_than_a_pipe_holds_starts_and_is_heard(tmp_path, monkeypatch):
    node = tmp_path / "chatty_node.py"
    node.write_text(CHATTY)
    monkeypatch.setattr(conftest, "NODE", node)
    state = tmp_path / "state.json"
    try:
        bot = RobotProcess(tmp_path / "w.yaml", tmp_path / "p.yaml", state)
    except RuntimeError as exc:  # (the old pipe: blocked at its write, no state in 20 s)
        pytest.fail(f"the node did not start: {str(exc)[:200]}")
    with bot:
        assert bot.state() == {"said": True}
    assert bot.proc.returncode == 0
    assert bot.stderr_text().startswith("chatty node\n")
    assert len(bot.stderr_text()) > 256 * 1024
