"""Shared helpers: run a mission on the simulator in-process and read what it recorded."""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import signal
import subprocess
import time
from collections.abc import Sequence
from pathlib import Path

import pytest

from waiterbt.api import is_mission_text, load_mission
from waiterbt.runtime.runner import Run, RunOptions
from waiterbt.runtime.trace import read_trace

ROOT = Path(__file__).resolve().parent.parent
MISSIONS = ROOT / "missions"

# A suite started as a background job of a non-interactive shell (`.ci/run &`) inherits
# SIGINT ignored, and so would every `waiterbt` the Ctrl-C tests start and interrupt: they
# would run to the end. Catch it here, so that the children start with the default.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


def pytest_configure(config: pytest.Config) -> None:
    # (pytest-xdist registers it too; a run without it still knows the mark)
    config.addinivalue_line("markers", "xdist_group(name): run these tests on one worker")


#: The tests that wait on the wall clock (real ROS graphs and rosbridge servers paced in real
#: time, ~20 % of a core each, about 500 s of the suite): each list runs on a worker of its
#: own (an ``xdist_group``), beside the CPU-bound tests, which never take more than the
#: machine's cores at once (:func:`pytest_runtest_protocol`). Whole modules, so that their
#: module fixtures stay on one worker; two lists of about 250 s each (CI durations).
WALL = {
    "wall-a": (
        "tests/ros/test_ros_missions.py",
        "tests/ros/test_ros_real_server.py",
        "tests/ros/test_ros_probe.py",
        "tests/ros/test_ros_profile.py",
        "tests/ros/test_ros_ranges.py",
    ),
    "wall-b": (
        "tests/ros/test_ros_faults.py",
        "tests/ros2/test_ros2_missions.py",
        "tests/ros2/test_ros2_tree_log.py",
        "tests/ros2/test_ros2_probe.py",
        "tests/ros2/test_ros2_driver.py",
        "tests/ros2/test_ros2_domains.py",
        "tests/ros2/test_ros2_robot_process.py",
    ),
}
WALL_GROUP = {path: group for group, paths in WALL.items() for path in paths}
assert all((ROOT / path).exists() for path in WALL_GROUP), "WALL names a file that is not there"


def _cores() -> int:
    return len(os.sched_getaffinity(0))


def pytest_xdist_auto_num_workers(config: pytest.Config) -> int | None:
    """``-n auto`` (README.md's test command): a worker per core for the CPU-bound tests and
    one per :data:`WALL` list. ``PYTEST_XDIST_AUTO_NUM_WORKERS`` still overrides it."""
    if os.environ.get("PYTEST_XDIST_AUTO_NUM_WORKERS"):
        return None
    return _cores() + len(WALL)


def _path(item: pytest.Item) -> str:
    """The test's file from the repository's root (absolute for a suite elsewhere)."""
    path = item.path.resolve()
    return path.relative_to(ROOT).as_posix() if path.is_relative_to(ROOT) else path.as_posix()


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under pytest-xdist's ``--dist loadgroup`` (README.md's test command), a module whose
    tests share a module-scoped fixture (the README's commands run once, a recording made
    once) runs on one worker, so that the fixture is built once, not once per worker; every
    other test goes to whichever worker is free. A module whose module fixtures are cheap and
    whose tests are long (the fuzz tests) says ``XDIST_SPREAD = True``: its tests may go to
    different workers, each building the fixtures for itself. The :data:`WALL` modules go to
    their list's group."""
    for item in items:
        wall = WALL_GROUP.get(_path(item))
        if wall is not None:
            item.add_marker(pytest.mark.xdist_group(wall))
            continue
        if getattr(item.module, "XDIST_SPREAD", False):
            continue
        info = getattr(item, "_fixtureinfo", None)
        defs = info.name2fixturedefs.values() if info is not None else ()
        if any(d and d[-1].scope == "module" for d in defs):
            item.add_marker(pytest.mark.xdist_group(item.module.__name__ if item.module else ""))


#: tests whose timing a busy second pytest-xdist worker upsets (an emulated servo on a pty
#: answering from a thread within the SDK's 34 ms packet timeout; the ROS 2 fault runs, whose
#: test robot must publish every IR range within the driver's 0.5 s staleness limit -- beside
#: a busy worker one of 20 runs saw a 0.54 s gap): while one of them runs, no other CPU-bound
#: test does (the :data:`WALL` tests, mostly waiting, may).
#: The simulator's driver tests (``test_sim.py``, ``test_simulated.py``) keep no wall-clock
#: deadline and run beside the others.
ALONE = (
    "tests/drivers/test_dynamixel.py",
    "tests/drivers/test_hardware.py",
    "tests/drivers/test_hardware_mission.py",
    "tests/drivers/test_teraranger.py",
    "tests/ros2/test_ros2_faults.py",
)
assert all((ROOT / path).exists() for path in ALONE), "ALONE names a test file that is not there"


