"""Collision-free paths through the map: a visibility graph over the inflated obstacles.

The free space for the robot's centre is the room shrunk by ``inflate_m`` (the robot's
radius plus a clearance) less every object grown by ``inflate_m`` (shapely ``buffer``). The
shortest path between two points of a polygonal free space runs straight between
vertices of its outline, so the graph joins every pair of outline vertices that see each
other (the segment lies in the free space) and a query adds its two end points; networkx
finds the shortest path (A* with the straight-line distance). Round tables are grown as
polygons circumscribing the true grown disc, so a path along their edges keeps at least
``inflate_m`` from the table everywhere (``docs/navigation.md``).

shapely (GEOS) does the geometry robustly and fast (vectorised ``covers`` over all
candidate edges at once); networkx the graph search -- both well-kept, pure-dependency
libraries, in the optional ``nav`` extra.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import networkx as nx
import numpy as np
import shapely
from shapely.geometry import LineString, Point, Polygon, box
from shapely.ops import nearest_points, unary_union

from waiterbt.nav import planner_cache
from waiterbt.world.model import World
from waiterbt.world.shapes import Shape, Vec

#: segments per quarter circle of a grown corner or table
QUAD_SEGS = 4
#: how much nearer to the map than where it stands a leg out of the inflated obstacles may
#: take the robot (m): :meth:`PathPlanner.leaves_safely`
LEAVE_SLACK_M = 0.01

#: ``navigate``'s simplified paths may pass this much nearer than ``inflate_m`` (m): enough
#: to skip every other vertex of a grown polygon (a chord over two of its 16 sides dips 2.3 cm)
SHORTCUT_M = 0.03
#: a point this close to the free space's outline still counts as inside (m)
TOLERANCE_M = 1e-6
#: sample points (at 1/4, 1/2, 3/4) that rule a segment out cheaply before the exact test
_PROBES = (0.25, 0.5, 0.75)


def _circumscribed(radius: float) -> float:
    """The buffer distance whose inscribed polygon keeps ``radius`` everywhere."""
    return radius / math.cos(math.pi / (4 * QUAD_SEGS))


def core_geometry(obj: Shape) -> shapely.Geometry:
    """The shape's core (:meth:`~waiterbt.world.shapes.Shape.polygon`) as shapely geometry:
    a point, a line (a wall) or a polygon."""
    core = obj.polygon()
    if len(core) == 1:
        return Point(core[0])
    if not obj.solid or len(core) == 2:
        return LineString(core)
    return Polygon(core)


def outline_geometry(obj: Shape, quad_segs: int) -> shapely.Geometry:
    """The shape's outline as a line (a disc's with ``quad_segs`` segments a quarter)."""
    core = core_geometry(obj)
    if obj.rounding_m > 0:
        return core.buffer(obj.rounding_m, quad_segs).exterior
    return core.exterior if isinstance(core, Polygon) else core


def _grown(obj: Shape, inflate_m: float) -> shapely.Geometry:
    return core_geometry(obj).buffer(_circumscribed(obj.rounding_m + inflate_m), QUAD_SEGS)


def free_space(
    world: World, inflate_m: float, extra: Iterable[tuple[Vec, float]] = ()
) -> shapely.Geometry:
    """Where the robot's centre may be: the room shrunk, less the grown objects (and any
    ``extra`` discs (centre, radius), grown too)."""
    obstacles = [_grown(o, inflate_m) for o in world.objects]
    obstacles += [Point(c).buffer(_circumscribed(r + inflate_m), QUAD_SEGS) for c, r in extra]
    if world.room is not None:
        w, h = world.room
        area = box(inflate_m, inflate_m, w - inflate_m, h - inflate_m)
    else:
        bounds = unary_union(obstacles).bounds if obstacles else (0.0, 0.0, 0.0, 0.0)
        area = box(*bounds).buffer(100.0, join_style="mitre")
    return area.difference(unary_union(obstacles)) if obstacles else area


class PathPlanner:
    """Shortest collision-free paths in ``world`` for a disc of ``inflate_m`` (m).

    With ``shortcut_m`` the paths are simplified (:meth:`simplify`): a chord may skip
    vertices while it keeps ``inflate_m - shortcut_m``."""

    #: the buffer distance whose inscribed polygon keeps a radius (for nav/planner_cache.py)
    circumscribed = staticmethod(_circumscribed)

    def __init__(
        self,
        world: World,
        inflate_m: float,
        extra: Iterable[tuple[Vec, float]] = (),
        shortcut_m: float = 0.0,
    ):
        self.world = world
        self.inflate_m = inflate_m
        self.shortcut_m = shortcut_m
        self.extra = tuple(extra)
        self.free = free_space(world, inflate_m, self.extra)
        self._relaxed: shapely.Geometry | None = None
        self._covering = self.free.buffer(TOLERANCE_M)
        shapely.prepare(self._covering)
        # twice the tolerance: a point outside it is farther than round-off from _covering
        self._probing = self.free.buffer(2 * TOLERANCE_M)
        shapely.prepare(self._probing)
        self.vertices = self._outline_vertices()
        self.graph = planner_cache.visibility_graph(self)  # reused where exact

    # --- queries ---------------------------------------------------------------------------
    def is_free(self, p: Vec) -> bool:
        return bool(self._covering.covers(Point(p)))

    def sees(self, a: Vec, b: Vec) -> bool:
        """Does the straight segment from ``a`` to ``b`` stay in the free space?"""
        return bool(self._covering.covers(LineString([a, b]))) if a != b else self.is_free(a)

    def nearest_free(self, p: Vec) -> Vec:
        """``p`` itself if it is free, else the nearest point of the free space."""
        if self.is_free(p):
            return p
        q = nearest_points(self.free, Point(p))[0]
        return (q.x, q.y)

    def plan(self, a: Vec, b: Vec) -> list[Vec] | None:
        """The shortest free path from ``a`` to ``b`` (both included), or None.

        An ``a`` just inside an inflated obstacle (the robot stopped near a table) leaves by
        the nearest free point first; a ``b`` that is not free has no path.
        """
        if not self.is_free(b):
            return None
        path_start = [a]
        if not self.is_free(a):
            out = self.nearest_free(a)
            if not self.leaves_safely(a, out):
                return None
            a = out
            path_start.append(a)
        if self.sees(a, b):
            return _dedupe(path_start + [b])
        g = self.graph  # the two ends are added for this query and removed after it
        try:
            for name, p in (("a", a), ("b", b)):
                g.add_node(name, xy=p)
                seen = self._visible_from(p)
                g.add_edges_from((name, i, {"w": math.dist(p, self.vertices[i])}) for i in seen)

            def h(u: object, v: object) -> float:
                return math.dist(g.nodes[u]["xy"], g.nodes[v]["xy"])

            try:
                nodes = nx.astar_path(g, "a", "b", heuristic=h, weight="w")
            except (nx.NetworkXNoPath, nx.NodeNotFound):
                return None
            xy = [g.nodes[n]["xy"] for n in nodes[1:]]
        finally:
            g.remove_nodes_from(["a", "b"])
        return self.simplify(_dedupe(path_start + xy))

    def leaves_safely(self, a: Vec, out: Vec) -> bool:
        """Whether the straight leg from ``a`` (inside the inflated obstacles) to ``out``
        (the nearest free point) keeps the robot's centre as far from the map's objects and
        walls as it is at ``a``, or at least ``inflate_m``, within 1 cm (``LEAVE_SLACK_M``).

        With people in the map (``extra``) the nearest free point can lie well away, past a
        table's corner: the straight leg there cut a corner the robot stood 0.37 m from to
        0.23 m, under its radius (generated restaurant 10 of the table service, a collision).
        The people are left out here: the guard judges the leg against them."""
        leg = LineString([a, out])
        keep = min(self._body_distance(Point(a)), self.inflate_m) - LEAVE_SLACK_M
        return self._body_distance(leg) >= keep

    def leg_clearance(self, a: Vec, b: Vec) -> float:
        """The least distance (m) of the robot's centre on the straight leg ``a`` -> ``b`` to
        the map's objects' bodies and the walls (the people left out)."""
        return self._body_distance(LineString([a, b]))

    def _body_distance(self, geom: shapely.Geometry) -> float:
        """The least distance (m) of ``geom`` to the map's objects' bodies and the walls."""
        d = math.inf
        for obj in self.world.objects:
            d = min(d, core_geometry(obj).distance(geom) - obj.rounding_m)
        if self.world.room is not None:
            w, h = self.world.room
            d = min(d, box(0.0, 0.0, w, h).exterior.distance(geom))
        return d

    def simplify(self, path: list[Vec]) -> list[Vec]:
        """The path with the vertices a chord may skip while it keeps ``inflate_m`` less
        ``shortcut_m`` from everything: the grown polygons' dense vertices round a wall's
        end or a table (legs of 16 cm) become a few longer legs, which the follower takes as
        a few wider turns instead of many tiny ones it overshoots. Nothing to do without
        ``shortcut_m``."""
        if len(path) < 3 or self.shortcut_m <= 0.0:
            return path
        if self._relaxed is None:
            relaxed = free_space(self.world, self.inflate_m - self.shortcut_m, self.extra)
            self._relaxed = relaxed.buffer(TOLERANCE_M)
            shapely.prepare(self._relaxed)
        out = [path[0]]
        i = 0
        while i < len(path) - 1:
            j = len(path) - 1
            while j > i + 1 and not self._relaxed.covers(LineString([path[i], path[j]])):
                j -= 1
            out.append(path[j])
            i = j
        return out

    # --- the graph --------------------------------------------------------------------------
    def _outline_vertices(self) -> list[Vec]:
        rings: list[Sequence] = []
        polys = getattr(self.free, "geoms", [self.free])
        for poly in polys:
            if poly.is_empty:
                continue
            rings.append(poly.exterior.coords)
            rings.extend(i.coords for i in poly.interiors)
        out: list[Vec] = []
        for ring in rings:
            out.extend((float(x), float(y)) for x, y in list(ring)[:-1])
        return out

    def _covered(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Is each segment ``a[i]``-``b[i]`` ((N, 2) arrays) covered by the free space?

        Exactly ``shapely.covers(self._covering, linestrings)``, found faster: a segment with
        a probe point (:data:`_PROBES`) outside the free space grown by twice the tolerance
        cannot be covered -- the probe, off the true segment by round-off (1e-15 m), is then
        about :data:`TOLERANCE_M` from the covering -- so only the others (about a fifth in
        the ballroom) get GEOS's exact, dearer test of the whole segment.
        """
        maybe = np.ones(len(a), dtype=bool)
        d = b - a
        for f in _PROBES:
            q = a + f * d
            maybe &= shapely.contains_xy(self._probing, q[:, 0], q[:, 1])
        out = np.zeros(len(a), dtype=bool)
        which = np.flatnonzero(maybe)
        if len(which):
            lines = shapely.linestrings(np.stack([a[which], b[which]], axis=1))
            out[which] = shapely.covers(self._covering, lines)
        return out

    def _visible_from(self, p: Vec) -> list[int]:
        if not self.vertices:
            return []
        pts = np.asarray(self.vertices, dtype=float)
        start = np.broadcast_to(np.asarray(p, dtype=float), pts.shape)
        return [int(i) for i in np.flatnonzero(self._covered(start, pts))]

    def _visibility_graph(self) -> nx.Graph:
        g = nx.Graph()
        verts = self.vertices
        for i, v in enumerate(verts):
            g.add_node(i, xy=v)
        n = len(verts)
        if n < 2:
            return g
        first, second = np.triu_indices(n, k=1)
        pts = np.asarray(verts)
        ok = self._covered(pts[first], pts[second])
        length = np.hypot(*(pts[first] - pts[second]).T)
        g.add_edges_from(
            (int(a), int(b), {"w": float(w)}) for a, b, w in zip(first[ok], second[ok], length[ok])
        )
        return g


def path_length(path: Sequence[Vec]) -> float:
    return sum(math.dist(a, b) for a, b in zip(path, path[1:]))


def _dedupe(path: list[Vec]) -> list[Vec]:
    out = [path[0]]
    for p in path[1:]:
        if math.dist(p, out[-1]) > 1e-9:
            out.append(p)
    return out
