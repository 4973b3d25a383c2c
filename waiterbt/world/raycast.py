"""Ray casting against segments and circles, and the simulated IR array built on it.

:func:`ray_segments` and :func:`ray_circles` are the plain vectorised forms (rays x shapes in
one pass). :class:`IRArray` is the fast path the simulator calls every tick: the robot never
turns, so its ray directions are constant, and everything that depends only on the static
geometry near the robot is precomputed and refreshed only after the robot has moved a while.

Every sum of products here is written out, x term first: ``a[..., 0] * b[..., 0] + a[..., 1] *
b[..., 1]``, separately rounded, never ``@``/``einsum`` (whose BLAS or SIMD loops may fuse
multiply-adds, differently per CPU), so the compiled IR frame (:mod:`waiterbt.kernel`) gives
the same bits (docs/benchmarks.md "Issue 27, fourth round").
"""

from __future__ import annotations

import math

import numpy as np

import waiterbt.kernel as _kernel
from waiterbt.robot.profile import IRConfig
from waiterbt.world.geometry import Scene

# the ufunc's own reduction: what ndarray.min gives, less its Python wrapper (a frame casts a
# few dozen small arrays: the calls, not the arithmetic, cost)
_MIN = np.minimum.reduce


def _dot2(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]``: the two-term sum in that order."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def ray_segments(origins: np.ndarray, dirs: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance along each ray (R) to each segment (S): an (R, S) array, inf when missed.

    ``origins`` and unit ``dirs`` are (R, 2); segment ``s`` runs from ``a[s]`` to ``b[s]``.
    """
    o, d = origins[:, None, :], dirs[:, None, :]
    e = (b - a)[None, :, :]
    w = a[None, :, :] - o
    den = _cross(d, e)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = _cross(w, e) / den
        u = _cross(w, d) / den
    hit = (den != 0) & (t >= 0) & (u >= 0) & (u <= 1)
    return np.where(hit, t, np.inf)


def ray_circles(
    origins: np.ndarray, dirs: np.ndarray, centres: np.ndarray, radii: np.ndarray
) -> np.ndarray:
    """Distance along each ray (R) to each circle (C): (R, C), inf when missed.

    A ray starting inside a circle hits it at 0 if it points inwards, else misses it.
    """
    m = origins[:, None, :] - centres[None, :, :]
    bq = _dot2(m, dirs[:, None, :])
    q = _dot2(m, m) - radii[None, :] ** 2
    disc = bq * bq - q
    t = -bq - np.sqrt(np.maximum(disc, 0.0))
    hit = (disc >= 0) & (t >= 0)
    inside = (q < 0) & (bq < 0)
    return np.where(inside, 0.0, np.where(hit, t, np.inf))


class IRArray:
    """The 8 IR sensors on the robot's rim, cast against a scene and the guests.

    Sensor ``i`` sits at ``radius_m`` from the centre at its bearing and sees a cone of
    ``fov_deg`` sampled by ``rays`` rays; its true range is the nearest hit in the cone,
    measured from the sensor. Black shapes are not seen.
    """

    def __init__(self, ir: IRConfig, radius_m: float, scene: Scene, rays: int = 5):
        self.ir = ir
        bearings = np.radians(np.asarray(ir.bearings_deg, dtype=float))
        fractions = np.linspace(-0.5, 0.5, rays) if rays > 1 else np.zeros(1)
        spread = np.radians(ir.fov_deg) * fractions
        angles = (bearings[:, None] + spread[None, :]).ravel()
        self.sensors = len(bearings)
        self.rays = rays
        self.dirs = np.column_stack([np.cos(angles), np.sin(angles)])
        self.offsets = np.repeat(
            radius_m * np.column_stack([np.cos(bearings), np.sin(bearings)]), rays, axis=0
        )
        self.off_d = _dot2(self.offsets, self.dirs)
        self.off_off = _dot2(self.offsets, self.offsets)
        self.dirs_perp = np.column_stack([self.dirs[:, 1], -self.dirs[:, 0]])  # c x d = perp . c
        # columns (R, 1) of the per-ray terms, and the same as one (R, 8) table for the kernel
        table = np.column_stack([self.dirs, self.offsets, self.off_d, self.off_off, self.dirs_perp])
        self._rays = np.ascontiguousarray(table)
        self._d0, self._d1, self._o0, self._o1 = (table[:, i : i + 1].copy() for i in range(4))
        self._dp0, self._dp1 = table[:, 6:7].copy(), table[:, 7:8].copy()
        seen = ~scene.seg_black
        self._seg_a, self._seg_b = scene.seg_a[seen], scene.seg_b[seen]
        seen = ~scene.disc_black
        self._disc_c, self._disc_r = scene.disc_c[seen], scene.disc_r[seen]
        self.slack_m = 0.25
        self.reach_m = radius_m + ir.max_range_m + 0.01
        self._cull_at: tuple[float, float] | None = None
        self._off_d_col = self.off_d[:, None]
        self._off_off_col = self.off_off[:, None]
        self._guest_key: np.ndarray | None = None  # the guests' radii the next two are of
        self._guest_reach2 = np.zeros(0)
        self._guest_r2 = np.zeros(0)
        self._guest_lists: tuple[list[float], list[float]] = ([], [])

    def _cull(self, x: float, y: float) -> None:
        """Keep the static shapes within reach of (x, y) + slack and precompute their terms."""
        self._cull_at = (x, y)
        reach = self.reach_m + self.slack_m
        c = np.array([x, y])
        a, b = self._seg_a, self._seg_b
        e = b - a
        length2 = np.maximum(_dot2(e, e), 1e-300)
        s = np.clip(_dot2(c - a, e) / length2, 0.0, 1.0)
        near = np.hypot(*(a + s[:, None] * e - c).T) <= reach
        a, e = a[near], e[near]
        d, off = self.dirs[:, None, :], self.offsets[:, None, :]
        den = _cross(d, e[None])
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(den != 0, 1.0 / den, 0.0)
            self._tt = np.where(den != 0, (_cross(a, e)[None] - _cross(off, e[None])) * inv, np.nan)
            self._tu = (_cross(a[None], d) - _cross(off, d)) * inv
        self._inv = inv
        self._ep0, self._ep1 = e[:, 1].copy(), -e[:, 0]  # e_perp = (e1, -e0): c x e = e_perp . c
        self._nseg = len(e)
        # the kernel's copy: tt, tu, inv as one (3, R, S) block, e_perp as (2, S)
        self._seg = np.ascontiguousarray(np.stack([self._tt, self._tu, inv]))
        self._ep = np.ascontiguousarray(np.stack([self._ep0, self._ep1]))
        dist = np.hypot(*(self._disc_c - c).T) - self._disc_r if len(self._disc_r) else []
        keep = np.asarray(dist) <= reach
        self._near_c, self._near_r = self._disc_c[keep], self._disc_r[keep]
        self._near_r2 = self._near_r * self._near_r
        self._discs = np.ascontiguousarray(np.column_stack([self._near_c, self._near_r2]))
        # the fallback's circles when no guest is near, and the rows a near guest joins
        self._near_x, self._near_y = self._discs[:, 0].copy(), self._discs[:, 1].copy()
        self._disc_rows = self._discs.tolist()

    def true_ranges(self, x: float, y: float, guest_c: np.ndarray, guest_r: np.ndarray):
        """Exact range of each sensor in metres (inf when nothing is within reach)."""
        at = self._cull_at
        if at is None or abs(x - at[0]) + abs(y - at[1]) > self.slack_m:
            self._cull(x, y)
        if len(guest_r) and guest_r is not self._guest_key:
            # the crowd's radii: the same array every frame
            self._guest_key = guest_r
            self._guest_reach2 = (self.reach_m + guest_r) ** 2
            self._guest_r2 = guest_r * guest_r
            self._guest_rr = np.ascontiguousarray(
                np.column_stack([self._guest_r2, self._guest_reach2])
            )
            self._guest_lists = (self._guest_r2.tolist(), self._guest_reach2.tolist())
        kernel = _kernel.KERNEL
        if kernel is None and _kernel.pending:
            _kernel.frame()
            kernel = _kernel.KERNEL
        if kernel is not None:
            rr = self._guest_rr if len(guest_r) else np.zeros((0, 2))
            return kernel.ir_frame(
                x, y, self._rays, self._seg, self._ep, self._discs, guest_c, rr, self.sensors
            )
        best = None
        if self._nseg:
            inv = self._inv
            t = self._tt - (self._ep0 * x + self._ep1 * y) * inv
            u = self._tu - (self._dp0 * x + self._dp1 * y) * inv
            hit = (t >= 0) & (u >= 0) & (u <= 1)
            best = _MIN(t, axis=1, where=hit, initial=np.inf)  # = where(hit, t, inf).min(1)
        cx, cy, r2 = self._near_x, self._near_y, self._near_r2
        if len(guest_r):
            # the guests within reach, in index order after the static discs, in plain floats
            # (the same products and sums): two dozen guests cost less this way than the dozen
            # NumPy calls on the crowd's arrays did
            rows = None
            g_r2, g_reach2 = self._guest_lists
            for j, (gx, gy) in enumerate(guest_c.tolist()):
                r0, r1 = gx - x, gy - y
                if r0 * r0 + r1 * r1 < g_reach2[j]:
                    if rows is None:
                        rows = self._disc_rows.copy()
                    rows.append([gx, gy, g_r2[j]])
            if rows is not None:
                circles = np.array(rows)
                cx, cy, r2 = circles[:, 0], circles[:, 1], circles[:, 2]
        if len(r2):
            dz0, dz1 = x - cx, y - cy  # (C,)
            bq = (self._d0 * dz0 + self._d1 * dz1) + self._off_d_col
            q = (
                2.0 * (self._o0 * dz0 + self._o1 * dz1)
                + ((dz0 * dz0 + dz1 * dz1) - r2)
                + self._off_off_col
            )
            disc = bq * bq - q
            t = -bq - np.sqrt(np.maximum(disc, 0.0))
            circles = _MIN(t, axis=1, where=(disc >= 0) & (t >= 0), initial=np.inf)
            best = circles if best is None else np.minimum(best, circles)
        if best is None:
            return np.full(self.sensors, np.inf)
        # + 0.0: a range of exactly zero is +0.0 whichever zero the minimum kept
        return _MIN(best.reshape(self.sensors, self.rays), axis=1) + 0.0

    def true_ranges_many(self, points) -> np.ndarray:
        """:meth:`true_ranges` of each of ``points`` ((x, y) pairs, m) with no guest, as one
        (P, sensors) array: the same floats as calling it on each point in turn, the static
        shapes culled where those calls would cull them (a point beyond ``slack_m`` of the
        last cull re-culls there, and the points after it use that cull), the same
        products and sums per element; the points between two culls go through one set
        of NumPy calls (or one kernel call)."""
        n = len(points)
        out = np.empty((n, self.sensors))
        kernel = _kernel.KERNEL
        if kernel is None and _kernel.pending:
            _kernel.frame(n)
            kernel = _kernel.KERNEL
        slack = self.slack_m
        start = 0
        while start < n:
            x, y = points[start]
            at = self._cull_at
            if at is None or abs(x - at[0]) + abs(y - at[1]) > slack:
                self._cull(x, y)
                at = (x, y)
            end = start + 1
            while end < n and not (
                abs(points[end][0] - at[0]) + abs(points[end][1] - at[1]) > slack
            ):
                end += 1
            xs = np.array([p[0] for p in points[start:end]], dtype=float)
            ys = np.array([p[1] for p in points[start:end]], dtype=float)
            if kernel is not None:
                out[start:end] = kernel.ir_frames(
                    xs, ys, self._rays, self._seg, self._ep, self._discs, self.sensors
                )
            else:
                out[start:end] = self._static_frames(xs, ys)
            start = end
        return out

    def _static_frames(self, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """The fallback of :meth:`true_ranges` with no guest at the points (xs, ys), after
        their cull: (P, sensors), each element the same operations as one call's."""
        n = len(xs)
        x, y = xs[:, None, None], ys[:, None, None]  # (P, 1, 1)
        best = None
        if self._nseg:
            inv = self._inv
            t = self._tt - (self._ep0 * x + self._ep1 * y) * inv  # (P, R, S)
            u = self._tu - (self._dp0 * x + self._dp1 * y) * inv
            hit = (t >= 0) & (u >= 0) & (u <= 1)
            best = _MIN(t, axis=2, where=hit, initial=np.inf)  # (P, R)
        r2 = self._near_r2
        if len(r2):
            dz0, dz1 = x - self._near_x, y - self._near_y  # (P, 1, C)
            bq = (self._d0 * dz0 + self._d1 * dz1) + self._off_d_col
            q = (
                2.0 * (self._o0 * dz0 + self._o1 * dz1)
                + ((dz0 * dz0 + dz1 * dz1) - r2)
                + self._off_off_col
            )
            disc = bq * bq - q
            t = -bq - np.sqrt(np.maximum(disc, 0.0))
            circles = _MIN(t, axis=2, where=(disc >= 0) & (t >= 0), initial=np.inf)
            best = circles if best is None else np.minimum(best, circles)
        if best is None:
            return np.full((n, self.sensors), np.inf)
        return _MIN(best.reshape(n, self.sensors, self.rays), axis=2) + 0.0

    def measure(self, true_m, noise, lost) -> tuple:
        """Readings as the sensor reports them: true range + ``noise`` (m); beyond the
        maximum range +inf, below the minimum -inf; NaN where ``lost``.

        Eight sensors: plain floats (arrays or lists in), the same sums as NumPy's."""
        ir = self.ir
        top, bottom = ir.max_range_m, ir.min_range_m
        out = []
        for t, n, gone in zip(_floats(true_m), _floats(noise), _floats(lost)):
            if gone:
                out.append(math.nan)
                continue
            v = t + n if math.isfinite(t) else math.inf
            if v > top:
                v = math.inf
            elif v < bottom:
                v = -math.inf
            out.append(v)
        return tuple(out)


