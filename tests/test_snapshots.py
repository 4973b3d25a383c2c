"""Every mission's tree, as ``waiterbt show`` draws it, against its committed snapshot.

``pytest tests/test_snapshots.py --snapshot-update`` regenerates the snapshots after an
intended change; review the diff of ``tests/__snapshots__/`` before committing it.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from waiterbt.commands.show import render
from waiterbt.mission import build_tree, load_mission

ROOT = Path(__file__).resolve().parent.parent
MISSIONS = sorted((ROOT / "missions").glob("*.yaml"))
EXAMPLES = sorted((ROOT / "tests" / "missions" / "good").glob("*.yaml"))


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.stem)
def test_mission_tree(path, snapshot):
    assert render(build_tree(load_mission(path)), "ascii") == snapshot


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_example_tree(path, snapshot):
    assert render(build_tree(load_mission(path)), "ascii") == snapshot