@pytest.hookimpl(wrapper=True)
def pytest_runtest_protocol(item: pytest.Item, nextitem: pytest.Item | None):
    """Under pytest-xdist, a CPU-bound test (neither in :data:`ALONE` nor :data:`WALL`) holds
    one of as many slot lock files as the machine has cores, an :data:`ALONE` test all of
    them (its set-up, fixtures of its module included, and teardown); a :data:`WALL` test
    none. Slots are taken through a turnstile, held by an :data:`ALONE` test until it has
    every slot, so that new CPU-bound tests cannot keep it waiting (a lock file gives no
    precedence to a waiting holder)."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if worker is None:
        return (yield)
    path = _path(item)
    if path in WALL_GROUP:
        return (yield)
    shared = Path(item.config._tmp_path_factory.getbasetemp()).parent  # type: ignore[attr-defined]
    slots = [(shared / f"cpu{i}.lock").open("a") for i in range(_cores())]
    try:
        with (shared / "turnstile.lock").open("a") as gate:
            fcntl.flock(gate, fcntl.LOCK_EX)
            if path.startswith(ALONE):
                for slot in slots:
                    fcntl.flock(slot, fcntl.LOCK_EX)
            else:
                fcntl.flock(gate, fcntl.LOCK_UN)
                _take_one(slots)
        return (yield)
    finally:
        for slot in slots:
            slot.close()  # closing the file releases its lock


def _take_one(slots: list) -> None:
    """Lock whichever of ``slots`` is free first."""
    while True:
        for slot in slots:
            try:
                fcntl.flock(slot, fcntl.LOCK_EX | fcntl.LOCK_NB)
                return
            except BlockingIOError:
                continue
        time.sleep(0.01)


def npm_install(folder: Path, packages: Sequence[str], ready: Path, timeout_s: float) -> str | None:
    """``npm install --prefix FOLDER PACKAGES`` unless ``ready`` is there already: ``None``
    once it is, else why not (Node.js or npm missing, the install failing). Under a lock on
    ``FOLDER/.install.lock``, so that the pytest-xdist workers of a run (or two runs) never
    install into one folder at once: the second waits and finds it ready."""
    npm = shutil.which("npm")
    if shutil.which("node") is None or npm is None:
        return "Node.js and npm are needed"
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / ".install.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not ready.exists():
            try:
                subprocess.run(
                    [npm, "install", "--prefix", str(folder), "--no-audit", "--no-fund", *packages],
                    capture_output=True,
                    timeout=timeout_s,
                    check=True,
                )
            except (subprocess.SubprocessError, OSError) as exc:
                return f"npm could not install {' '.join(packages)}: {exc}"
    return None if ready.exists() else f"npm installed {' '.join(packages)} but {ready} is missing"


class Ran:
    """A finished run: its summary, exit code and trace."""

    def __init__(self, run: Run, result, trace_path: Path):
        self.engine_position = run.ctx.motion.position
        self.summary = result.summary
        self.exit_code = result.exit_code
        self.trace = read_trace(trace_path)
        self.trace_path = trace_path


@pytest.fixture
def run(tmp_path):
    """``run(mission_path_or_text, **RunOptions fields) -> Ran`` on the simulator."""
    counter = iter(range(1000))

    def _run(mission: str | Path, **options) -> Ran:
        n = next(counter)
        # mission text (relative paths in it: from tmp_path) or a mission file
        base = tmp_path if is_mission_text(mission) else None
        loaded = load_mission(mission, base=base)
        trace = tmp_path / f"trace_{n}.csv"
        summary = tmp_path / f"summary_{n}.json"
        r = Run(loaded, RunOptions(trace=str(trace), summary=str(summary), **options))
        result = r.execute()
        assert json.loads(summary.read_text()) == result.summary
        return Ran(r, result, trace)

    return _run


def scattered_room(rng):
    """Walls, boxes and tables scattered round the origin (a few black): a random room of
    the kernel's and the ray casting's tests."""
    import numpy as np

    from waiterbt.world.model import Box, Table, Wall, World

    objects = []
    for _ in range(6):
        a = tuple(rng.uniform(-3, 3, 2).tolist())
        b = tuple((np.asarray(a) + rng.uniform(-2, 2, 2)).tolist())
        objects.append(Wall(a, b, black=bool(rng.random() < 0.2)))
    for _ in range(3):
        c = tuple(rng.uniform(-2.5, 2.5, 2).tolist())
        objects.append(Box(c, tuple(rng.uniform(0.2, 1.0, 2).tolist())))
        c = tuple(rng.uniform(-2.5, 2.5, 2).tolist())
        objects.append(Table(c, float(rng.uniform(0.2, 0.6))))
    return World(objects=tuple(objects))
