"""Helpers for the ros2 driver's tests: a DDS graph of our own on loopback, and the test robot
(``tests/ros2/robot_node.py``) as a subprocess on it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ROOT / "robots"
NODE = Path(__file__).with_name("robot_node.py")


#: the ROS_DOMAIN_IDs the tests take: a range other graphs on the machine are unlikely to use
DOMAINS = range(40, 100)


def domain_id(worker: int | None = None, workers: int | None = None, pid: int | None = None) -> int:
    """A ROS_DOMAIN_ID for this test process. Worker ``k`` of ``n`` (pytest-xdist's
    ``PYTEST_XDIST_WORKER`` ``gwK`` and ``PYTEST_XDIST_WORKER_COUNT``) takes the ids of
    :data:`DOMAINS` that are ``k`` modulo ``n``, so no two workers of one run share a graph;
    which of them, the process id picks (another run beside this one most likely picks
    another)."""
    if worker is None:
        worker = int(os.environ.get("PYTEST_XDIST_WORKER", "gw0").removeprefix("gw") or 0)
    if workers is None:
        workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
    workers = max(1, min(workers, len(DOMAINS)))
    slots = len(DOMAINS) // workers
    return DOMAINS[((os.getpid() if pid is None else pid) % slots) * workers + worker % workers]


@pytest.fixture(autouse=True)
def ros_graph(monkeypatch: pytest.MonkeyPatch) -> int:
    """Every test here on its own domain, discovery on this machine only."""
    pytest.importorskip("rclpy")
    domain = domain_id()
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    return domain


class RobotProcess:
    """``tests/ros2/robot_node.py`` in a subprocess; ``stop()`` returns its last state."""

    def __init__(self, world: Path, profile: Path, state: Path, *options: str):
        self.state_path = state
        env = dict(os.environ)
        self.proc = subprocess.Popen(
            [sys.executable, str(NODE), "--world", str(world), "--profile", str(profile),
             "--state", str(state), *options],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE,
            text=True,
        )  # fmt: skip
        deadline = time.monotonic() + 20
        while not state.exists():
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"the test robot did not start: {self.stop_err()}")
            time.sleep(0.02)

    def stop_err(self) -> str:
        self.proc.kill()
        return self.proc.communicate(timeout=10)[1]

    def state(self) -> dict[str, Any]:
        return json.loads(self.state_path.read_text())

    def stop(self) -> dict[str, Any]:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.state()

    def __enter__(self) -> RobotProcess:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.stop()
