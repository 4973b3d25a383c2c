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


#: how much of a test robot's stderr a failed test's report shows (its end)
SHOWN = 20_000
#: the test robots started in the test running now (their stderr goes to its report on failure)
STARTED: list[RobotProcess] = []


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item: pytest.Item, call: pytest.CallInfo[None]):
    """A failed test's report shows what its test robots wrote on stderr."""
    report = yield
    # (pytest imports this file as ``ros2.conftest``, the tests as ``tests.ros2.conftest``)
    lists = {id(m.STARTED): m.STARTED for m in _these_modules()}.values()
    if report.failed:
        bots = [bot for started in lists for bot in started]
        for n, bot in enumerate(bots):
            said = bot.stderr_text()
            cut = f"(the last {SHOWN} of {len(said)} characters)\n" if len(said) > SHOWN else ""
            report.sections.append((f"test robot {n} stderr", cut + said[-SHOWN:]))
    if call.when == "teardown":
        for started in lists:
            started.clear()
    return report


def _these_modules() -> list[Any]:
    names = (__name__, "tests.ros2.conftest")
    return [sys.modules[n] for n in names if hasattr(sys.modules.get(n), "STARTED")]


class RobotProcess:
    """``tests/ros2/robot_node.py`` in a subprocess; ``stop()`` returns its last state. Its
    stderr goes to a file beside the state (``STATE.stderr``), never to a pipe nobody reads:
    a node that says much would fill it and stop at its next write."""

    def __init__(self, world: Path, profile: Path, state: Path, *options: str):
        self.state_path = state
        self.stderr_path = state.with_name(state.name + ".stderr")
        env = dict(os.environ)
        with self.stderr_path.open("w") as err:
            self.proc = subprocess.Popen(
                [sys.executable, str(NODE), "--world", str(world), "--profile", str(profile),
                 "--state", str(state), *options],
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=err,
                text=True,
            )  # fmt: skip
        STARTED.append(self)
        deadline = time.monotonic() + 20
        while not state.exists():
            if self.proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"the test robot did not start: {self.stop_err()}")
            time.sleep(0.02)

    def stderr_text(self) -> str:
        """What the node has written on stderr so far."""
        return self.stderr_path.read_text(errors="replace")

    def stop_err(self) -> str:
        self.proc.kill()
        self.proc.wait(timeout=10)
        return self.stderr_text()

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
