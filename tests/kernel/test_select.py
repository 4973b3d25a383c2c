"""Which path a process runs: ``WAITERBT_KERNEL`` and the ``auto`` default."""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys

import pytest

CHILD = """
import sys
import numpy as np
import waiterbt.kernel as kernel
from waiterbt.robot.profile import DEFAULT
from waiterbt.world.geometry import build_scene
from waiterbt.world.model import Wall, World
from waiterbt.world.raycast import IRArray
print(kernel.NAME, "numba" in sys.modules)
ir = IRArray(DEFAULT.ir, DEFAULT.radius_m, build_scene(World(objects=(Wall((1, -1), (1, 1)),))))
for _ in range(kernel.AUTO_AFTER + 1):
    ir.true_ranges(0.0, 0.0, np.zeros((0, 2)), np.zeros(0))
print(kernel.NAME, "numba" in sys.modules)
"""
HAS_NUMBA = importlib.util.find_spec("numba") is not None


def run(mode: str | None) -> list[str]:
    env = {k: v for k, v in os.environ.items() if k != "WAITERBT_KERNEL"}
    if mode is not None:
        env["WAITERBT_KERNEL"] = mode
    out = subprocess.run(
        [sys.executable, "-c", CHILD], env=env, capture_output=True, text=True, check=True
    )
    return out.stdout.splitlines()


def test_python_never_loads_numba():
    assert run("python") == ["python False", "python False"]


@pytest.mark.skipif(not HAS_NUMBA, reason="numba (the 'fast' extra) is not installed")
def test_numba_loads_the_kernel_at_import():
    assert run("numba") == ["numba True", "numba True"]


@pytest.mark.skipif(not HAS_NUMBA, reason="numba (the 'fast' extra) is not installed")
def test_auto_loads_it_after_enough_frames_only():
    assert run(None) == ["python False", "numba True"]
