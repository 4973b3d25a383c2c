"""Telling furniture from people: an IR echo the map does not explain is taken for a person.

Every finite IR reading is an echo point in the map frame: the robot's believed centre plus
``radius + range`` along the sensor's bearing. An echo farther than ``explained_m`` from
every wall and every (non-black) object outline of the map is unexplained
(``docs/navigation.md``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from shapely.ops import unary_union

from waiterbt.nav.planner import PathPlanner, outline_geometry
from waiterbt.robot.corridor import Corridor
from waiterbt.world.places import NavMap
from waiterbt.world.shapes import Vec

#: a person seen at an echo is planned round as a disc of this radius (m), centred there
PERSON_RADIUS_M = 0.3
#: a path is only started when its first leg is this clear in the IR (m): above the usual
#: e-stop range (0.3 m) with room to brake
CLEAR_START_M = 0.5


def map_outlines(nav_map: NavMap) -> shapely.Geometry:
    """Every surface of the map the IR can see: the room's walls and the objects' outlines
    (black objects left out: they give no echo). Prepared for fast distance queries."""
    world = nav_map.world
    shapes = [outline_geometry(o, 16) for o in world.walls() + world.solids() if not o.black]
    outlines = unary_union(shapes)
    shapely.prepare(outlines)
    return outlines


def unexplained_mask(
    outlines: shapely.Geometry,
    here: Vec,
    ranges: Sequence[float],
    bearings_rad: np.ndarray,
    radius_m: float,
    explained_m: float,
) -> np.ndarray:
    """Which sensors of one IR frame see an echo the map does not explain (a bool per sensor).

    The echo of sensor ``i`` is ``here + (radius_m + ranges[i])`` along its bearing (map
    frame); it is unexplained when it lies farther than ``explained_m`` from every outline.
    Readings that are not finite (nothing seen, too close, dropped) are never unexplained.

    The map does not move: its distance at the centre of the echo's cell of
    :data:`CELL_M` (kept per map, :class:`_Cells`) is within half the cell's diagonal of
    the echo's own, so only an echo whose cell lies about ``explained_m`` from an outline
    is measured itself -- the same answer as measuring every echo."""
    n = len(ranges)
    out = np.zeros(n, dtype=bool)
    cells = _Cells.of(outlines)
    known = cells.cells
    cos_b, sin_b = _Cells.trig(bearings_rad)
    hx, hy = here
    # measured in one call: the echoes near explained_m, and those in a cell not yet known
    # with that cell's centre (-1 - key's place in ``fresh``)
    unsure: list[int] = []
    fresh: list[tuple[int, int]] = []
    xs: list[float] = []
    ys: list[float] = []
    for i in range(n):
        r = ranges[i]
        if r - r != 0.0:  # inf, -inf, NaN: not an echo to place
            continue
        reach = radius_m + r
        x = hx + reach * cos_b[i]
        y = hy + reach * sin_b[i]
        key = (math.floor(x / CELL_M), math.floor(y / CELL_M))
        d = known.get(key)
        if d is None:
            fresh.append(key)
        elif d - _HALF_DIAGONAL_M > explained_m:
            out[i] = True
            continue
        elif d + _HALF_DIAGONAL_M < explained_m:
            continue
        unsure.append(i)
        xs.append(x)
        ys.append(y)
    if unsure:
        for kx, ky in fresh:
            xs.append((kx + 0.5) * CELL_M)
            ys.append((ky + 0.5) * CELL_M)
        dist = shapely.distance(outlines, shapely.points(xs, ys)).tolist()
        for i, d in zip(unsure, dist):
            out[i] = d > explained_m
        cells.keep(fresh, dist[len(unsure) :])
    return out


#: the side (m) of the cells :func:`unexplained_mask` keeps a map's distance for
CELL_M = 0.1
#: half a cell's diagonal, and a hair more (m): far above the rounding of a distance in
#: a room's metres, so an echo decided by its cell is decided as its own distance would
_HALF_DIAGONAL_M = CELL_M * math.sqrt(0.5) + 1e-6


#: :meth:`_Cells.trig` by the bearings' bytes
_TRIG: dict[bytes, tuple[list[float], list[float]]] = {}


class _Cells:
    """A map's distance (``outlines``, static) at the centres of the cells of
    :data:`CELL_M` the echoes fall in, measured once a cell, and the sensors' bearings'
    cosines and sines (as NumPy gives them), for :func:`unexplained_mask`."""

    #: the last few maps' cells (every `navigate` and `seek_guest` builds its own outlines, and
    #: a sweep's worker runs one room after another)
    _maps: dict[int, _Cells] = {}
    LIMIT = 16
    #: cells kept per map before the oldest half is let go
    CELLS = 50_000

    def __init__(self, outlines: shapely.Geometry):
        self.outlines = outlines  # kept: its id stays this map's
        self.cells: dict[tuple[int, int], float] = {}

    @classmethod
    def of(cls, outlines: shapely.Geometry) -> _Cells:
        maps = cls._maps
        hit = maps.get(id(outlines))
        if hit is None:
            if len(maps) >= cls.LIMIT:
                del maps[next(iter(maps))]
            hit = maps[id(outlines)] = cls(outlines)
        return hit

    @staticmethod
    def trig(bearings_rad: np.ndarray) -> tuple[list[float], list[float]]:
        """``np.cos`` and ``np.sin`` of the bearings (rad), as floats, kept per bearings."""
        key = bearings_rad.tobytes()
        t = _TRIG.get(key)
        if t is None:
            if len(_TRIG) >= 16:
                _TRIG.clear()
            t = _TRIG[key] = (np.cos(bearings_rad).tolist(), np.sin(bearings_rad).tolist())
        return t

    def keep(self, keys: list[tuple[int, int]], distances: list[float]) -> None:
        """Keep the map's distances (m) at the centres of the cells ``keys``."""
        cells = self.cells
        if len(cells) + len(keys) > self.CELLS:
            for k in list(cells)[: len(cells) // 2]:
                del cells[k]
        cells.update(zip(keys, distances))


def unexplained_echoes(
    outlines: shapely.Geometry,
    here: Vec,
    ranges: Sequence[float],
    bearings_rad: np.ndarray,
    radius_m: float,
    explained_m: float,
) -> list[Vec]:
    """The echoes of one IR frame (``ranges``, from ``here`` in the map frame) that lie
    farther than ``explained_m`` from every outline of the map (:func:`unexplained_mask`)."""
    mask = unexplained_mask(outlines, here, ranges, bearings_rad, radius_m, explained_m)
    if not mask.any():
        return []
    reach = radius_m + np.asarray(ranges, dtype=float)[mask]
    b = bearings_rad[mask]
    pts = np.column_stack([here[0] + reach * np.cos(b), here[1] + reach * np.sin(b)])
    return [(float(x), float(y)) for x, y in pts]


def guest_in_front(
    mask: np.ndarray,
    ranges: Sequence[float],
    bearings_rad: np.ndarray,
    heading: Vec | None,
    reach_m: float,
    angle_rad: float,
) -> int | None:
    """The nearest sensor whose unexplained echo (``mask``) is within ``reach_m`` of the
    robot's rim and whose bearing is within ``angle_rad`` of ``heading`` (any bearing when
    ``heading`` is None: the robot has not moved); None if there is none."""
    best, best_r = None, reach_m
    hx, hy = heading if heading is not None else (0.0, 0.0)
    norm = math.hypot(hx, hy)
    cos_min = math.cos(angle_rad)
    for i in (int(k) for k in np.flatnonzero(mask)):
        r = float(ranges[i])
        if r > best_r:
            continue
        if norm > 0:
            a = float(bearings_rad[i])
            if (math.cos(a) * hx + math.sin(a) * hy) / norm < cos_min:
                continue
        best, best_r = i, r
    return best


def first_leg_clear(
    corridor: Corridor,
    ranges: Sequence[float],
    path: Sequence[Vec],
    need_m: float,
    spread: Sequence[bool] | None = None,
) -> bool:
    """Is the corridor along the path free for its first ``need_m`` in the IR now?

    A path planned round the people seen can still start straight at someone the IR sees
    too close to place (a guest next to the robot): such a start would only trip the
    e-stop guard. Judged as the guard judges a shared path (:meth:`Corridor.along_path`,
    the disc swept along the polyline), not along the first leg's direction: a way round
    that starts with a stub of a centimetre and then turns at a guest beside the robot was
    offered as clear and held for good (generated lounge 9 of ``bench/navigate_rooms.py``,
    `blocked for 20 s`). Unknown (NaN) counts as blocked. ``spread`` (the people, one bool
    per sensor) judges those echoes across the blind wedges beside their cones, as the
    guard does (:meth:`Corridor.along_path`).
    """
    if len(path) < 2:
        return True
    x0, y0 = path[0]
    rel = [(x - x0, y - y0) for x, y in path]
    if all(math.hypot(x, y) < 1e-9 for x, y in rel[1:]):
        return True
    free, _ = corridor.along_path(ranges, _first(rel, need_m), spread=spread)
    return free >= need_m  # False for NaN too


def _first(path: Sequence[Vec], length: float) -> list[Vec]:
    """The polyline ``path`` cut at ``length`` along it (m)."""
    out = [path[0]]
    left = length
    for (ax, ay), (bx, by) in zip(path, path[1:]):
        n = math.hypot(bx - ax, by - ay)
        if n >= left:
            f = left / n if n > 0 else 0.0
            out.append((ax + f * (bx - ax), ay + f * (by - ay)))
            return out
        out.append((bx, by))
        left -= n
    return out


#: hemmed in with no way clear for CLEAR_START_M: a shuffle of at most SHUFFLE_M (m) towards
#: the clearest way, keeping this much (m) clear ahead -- above the usual e-stop range, 0.3 m
SHUFFLE_CLEAR_M = 0.35
SHUFFLE_M = 0.1


def escape_path(
    corridor: Corridor,
    planner: PathPlanner,
    ranges: Sequence[float],
    here: Vec,
    spread: Sequence[bool] | None = None,
    room_m: float = 0.0,
    floor_m: float = 0.0,
) -> list[Vec] | None:
    """Hemmed in (no path starts clear): a short step (up to 0.3 m) in the clearest of 16
    directions whose corridor is clear for more than ``CLEAR_START_M`` and whose end the map
    leaves free; failing that, a shuffle of up to 0.1 m where the corridor is clear for more
    than 0.35 m (the guests round the robot move, and a new place may open a way); None if
    there is not even that (wait, and look again). ``spread``: as for
    :func:`first_leg_clear`. ``room_m`` (m, 0: off): no step heads into the map's furniture
    or walls -- the map must leave the way free for ``room_m`` beyond the step's end (the
    planner's inflated free space, straight on) -- a step that backs the robot against the
    bar away from the guests round it leaves it a pocket whose only way out is back through
    them (``docs/navigation.md#a-roam-never-hemmed-in``); a step past a table's corner is
    taken. A robot standing inside the planner's inflated obstacles (nearer the furniture
    than the clearance) steps only where the map keeps its centre as far from the furniture
    as it stands (:meth:`~waiterbt.nav.planner.PathPlanner.leaves_safely`): the IR's cones
    leave 28 degree gaps, and a step they judged clear took a robot standing 0.41 m from a
    pillar's face past the pillar's corner (``docs/navigation.md``). ``floor_m`` (m, 0: off):
    a step may also end inside the inflated obstacles where the map keeps the robot's centre
    at least this far from the furniture all along it (a robot pressed by guests beside a
    table, whose one clear way passes the table 12 cm off)."""
    free_here = planner.is_free(here)
    judge_room = room_m > 0.0 and free_here
    for need, longest in ((CLEAR_START_M, 0.3), (SHUFFLE_CLEAR_M, SHUFFLE_M)):
        best, best_free = None, need
        for k in range(16):
            a = 2 * math.pi * k / 16
            free = corridor.clearance(ranges, math.cos(a), math.sin(a), spread=spread)
            if free == free and free > best_free:  # NaN: unknown, never chosen
                step = min(longest, free - need + 0.1 if longest > SHUFFLE_M else free - need)
                end = (here[0] + step * math.cos(a), here[1] + step * math.sin(a))
                if judge_room:
                    on = step + room_m
                    ahead = (here[0] + on * math.cos(a), here[1] + on * math.sin(a))
                    if not planner.sees(here, ahead):
                        continue  # into the furniture: a pocket
                if (
                    planner.sees(here, end)
                    or (not free_here and planner.leaves_safely(here, end))
                    or (floor_m > 0.0 and planner.leg_clearance(here, end) >= floor_m)
                ):
                    best, best_free = (a, step), free
        if best is not None:
            a, step = best
            return [here, (here[0] + step * math.cos(a), here[1] + step * math.sin(a))]
    return None
