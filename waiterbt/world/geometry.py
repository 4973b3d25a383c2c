"""Static geometry of a world as NumPy arrays, built once when a world is opened.

- segments (walls and box edges) and discs (tables), each with a ``black`` flag;
- a clearance field: on a square grid, the distance from each cell centre to the nearest
  static solid (0 inside a box or table and outside the room), capped at ``cap_m``. Guests
  use it to stay off the furniture, and the robot's collision test uses it to skip the exact
  sweep when nothing is near.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from waiterbt.world.model import World


@dataclass(frozen=True)
class Scene:
    """Arrays of a world's static shapes (metres, world frame)."""

    seg_a: np.ndarray  # (S, 2) segment starts
    seg_b: np.ndarray  # (S, 2) segment ends
    seg_black: np.ndarray  # (S,) bool
    disc_c: np.ndarray  # (D, 2) disc centres
    disc_r: np.ndarray  # (D,) disc radii
    disc_black: np.ndarray  # (D,) bool


def build_scene(world: World) -> Scene:
    """What a ray can hit of every shape (:meth:`~waiterbt.world.shapes.Shape.segments`
    and :meth:`~waiterbt.world.shapes.Shape.discs`): the walls first, then the solids."""
    segs: list[tuple[tuple[float, float], tuple[float, float], bool]] = []
    discs: list[tuple[tuple[float, float], float, bool]] = []
    for o in world.walls() + world.solids():
        segs += [(a, b, o.black) for a, b in o.segments()]
        discs += [(c, r, o.black) for c, r in o.discs()]
    return Scene(
        seg_a=np.array([s[0] for s in segs], dtype=float).reshape(-1, 2),
        seg_b=np.array([s[1] for s in segs], dtype=float).reshape(-1, 2),
        seg_black=np.array([s[2] for s in segs], dtype=bool),
        disc_c=np.array([d[0] for d in discs], dtype=float).reshape(-1, 2),
        disc_r=np.array([d[1] for d in discs], dtype=float),
        disc_black=np.array([d[2] for d in discs], dtype=bool),
    )


class ClearanceField:
    """Distance from a point to the nearest static solid, looked up on a grid.

    Exact at cell centres; between them it is off by at most ``cell_m * sqrt(2) / 2``
    (:attr:`error_m`), which callers add to their margins. Outside the grid the world is
    free (distance ``cap_m``), unless the world has a room, which the grid then covers.
    """

    def __init__(self, world: World, cap_m: float = 0.6, cell_m: float = 0.02):
        self.cap_m = cap_m
        self.cell_m = cell_m
        self.error_m = cell_m * math.sqrt(0.5)
        lo, hi = _bounds(world)
        self.origin = (lo[0], lo[1])
        self.shape = (
            max(1, math.ceil((hi[0] - lo[0]) / cell_m)),
            max(1, math.ceil((hi[1] - lo[1]) / cell_m)),
        )
        self.dist = np.full(self.shape, cap_m)
        self._last = np.array(self.shape) - 1
        self._rasterise(world)
        # the grid as a flat buffer of floats for the one-point lookups (several a tick): a
        # memoryview's item is a Python float at about half the cost of indexing the array;
        # it shares the array's memory, so it always reads what ``dist`` holds
        self._flat = self.dist.reshape(-1).data
        self._inv = 1.0 / cell_m

    def _cells(self, xlo: float, xhi: float, ylo: float, yhi: float):
        """Index slices and cell-centre coordinate grids covering a box."""
        h, (x0, y0) = self.cell_m, self.origin
        i0, i1 = max(0, int((xlo - x0) / h)), min(self.shape[0], int((xhi - x0) / h) + 1)
        j0, j1 = max(0, int((ylo - y0) / h)), min(self.shape[1], int((yhi - y0) / h) + 1)
        xs = x0 + (np.arange(i0, i1) + 0.5) * h
        ys = y0 + (np.arange(j0, j1) + 0.5) * h
        gx, gy = np.meshgrid(xs, ys, indexing="ij")
        return (slice(i0, i1), slice(j0, j1)), gx, gy

    def _merge(self, window, d: np.ndarray) -> None:
        if d.size:
            self.dist[window] = np.minimum(self.dist[window], d)

    def _rasterise(self, world: World) -> None:
        for o in world.walls() + world.solids():
            window, gx, gy = self._cells(*o.window(self.cap_m))
            self._merge(window, o.clearance_grid(gx, gy))
        if world.room is not None:
            window, gx, gy = self._cells(self.origin[0], 1e9, self.origin[1], 1e9)
            w, h = world.room
            outside = (gx < 0) | (gx > w) | (gy < 0) | (gy > h)
            self.dist[window][outside] = 0.0

    def at(self, x: float, y: float) -> float:
        """Clearance in metres at one point (cap outside the grid)."""
        x0, y0 = self.origin
        i = int((x - x0) / self.cell_m)
        j = int((y - y0) / self.cell_m)
        ni, nj = self.shape
        if x >= x0 and y >= y0 and i < ni and j < nj:
            return self._flat[i * nj + j]
        return self.cap_m

    def many(self, points: np.ndarray) -> np.ndarray:
        """Clearance at each point of ``points`` (..., 2). The grid's edge cells stand for
        everything beyond it (the grid reaches past the room, or 3 m past every object)."""
        idx = ((points - self.origin) * (1.0 / self.cell_m)).astype(np.intp)
        idx = np.minimum(np.maximum(idx, 0), self._last)
        return self.dist[idx[..., 0], idx[..., 1]]

    def one(self, x: float, y: float) -> float:
        """:meth:`many` for one point (``x``, ``y``), the same arithmetic."""
        inv = self._inv
        x0, y0 = self.origin
        ni, nj = self.shape
        i = int((x - x0) * inv)
        j = int((y - y0) * inv)
        i = 0 if i < 0 else (i if i < ni else ni - 1)  # min(max(i, 0), ni - 1)
        j = 0 if j < 0 else (j if j < nj else nj - 1)
        return self._flat[i * nj + j]

    def free_cells(self, clearance_m: float) -> np.ndarray:
        """Centres (N, 2) of the cells with at least ``clearance_m`` clearance."""
        i, j = np.nonzero(self.dist >= clearance_m)
        return np.column_stack([i + 0.5, j + 0.5]) * self.cell_m + self.origin


def _bounds(world: World) -> tuple[tuple[float, float], tuple[float, float]]:
    """The box the grid covers: the room, or everything in the world plus a margin."""
    if world.room is not None:
        return (-0.1, -0.1), (world.room[0] + 0.1, world.room[1] + 0.1)
    pts = [world.start]
    for o in world.walls() + world.solids():
        pts += o.outline()
    for g in world.guests:
        pts += [g.start, *g.path]
    arr = np.array(pts, dtype=float)
    return tuple(arr.min(axis=0) - 3.0), tuple(arr.max(axis=0) + 3.0)
