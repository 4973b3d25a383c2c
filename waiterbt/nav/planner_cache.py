"""The visibility graph of a :class:`~waiterbt.nav.planner.PathPlanner`, reused where that is
provably exact (issue 27, ``docs/benchmarks.md``).

``navigate`` builds a planner that keeps off the people it sees each time it plans, and a
build is almost all the visibility graph: every pair of the free space's outline vertices
tested for a covered segment (~15,000 pairs in the ballroom). Two reuses give the *same*
graph -- the same vertices, edges, weights and insertion order -- as a build from scratch:

1. **The same free space.** A planner of the same room, objects, inflation and extra discs
   has the same free space, so the same graph: it is shared (a query adds its two end
   points and removes them after, so the graph is unchanged between queries).
2. **People added to a known map.** With people, the free space is the map's less the
   people's grown polygons. Whether a segment is covered depends only on its two end
   points and on the covering near the segment. For a pair of vertices that are vertices
   of the map's graph too (the same coordinates, bit for bit): a segment the map's
   covering does not cover is not covered by the smaller one with people either; a segment
   it covers that passes farther than :data:`MARGIN_M` from every person's grown polygon
   (beyond the circle that circumscribes it) sees the same covering near it as in the map
   without people, so it is covered. Every other pair (a person's own vertices, a covered
   segment near a person) gets the exact test, as before. (The overlay that takes the
   people out rounds only the points where their outlines cross the map's, by ~1e-15 m,
   far inside the covering's 1e-6 m tolerance.)

``WAITERBT_PLANNER_CACHE=0`` turns both off (every graph built from scratch), for the test
that compares the two (``tests/nav/test_planner_cache.py``).
"""

from __future__ import annotations

import os
from collections import OrderedDict
from typing import Any, Protocol

import networkx as nx
import numpy as np


class PathPlanner(Protocol):
    """What this module reads of a :class:`waiterbt.nav.planner.PathPlanner` (a protocol,
    not an import: the planner imports this module, and the architecture test counts even a
    ``TYPE_CHECKING`` import as a cycle)."""

    world: Any
    inflate_m: float
    extra: tuple
    vertices: list[tuple[float, float]]

    def _visibility_graph(self) -> nx.Graph: ...

    def _covered(self, a: np.ndarray, b: np.ndarray) -> np.ndarray: ...

    def circumscribed(self, radius: float) -> float: ...


#: a segment this much farther than a person's circumscribing circle keeps its map answer (m)
MARGIN_M = 0.01
#: free spaces whose graphs are kept (per process)
KEEP = 16


class _Entry:
    """One free space's graph and the pair answers it was built from."""

    def __init__(self, vertices: list[tuple[float, float]], ok: np.ndarray, graph: nx.Graph):
        self.vertices = vertices
        self.index = {v: i for i, v in enumerate(vertices)}
        self.ok = ok  # (n, n) bool, symmetric: is the segment i-j covered
        self.graph = graph


_CACHE: OrderedDict[Any, _Entry] = OrderedDict()


def enabled() -> bool:
    return os.environ.get("WAITERBT_PLANNER_CACHE", "1") != "0"


def clear() -> None:
    _CACHE.clear()


def _key(planner: PathPlanner, extra: tuple) -> Any:
    world = planner.world
    return (world.room, world.objects, planner.inflate_m, extra)


def visibility_graph(planner: PathPlanner) -> nx.Graph:
    """``planner``'s visibility graph: :meth:`PathPlanner._visibility_graph`, reused where
    exact (the module's docstring)."""
    if not enabled():
        return planner._visibility_graph()
    key = _key(planner, planner.extra)
    entry = _CACHE.get(key)
    if entry is not None and entry.vertices == planner.vertices:
        _CACHE.move_to_end(key)
        return entry.graph
    base = _CACHE.get(_key(planner, ())) if planner.extra else None
    graph, ok = _build(planner, base)
    if not planner.extra:
        _CACHE[key] = _Entry(list(planner.vertices), ok, graph)
        while len(_CACHE) > KEEP:
            _CACHE.popitem(last=False)
    return graph


def _far_from_people(planner: PathPlanner, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Is each segment ``a[i]``-``b[i]`` farther than :data:`MARGIN_M` from every extra
    disc's grown polygon (inside the circle of radius ``circumscribed(r + inflate)``)?"""
    far = np.ones(len(a), dtype=bool)
    d = b - a
    dd = np.einsum("ij,ij->i", d, d)
    safe = np.where(dd > 0.0, dd, 1.0)
    for c, r in planner.extra:
        reach = planner.circumscribed(r + planner.inflate_m) + MARGIN_M
        ca = np.asarray(c, dtype=float) - a
        t = np.clip(np.einsum("ij,ij->i", ca, d) / safe, 0.0, 1.0)
        gap = ca - t[:, None] * d
        far &= np.einsum("ij,ij->i", gap, gap) > reach * reach
    return far


def _build(planner: PathPlanner, base: _Entry | None) -> tuple[nx.Graph, np.ndarray]:
    """The graph as :meth:`PathPlanner._visibility_graph` builds it (same nodes, edges,
    weights, order), and the (n, n) pair answers; pairs ``base`` answers exactly are not
    tested again."""
    g = nx.Graph()
    verts = planner.vertices
    for i, v in enumerate(verts):
        g.add_node(i, xy=v)
    n = len(verts)
    ok_matrix = np.zeros((n, n), dtype=bool)
    if n < 2:
        return g, ok_matrix
    first, second = np.triu_indices(n, k=1)
    pts = np.asarray(verts)
    a, b = pts[first], pts[second]
    if base is None:
        ok = planner._covered(a, b)
    else:
        where = np.array([base.index.get(v, -1) for v in verts], dtype=np.intp)
        known = np.flatnonzero((where[first] >= 0) & (where[second] >= 0))
        was = base.ok[where[first[known]], where[second[known]]]
        # not covered without the people: not covered with them (a smaller free space)
        ok = np.zeros(len(first), dtype=bool)
        maybe = np.ones(len(first), dtype=bool)
        maybe[known[~was]] = False
        # covered without them and far from them all: covered
        kept = known[was]
        far = _far_from_people(planner, a[kept], b[kept])
        ok[kept[far]] = True
        maybe[kept[far]] = False
        test = np.flatnonzero(maybe)
        if len(test):
            ok[test] = planner._covered(a[test], b[test])
    ok_matrix[first, second] = ok
    ok_matrix[second, first] = ok
    length = np.hypot(*(a - b).T)
    g.add_edges_from(
        (int(i), int(j), {"w": float(w)}) for i, j, w in zip(first[ok], second[ok], length[ok])
    )
    return g, ok_matrix
