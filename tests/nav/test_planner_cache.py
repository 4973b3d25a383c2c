"""The planner's reused visibility graphs (``waiterbt/nav/planner_cache.py``) are the graphs a
build from scratch gives: same vertices, edges, weights and insertion order (A* breaks ties
by it), for the map alone and with people seen anywhere -- in the open, against tables and
walls, in clusters -- so ``navigate``'s paths do not change (issue 27)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from waiterbt.nav import planner_cache
from waiterbt.nav.planner import SHORTCUT_M, PathPlanner
from waiterbt.world.model import load_world
from waiterbt.world.randomise import sample_world

ROOT = Path(__file__).resolve().parents[2]
WORLDS = ROOT / "missions" / "worlds"


def _same(got, want) -> None:
    assert list(got.nodes(data=True)) == list(want.nodes(data=True))
    assert list(got.edges(data=True)) == list(want.edges(data=True))
    for node in want:  # each neighbourhood in the same order too
        assert list(got.adj[node].items()) == list(want.adj[node].items())


def _people(rng, world, n):
    w, h = world.room if world.room is not None else (10.0, 10.0)
    near = [o.polygon()[0] for o in world.objects]  # some right at an object's corner
    out = []
    for k in range(n):
        if k % 2 and near:
            x, y = near[int(rng.integers(len(near)))]
            c = (float(x + rng.normal(0, 0.3)), float(y + rng.normal(0, 0.3)))
        else:
            c = (float(rng.uniform(0, w)), float(rng.uniform(0, h)))
        out.append((c, 0.3))
    if n >= 3:  # two people nearly on top of each other
        (x, y), r = out[0]
        out.append(((x + 0.05, y - 0.02), r))
    return out


@pytest.mark.parametrize(
    ("name", "seed"),
    [("ballroom.yaml", 0), ("ballroom_random.yaml", 1), ("restaurants.yaml", 0), ("room.yaml", 0)],
)
def test_reused_graphs_equal_graphs_built_from_scratch(name, seed):
    world = sample_world(load_world(WORLDS / name), seed)
    rng = np.random.default_rng(seed + 27)
    planner_cache.clear()
    static = PathPlanner(world, 0.4, shortcut_m=SHORTCUT_M)
    _same(static.graph, static._visibility_graph())
    again = PathPlanner(world, 0.4)  # the same free space: the same graph, shared
    assert again.graph is static.graph
    reused = 0
    for n in (1, 2, 3, 4, 5, 2, 3, 4):
        extra = _people(rng, world, n)
        planner = PathPlanner(world, 0.4, extra, SHORTCUT_M)
        _same(planner.graph, planner._visibility_graph())
        reused += planner.graph is not static.graph
    assert reused == 8
    # a different inflation is another free space: built afresh, and right
    other = PathPlanner(world, 0.35, _people(rng, world, 3))
    _same(other.graph, other._visibility_graph())


def test_off_builds_every_graph(monkeypatch):
    monkeypatch.setenv("WAITERBT_PLANNER_CACHE", "0")
    world = load_world(WORLDS / "ballroom.yaml")
    a, b = PathPlanner(world, 0.4), PathPlanner(world, 0.4)
    assert a.graph is not b.graph
    _same(a.graph, b.graph)


def test_people_reuse_the_maps_answers(monkeypatch):
    """With the map's graph known, a build with people tests far fewer pairs."""
    world = load_world(WORLDS / "ballroom.yaml")
    planner_cache.clear()
    PathPlanner(world, 0.4)
    tested: list[int] = []
    covered = PathPlanner._covered

    def counting(self, a, b):
        tested.append(len(a))
        return covered(self, a, b)

    monkeypatch.setattr(PathPlanner, "_covered", counting)
    planner = PathPlanner(world, 0.4, [((6.0, 4.0), 0.3)])
    n = len(planner.vertices)
    assert 0 < tested[0] < n * (n - 1) // 2 // 2
