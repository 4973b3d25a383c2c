"""The README's test command (``-n auto --dist loadgroup``) as ``tests/conftest.py`` sets it
up: a module's module-scoped fixtures stay on one worker (it marks such modules with
``xdist_group``; pytest-xdist 3.8 with pytest 9 silently ignored the marks, and every worker
built the README commands' fixture for itself), and the CPU-bound tests never run more at
once than there are cores, however many workers. Each runs a small suite with the suite's
own hooks and counts.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("xdist")

ROOT = Path(__file__).resolve().parent.parent

MODULE = """
import os
import pytest

@pytest.fixture(scope="module")
def built():
    with open(os.environ["OUT"], "a") as f:
        f.write(os.environ.get("PYTEST_XDIST_WORKER", "none") + "\\n")
    return 1

@pytest.mark.parametrize("n", range(12))
def test_uses_it(built, n):
    assert built == 1
"""


def _suite(tmp_path: Path, module: str) -> Path:
    suite = tmp_path / "tests"
    suite.mkdir()
    # the suite's own grouping and locking hooks, from tests/conftest.py
    real = str(ROOT / "tests" / "conftest.py")
    (suite / "conftest.py").write_text(
        "import importlib.util\n"
        f"spec = importlib.util.spec_from_file_location('suite_conftest', {real!r})\n"
        "real = importlib.util.module_from_spec(spec)\n"
        "spec.loader.exec_module(real)\n"
        "pytest_collection_modifyitems = real.pytest_collection_modifyitems\n"
        "pytest_runtest_protocol = real.pytest_runtest_protocol\n"
    )
    (suite / "test_it.py").write_text(module)
    return suite


def _run(tmp_path: Path, workers: int, out: Path) -> str:
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-n", str(workers)]
        + ["--dist", "loadgroup", "-q", "tests"],
        cwd=tmp_path,
        env={"OUT": str(out), "PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return done.stdout


def test_a_module_fixture_is_built_once_across_the_workers(tmp_path):
    _suite(tmp_path, MODULE)
    builds = tmp_path / "builds.txt"
    assert "12 passed" in _run(tmp_path, 2, builds)
    assert len(builds.read_text().split()) == 1, builds.read_text()


BUSY = """
import os, time
import pytest

@pytest.mark.parametrize("n", range(8))
def test_busy(n):
    start = time.monotonic()
    time.sleep(0.4)
    with open(os.environ["OUT"], "a") as f:
        f.write(f"{start} {time.monotonic()}\\n")
"""


def test_cpu_bound_tests_never_outnumber_the_cores(tmp_path):
    # -n auto gives a worker per core and one per wall-clock list (tests/conftest.py); the
    # CPU-bound tests on them share as many slots as there are cores
    cores = len(os.sched_getaffinity(0))
    _suite(tmp_path, BUSY)
    spans = tmp_path / "spans.txt"
    assert "8 passed" in _run(tmp_path, cores + 2, spans)
    intervals = [tuple(map(float, line.split())) for line in spans.read_text().splitlines()]
    most = max(sum(1 for a, b in intervals if a <= t < b) for t, _ in intervals)
    assert most <= cores, intervals
