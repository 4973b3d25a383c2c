"""The README's test command (``-n auto --dist loadgroup``) keeps a module's module-scoped
fixtures on one worker (``tests/conftest.py`` marks such modules with ``xdist_group``).

pytest-xdist 3.8 with pytest 9 silently ignored the marks, and every worker built the
README commands' fixture for itself; this runs a small suite the way the README does and
counts the builds.
"""

from __future__ import annotations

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
    with open(os.environ["BUILDS"], "a") as f:
        f.write(os.environ.get("PYTEST_XDIST_WORKER", "none") + "\\n")
    return 1

@pytest.mark.parametrize("n", range(12))
def test_uses_it(built, n):
    assert built == 1
"""


def test_a_module_fixture_is_built_once_across_the_workers(tmp_path):
    suite = tmp_path / "tests"
    suite.mkdir()
    # the suite's own grouping hook, from tests/conftest.py
    real = str(ROOT / "tests" / "conftest.py")
    (suite / "conftest.py").write_text(
        "import importlib.util\n"
        f"spec = importlib.util.spec_from_file_location('suite_conftest', {real!r})\n"
        "real = importlib.util.module_from_spec(spec)\n"
        "spec.loader.exec_module(real)\n"
        "pytest_collection_modifyitems = real.pytest_collection_modifyitems\n"
    )
    (suite / "test_shared.py").write_text(MODULE)
    builds = tmp_path / "builds.txt"
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-p",
            "no:cacheprovider",
            "-n",
            "2",
            "--dist",
            "loadgroup",
            "-q",
            "tests",
        ],
        cwd=tmp_path,
        env={"BUILDS": str(builds), "PATH": "/usr/bin:/bin", "PYTHONPATH": str(ROOT)},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert "12 passed" in done.stdout, done.stdout
    assert len(builds.read_text().split()) == 1, builds.read_text()
