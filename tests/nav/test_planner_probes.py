"""The planner's cheap probes rule out exactly the segments GEOS's covers test would: the
visibility graph and every query's visible vertices are the same as testing every segment
whole (the speed work of issue 27 must not change a path)."""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np
import pytest
import shapely

from waiterbt.nav.planner import PathPlanner
from waiterbt.world.model import load_world
from waiterbt.world.randomise import sample_world

ROOT = Path(__file__).resolve().parents[2]
WORLDS = ROOT / "missions" / "worlds"


def _brute(planner: PathPlanner, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return shapely.covers(planner._covering, shapely.linestrings(np.stack([a, b], axis=1)))


def _cases():
    rng = np.random.default_rng(27)
    for name, seeds in (("ballroom_random.yaml", (0, 1, 2)), ("restaurants.yaml", (0,))):
        base = load_world(WORLDS / name)
        for seed in seeds:
            world = sample_world(base, seed)
            w, h = world.room if world.room is not None else (10.0, 10.0)
            people = [
                ((float(rng.uniform(0, w)), float(rng.uniform(0, h))), 0.25) for _ in range(3)
            ]
            yield f"{name}:{seed}", world, ()
            yield f"{name}:{seed}+people", world, people


@pytest.mark.parametrize(("label", "world", "extra"), list(_cases()), ids=lambda v: str(v)[:30])
def test_probed_covers_equal_covers_of_every_segment(label, world, extra):
    planner = PathPlanner(world, 0.35, extra)
    pts = np.asarray(planner.vertices, dtype=float)
    first, second = np.triu_indices(len(pts), k=1)
    a, b = pts[first], pts[second]
    got = planner._covered(a, b)
    assert np.array_equal(got, _brute(planner, a, b)), label
    assert got.any() and not got.all()
    # the graph built from the probed test is the graph of the exact test, weights included,
    # its edges in the same order (A* breaks ties by it)
    brute = nx.Graph()
    brute.add_nodes_from((i, {"xy": v}) for i, v in enumerate(planner.vertices))
    ok = _brute(planner, a, b)
    length = np.hypot(*(a - b).T)
    brute.add_edges_from(
        (int(i), int(j), {"w": float(d)}) for i, j, d in zip(first[ok], second[ok], length[ok])
    )
    assert list(planner.graph.edges(data=True)) == list(brute.edges(data=True))
    assert nx.utils.graphs_equal(planner.graph, brute)
    # queries from random points (many inside obstacles) see the same vertices
    rng = np.random.default_rng(1)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    for p in rng.uniform(lo, hi, size=(40, 2)):
        start = np.broadcast_to(p, pts.shape)
        expect = np.flatnonzero(_brute(planner, start, pts)).tolist()
        assert planner._visible_from((float(p[0]), float(p[1]))) == expect