def _floats(values):
    return values.tolist() if isinstance(values, np.ndarray) else values


def sweep_disc(
    p0: tuple[float, float],
    p1: tuple[float, float],
    radius_m: float,
    scene: Scene,
    guest_c: np.ndarray,
    guest_r: np.ndarray,
) -> float | None:
    """Distance in metres the disc at ``p0`` moves towards ``p1`` before it first touches
    anything (black shapes included), or None if the whole move is clear."""
    dx, dy = p1[0] - p0[0], p1[1] - p0[1]
    length = math.hypot(dx, dy)
    if length == 0.0:
        return None
    o = np.array([p0])
    d = np.array([[dx / length, dy / length]])
    a, b = scene.seg_a, scene.seg_b
    e = b - a
    n = np.column_stack([-e[:, 1], e[:, 0]]) / np.maximum(np.hypot(*e.T), 1e-300)[:, None]
    grown_a = np.concatenate([a + radius_m * n, a - radius_m * n])
    grown_b = np.concatenate([b + radius_m * n, b - radius_m * n])
    centres = np.concatenate([a, b, scene.disc_c, guest_c])
    radii = np.concatenate(
        [np.full(2 * len(a), radius_m), scene.disc_r + radius_m, guest_r + radius_m]
    )
    hits = [ray_segments(o, d, grown_a, grown_b).ravel(), ray_circles(o, d, centres, radii).ravel()]
    if len(a):
        # already touching a wall and pushing into it: no motion at all
        s = np.clip(_dot2(o - a, e) / np.maximum(_dot2(e, e), 1e-300), 0.0, 1.0)
        away = o - (a + s[:, None] * e)
        touching = (np.hypot(*away.T) < radius_m) & (_dot2(away, d) < 0)
        if touching.any():
            return 0.0
    first = min(float(h.min()) if h.size else math.inf for h in hits)
    return first if first <= length else None


def disc_gap(
    p: tuple[float, float], radius_m: float, scene: Scene, guest_c: np.ndarray, guest_r: np.ndarray
) -> float:
    """Smallest distance in metres between the disc at ``p`` and anything (negative: overlap)."""
    c = np.asarray(p, dtype=float)
    gaps = [math.inf]
    a, e = scene.seg_a, scene.seg_b - scene.seg_a
    if len(a):
        s = np.clip(_dot2(c - a, e) / np.maximum(_dot2(e, e), 1e-300), 0.0, 1.0)
        gaps.append(float(np.hypot(*(a + s[:, None] * e - c).T).min()))
    for centres, radii in ((scene.disc_c, scene.disc_r), (guest_c, guest_r)):
        if len(radii):
            gaps.append(float((np.hypot(*(centres - c).T) - radii).min()))
    return min(gaps) - radius_m
