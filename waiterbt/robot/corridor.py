"""How far the robot can go along its direction of motion before it touches what the IR sees.

The two sensors nearest the heading (what the report watched) miss an obstacle at the edge
of the robot's path: a guest at the front-left may stand in the corridor the disc sweeps
while only the side sensor sees it. So every sensor's reading becomes a point -- at each
edge and the centre of its cone, since the sensor does not say where in the cone the echo
came from -- and a point counts when it lies ahead, inside the corridor of half-width
``robot radius + margin``. The clearance is the distance the disc (inflated by the margin)
can travel before it reaches the nearest such point.

Keep-out zones cover what the IR cannot see (a black speaker, a glass screen): boxes given
in the odometry frame, whose edges count like echoes (:func:`box_clearance`, exact, so a
box kilometres long costs what a small one does).

:class:`ClearRule` is the one rule for "may the robot move this way": the e-stop guard
stops the robot when it says blocked, and ``random_direction`` draws only among the
directions it says are clear (``docs/outcomes.md``), so the two never disagree.

A leaf that follows a planned path shares it (a :class:`SweptPath`, through the hold protocol
of ``waiterbt/bt/hold.py``): the rule then judges the path the disc will actually sweep
(:meth:`Corridor.along_path`) -- the planned curve up to where the robot stops at its end,
not a straight ray along the current heading -- and, while the leaf closes on a named place
it expects to see, leaves that place's own echoes out (``docs/navigation.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from waiterbt.robot.perception import combine_ranges, sensors_near
from waiterbt.robot.profile import RobotProfile

Vec = tuple[float, float]

#: a robot whose velocity is more than 45 degrees off the way to the next vertex of the path
#: it shares is off that path: the straight way ahead is judged over the whole range too
AGREE_COS = math.cos(math.radians(45.0))

#: how far across the blind wedge between two cones a person's echo is judged, as a share of
#: the wedge's angle from the cone's edge (1.0: to the neighbouring cone's edge). A quarter:
#: the esther profiles' 17-degree cones judged over 31 degrees. The whole wedge (and half of
#: it) stops ``navigate`` passing a guest 0.1 m off in a narrow room (docs/benchmarks.md,
#: "The guard at a cone's edge")
WEDGE_SHARE = 0.25


class Corridor:
    """The IR array's geometry, precomputed for :meth:`clearance`."""

    def __init__(self, robot: RobotProfile):
        self.radius_m = robot.radius_m
        #: a reading of -inf (too close to measure) is an echo anywhere from the sensor out to
        #: the IR's minimum range: points at both
        self.min_range_m = robot.ir.min_range_m
        half = math.radians(robot.ir.fov_deg) / 2.0
        # per sensor: its position on the rim and the directions of its cone's edges and centre
        self.sensors: list[tuple[float, float, tuple[tuple[float, float], ...]]] = []
        #: per sensor: those directions and the blind wedges beside the cone, WEDGE_SHARE of
        #: the way to each neighbouring cone's edge (:meth:`wedges`), for people's echoes
        self.wide: list[tuple[tuple[float, float], ...]] = []
        #: :meth:`_points` by (sensor, reading, wide)
        self._cache: dict[tuple[int, float, bool], list[Vec]] = {}
        #: :meth:`nearest`'s last call: (ranges, vx, vy, margin, spread, answer)
        self._nearest_last: tuple[Any, ...] | None = None
        bearings = [math.radians(b) for b in robot.ir.bearings_deg]
        for b in bearings:
            rays = tuple((math.cos(b + d), math.sin(b + d)) for d in (-half, 0.0, half))
            self.sensors.append((self.radius_m * math.cos(b), self.radius_m * math.sin(b), rays))
            self.wide.append(rays + self.wedges(b, bearings, half))
        #: per sensor: its cone's axis and, for its cone and with the wedges, how far its echo
        #: points lie from the axis's point at the same range, per metre of range (a hair
        #: more): a disc round that point holds them all (:meth:`along_path`)
        self.axes: list[tuple[float, float, float, float]] = []
        for b, (_, _, rays), wide in zip(bearings, self.sensors, self.wide):
            ax, ay = math.cos(b), math.sin(b)
            narrow = max(math.hypot(dx - ax, dy - ay) for dx, dy in rays) + 1e-9
            spread = max(math.hypot(dx - ax, dy - ay) for dx, dy in wide) + 1e-9
            self.axes.append((ax, ay, narrow, spread))

    @staticmethod
    def wedges(
        b: float, bearings: Sequence[float], half: float, step: float = math.radians(4.0)
    ) -> tuple[tuple[float, float], ...]:
        """Directions (unit vectors) into the blind wedges on both sides of the cone at
        bearing ``b`` (rad): from its edge (``half`` off its axis) ``WEDGE_SHARE`` of the
        way to the edge of the neighbouring cone on that side, at most ``step`` apart. An
        echo at a cone's edge may be the rim of a guest who stands in the wedge, across the
        robot's path, and whom no other cone sees
        (``docs/navigation.md#the-guards-blind-spots``)."""
        out: list[tuple[float, float]] = []
        for side in (-1.0, 1.0):
            gaps = [(side * (o - b)) % (2 * math.pi) for o in bearings if o != b]
            if not gaps:
                continue
            reach = half + WEDGE_SHARE * (min(gaps) - 2.0 * half)  # into the wedge
            if reach <= half:
                continue  # the cones overlap: no wedge
            n = max(1, math.ceil((reach - half) / step))
            for k in range(1, n + 1):
                d = side * (half + (reach - half) * k / n)
                out.append((math.cos(b + d), math.sin(b + d)))
        return tuple(out)

    def _rays(
        self, i: int, spread: Sequence[bool] | bool | None
    ) -> tuple[tuple[float, float], ...]:
        """The directions an echo of sensor ``i`` is judged at: its cone, or with ``spread``
        (True, or True at ``i``) the cone and the blind wedges beside it."""
        if spread is True or (spread is not None and spread is not False and spread[i]):
            return self.wide[i]
        return self.sensors[i][2]

    def _reaches(self, r: float) -> tuple[float, ...]:
        """The ranges a reading stands for: itself, or for -inf (too close to measure) the
        sensor itself and the minimum range (the echo is somewhere in between)."""
        if r == -math.inf:
            return (0.0, self.min_range_m)
        return (max(r, 0.0),)

    def clearance(
        self,
        ranges: Sequence[float],
        vx: float,
        vy: float,
        margin_m: float = 0.05,
        spread: Sequence[bool] | bool | None = None,
    ) -> float:
        """Free distance (m) ahead along (vx, vy); ``inf`` when nothing is in the corridor.

        A reading of ``-inf`` (too close to measure) puts points at the sensor itself and at
        the IR's minimum range; ``+inf`` and NaN put no point. If every sensor facing the
        direction of motion has no data (NaN), the result is NaN: unknown, which the caller
        must treat as blocked. ``spread`` (True, or a bool per sensor: the people) judges
        those echoes across the blind wedges beside their cones too (:meth:`wedges`).
        """
        return self.nearest(ranges, vx, vy, margin_m, spread)[0]

    def nearest(
        self,
        ranges: Sequence[float],
        vx: float,
        vy: float,
        margin_m: float = 0.05,
        spread: Sequence[bool] | bool | None = None,
    ) -> tuple[float, int | None]:
        """:meth:`clearance` and the index of the sensor whose echo limits it (None if none).

        The answer of the last call is kept: the guard asks again at every tick of an IR
        frame (a frame lasts about three ticks) along the same velocity, and the frame is
        the same tuple (docs/benchmarks.md, "Issue 27, eleventh round")."""
        # a tuple of readings and no list of spreads: neither can change under the key; a
        # zero component is the same only with the same sign (-0.0 == 0.0)
        if type(ranges) is tuple and (spread is None or spread is True or spread is False):
            last = self._nearest_last
            if (
                last is not None
                and last[0] is ranges
                and last[1] == vx
                and last[2] == vy
                and last[3] == margin_m
                and last[4] is spread
                and (vx or math.copysign(1.0, vx) == math.copysign(1.0, last[1]))
                and (vy or math.copysign(1.0, vy) == math.copysign(1.0, last[2]))
            ):
                return last[5]
            out = self._nearest(ranges, vx, vy, margin_m, spread)
            self._nearest_last = (ranges, vx, vy, margin_m, spread, out)
            return out
        return self._nearest(ranges, vx, vy, margin_m, spread)

    def _nearest(
        self,
        ranges: Sequence[float],
        vx: float,
        vy: float,
        margin_m: float,
        spread: Sequence[bool] | bool | None,
    ) -> tuple[float, int | None]:
        """:meth:`nearest`, measured."""
        speed = math.hypot(vx, vy)
        if speed == 0.0:
            return math.inf, None
        ux, uy = vx / speed, vy / speed
        half_width = self.radius_m + margin_m
        best = math.inf
        which: int | None = None
        facing = blind = 0
        for i, ((sx, sy, _), r) in enumerate(zip(self.sensors, ranges)):
            front = sx * ux + sy * uy > 0.0
            if front:
                facing += 1
            if r != r:  # NaN: no data from this sensor
                blind += front
                continue
            if r == math.inf:
                continue
            rays = self._rays(i, spread)
            if not front and rays is self.sensors[i][2] and r != -math.inf:
                continue  # a sensor on the back half sees nothing the robot moves into
            # a disc holding the sensor's points (as in :meth:`along_path`) wholly behind the
            # centre or beside the corridor: none of them counts
            ex, ey, narrow, spread_k = self.axes[i]
            if r == -math.inf:
                rc = 0.5 * self.min_range_m
                rho = self.min_range_m * (
                    (narrow if rays is self.sensors[i][2] else spread_k) + 0.5
                )
            else:
                rc = r if r > 0.0 else 0.0
                rho = rc * (narrow if rays is self.sensors[i][2] else spread_k)
            cx, cy = sx + rc * ex, sy + rc * ey
            rho += 2.0 * _PAD_M
            if cx * ux + cy * uy <= -rho or abs(cx * uy - cy * ux) >= half_width + rho:
                continue
            for rr in self._reaches(r):
                for dx, dy in rays:
                    px, py = sx + rr * dx, sy + rr * dy
                    along = px * ux + py * uy
                    lateral = abs(px * uy - py * ux)
                    if along <= 0.0 or lateral >= half_width:
                        continue
                    reach = along - math.sqrt(half_width * half_width - lateral * lateral)
                    if reach < best:
                        best, which = reach, i
        if facing and blind == facing:
            return math.nan, None
        return max(best, 0.0), which

    def along_path(
        self,
        ranges: Sequence[float],
        path: Sequence[Vec],
        margin_m: float = 0.05,
        expected: Sequence[Vec] = (),
        expected_m: float = 0.0,
        spread: Sequence[bool] | bool | None = None,
    ) -> tuple[float, int | None]:
        """Free distance (m) along the polyline ``path`` (relative to the robot's centre,
        starting at it) before the disc of radius + ``margin_m`` first touches an echo, and
        the sensor whose echo that is; ``inf`` when no echo is touched before the path's end
        (the robot stops there). Echoes within ``expected_m`` of the closed polyline
        ``expected`` (relative too: the place the robot closes on) are left out. NaN when
        every sensor facing the first leg has no data. Echo points as in :meth:`nearest`
        (the edges and centre of each cone, across the wedges beside it with ``spread``,
        -inf at the sensor and at the minimum range); on the first leg only points ahead of
        the centre count, as there.

        Each point counts on the first leg (in order) it touches: that leg's reach is the
        point's least, as a later leg starts no nearer than this one ends. A sensor whose
        points all lie too far from every leg (a disc round them, from :attr:`axes`) is
        passed over, and a point is tested against ``expected`` only when it would be the nearest:
        the same answer, bit for bit, for less work."""
        if len(path) < 2:
            return math.inf, None
        legs: list[tuple[float, float, float, float, float, float]] = []
        s = 0.0
        for (ax, ay), (bx, by) in zip(path, path[1:]):
            n = math.hypot(bx - ax, by - ay)
            if n < 1e-9:
                continue
            legs.append((ax, ay, (bx - ax) / n, (by - ay) / n, n, s))
            s += n
        if not legs:
            return math.inf, None
        ux0, uy0 = legs[0][2], legs[0][3]
        hw = self.radius_m + margin_m
        hw2 = hw * hw
        best, which = math.inf, None
        facing = blind = 0
        wide_all = spread is True
        by_sensor = spread is not None and spread is not True and spread is not False
        points_of, axes, low = self._points, self.axes, self.min_range_m
        for i, ((sx, sy, _), r) in enumerate(zip(self.sensors, ranges)):
            if sx * ux0 + sy * uy0 > 0.0:
                facing += 1
                if r != r:
                    blind += 1
            if r != r or r == math.inf:
                continue
            wide = wide_all or (by_sensor and bool(spread[i]))  # type: ignore[index]
            ex, ey, narrow, spread_k = axes[i]
            stray = spread_k if wide else narrow
            if r == -math.inf:  # points at the sensor and at the minimum range
                rc = 0.5 * low
                rho = low * (stray + 0.5) + _PAD_M
            else:
                rc = r if r > 0.0 else 0.0
                rho = rc * stray + _PAD_M
            cx, cy = sx + rc * ex, sy + rc * ey
            # the sensor's points lie within ``rho`` of (cx, cy): if that disc is clear of
            # every leg's reach (``hw`` across it, from ``hw`` before its start -- on the
            # first leg: ahead of the centre -- to ``hw`` past its end), no point touches
            pad = hw + rho + _PAD_M
            for k, (ax, ay, ux, uy, n, _s0) in enumerate(legs):
                qx, qy = cx - ax, cy - ay
                along = qx * ux + qy * uy
                if (
                    abs(qx * uy - qy * ux) < pad
                    and along < n + pad
                    and along > (-rho - _PAD_M if k == 0 else -pad)
                ):
                    break
            else:
                continue
            for px, py in points_of(i, r, wide):
                for k, (ax, ay, ux, uy, n, s0) in enumerate(legs):
                    if s0 >= best:
                        break
                    qx, qy = px - ax, py - ay
                    along = qx * ux + qy * uy
                    lateral = qx * uy - qy * ux
                    if abs(lateral) >= hw:
                        continue
                    half = math.sqrt(hw2 - lateral * lateral)
                    entry, leave = along - half, along + half
                    if k == 0 and along <= 0.0:
                        continue  # behind the centre at the start: the robot moves away
                    if leave <= 0.0 or entry > n:
                        continue
                    reach = s0 + max(entry, 0.0)
                    if reach < best and not (
                        expected and _near_polyline(px, py, expected, expected_m)
                    ):
                        best, which = reach, i
                    break
        if facing and blind == facing:
            return math.nan, None
        return max(best, 0.0), which

    def _points(self, i: int, r: float, wide: bool) -> list[Vec]:
        """The echo points of sensor ``i`` reading ``r`` (finite or -inf; relative to the
        robot's centre): its cone, with ``wide`` the wedges beside it too, at each of
        :meth:`_reaches`. Kept for the frame: a frame is judged several times a tick."""
        key = (i, r, wide)
        points = self._cache.get(key)
        if points is None:
            sx, sy, rays = self.sensors[i]
            if wide:
                rays = self.wide[i]
            points = [(sx + rr * dx, sy + rr * dy) for rr in self._reaches(r) for dx, dy in rays]
            if len(self._cache) >= 1024:
                self._cache.clear()
            self._cache[key] = points
        return points


#: how generous the bounding discs of :meth:`Corridor.along_path` are (m): far above the
#: rounding of a point's coordinates (metres, about 1e-16 relative), so a sensor passed over
#: has no point that the test point by point would count
_PAD_M = 1e-6


def _near_polyline(px: float, py: float, poly: Sequence[Vec], within_m: float) -> bool:
    """Is the point within ``within_m`` of the closed polyline ``poly``?"""
    w2 = within_m * within_m
    for (ax, ay), (bx, by) in zip(poly, [*poly[1:], poly[0]]):
        dx, dy = bx - ax, by - ay
        n2 = dx * dx + dy * dy
        t = 0.0 if n2 == 0.0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / n2))
        ex, ey = ax + t * dx - px, ay + t * dy - py
        if ex * ex + ey * ey <= w2:
            return True
    return False


@dataclass(frozen=True)
class SweptPath:
    """The path a motion leaf is about to sweep, shared with the guards (``bt/hold.py``).

    Attributes:
        points: the planned polyline in the odometry frame (the robot's belief); the robot
            stops at the last point, so nothing beyond it is swept.
        place: the named place the leaf closes on ("" for none).
        outline: that place's outline (odometry frame, a closed polyline): its echoes are
            expected -- the leaf measures its stop by them -- and not judged.
        explained_m: how far from ``outline`` an echo still counts as the place's (m).
        people: which of the IR's readings (``ranges``, from the odometry pose) are echoes
            the map does not explain -- people -- or None when the leaf does not say. The
            guard then also judges the straight way along the present velocity over its
            whole range for those (the robot sweeps it in a turn's blend whatever the plan:
            ``docs/navigation.md#the-guard-and-the-planner-share-the-path``).
    """

    points: tuple[Vec, ...]
    place: str = ""
    outline: tuple[Vec, ...] = ()
    explained_m: float = 0.0
    people: Callable[[Sequence[float], Vec], Sequence[bool]] | None = field(
        default=None, compare=False
    )

    def ahead(self, pose: Vec) -> list[Vec]:
        """The rest of the path from ``pose``, relative to it: the robot's centre, then the
        vertices after the leg nearest ``pose``."""
        pts = self.points
        x, y = pose
        if len(pts) < 2:
            return [(0.0, 0.0)]
        best, k_best = math.inf, 0
        for k, ((ax, ay), (bx, by)) in enumerate(zip(pts, pts[1:])):
            dx, dy = bx - ax, by - ay
            n2 = dx * dx + dy * dy
            t = 0.0 if n2 == 0.0 else max(0.0, min(1.0, ((x - ax) * dx + (y - ay) * dy) / n2))
            d = math.hypot(ax + t * dx - x, ay + t * dy - y)
            if d < best - 1e-9:
                best, k_best = d, k
        return [(0.0, 0.0)] + [(px - x, py - y) for px, py in pts[k_best + 1 :]]


def box_clearance(
    box: tuple[float, float, float, float],
    pose: tuple[float, float],
    vx: float,
    vy: float,
    radius_m: float,
    margin_m: float,
) -> float:
    """Free distance (m) along (vx, vy) from ``pose`` before the disc of ``radius_m`` plus
    ``margin_m`` reaches the outline of the axis-aligned box (x0, y0, x1, y1).

    The outline counts as echoes do in :meth:`Corridor.nearest`: a point of an edge ahead of
    the centre and inside the corridor stops the disc where its front reaches it. Computed
    edge by edge in closed form, so time and memory do not depend on the box's size.
    """
    speed = math.hypot(vx, vy)
    if speed == 0.0:
        return math.inf
    ux, uy = vx / speed, vy / speed
    half_width = radius_m + margin_m
    x0, y0, x1, y1 = (v - o for v, o in zip(box, (*pose, *pose)))
    corners = ((x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0))
    best = math.inf
    for (ax, ay), (bx, by) in zip(corners, corners[1:]):
        best = min(best, _segment_reach(ax, ay, bx, by, ux, uy, half_width))
    return max(best, 0.0)


def _segment_reach(
    ax: float, ay: float, bx: float, by: float, ux: float, uy: float, half_width: float
) -> float:
    """The least ``along - sqrt(h² - lateral²)`` over the points of the segment a-b (relative
    to the disc's centre) that lie ahead (``along > 0``) and in the corridor
    (``|lateral| < h``); ``inf`` if none does.

    Along the segment, ``along`` and ``lateral`` are linear in its parameter s, so the
    quantity is convex in s: its least value on the admissible interval of s is at an end of
    that interval or where its derivative vanishes, which has a closed form.
    """
    a0, da = ax * ux + ay * uy, (bx - ax) * ux + (by - ay) * uy  # along(s) = a0 + s da
    l0, dl = ax * uy - ay * ux, (bx - ax) * uy - (by - ay) * ux  # lateral(s), signed
    lo, hi = 0.0, 1.0
    for c0, dc, bound in ((a0, da, 0.0), (-l0, -dl, -half_width), (l0, dl, -half_width)):
        # keep the s where c0 + s dc > bound
        if dc == 0.0:
            if c0 <= bound:
                return math.inf
        elif dc > 0.0:
            lo = max(lo, (bound - c0) / dc)
        else:
            hi = min(hi, (bound - c0) / dc)
    if lo >= hi:
        return math.inf

    def reach(s: float) -> float:
        lateral = l0 + s * dl
        return a0 + s * da - math.sqrt(max(half_width * half_width - lateral * lateral, 0.0))

    best = min(reach(lo), reach(hi))
    if dl != 0.0:
        # d/ds = da + lateral dl / sqrt(h² - lateral²) = 0  at  |lateral| = |da| h / |(da, dl)|,
        # with lateral * dl of the sign opposite to da
        lateral = -math.copysign(abs(da) * half_width / math.hypot(da, dl), da * dl)
        s = (lateral - l0) / dl
        if lo < s < hi:
            best = min(best, reach(s))
    return best


@dataclass(frozen=True)
class Blocked:
    """Why a direction is not clear: the free distance (m) and what limits it."""

    clearance_m: float
    source: str  # "sensor 3", "keep-out box 1", "no IR data"

    def __str__(self) -> str:
        if math.isnan(self.clearance_m):
            return f"{self.source} ahead"
        return f"{self.source} at {self.clearance_m:.3f} m"


class ClearRule:
    """The e-stop guard's rule for "clear", shared by every node that chooses a way to go.

    A direction (vx, vy) is blocked when the free distance along it is below ``range_m``:
    with ``sensors="corridor"`` over every echo in the swept corridor of half-width robot
    radius + ``margin_m``, with ``sensors="heading"`` the nearer of the two sensors nearest
    the heading (the report's way). Keep-out boxes (odometry frame) count when one is within
    reach. No IR data ahead (NaN) is blocked, never clear.
    """

    def __init__(
        self,
        robot: RobotProfile,
        range_m: float,
        margin_m: float = 0.05,
        sensors: str = "corridor",
        zones: Sequence[tuple[float, float, float, float]] = (),
        hold_timeout_s: float | None = None,
    ):
        self.range_m = range_m
        #: the guard's ``hold_timeout`` (s; None: none): after a hold (or a stop short of
        #: something on the path) this long, ``navigate`` plans a way round before it fails
        self.hold_timeout_s = hold_timeout_s
        self.margin_m = margin_m
        self.sensors = sensors
        self.radius_m = robot.radius_m
        self.bearings_deg = tuple(robot.ir.bearings_deg)
        self.corridor = Corridor(robot)
        self.zones = tuple(zones)
        self._pairs: dict[float, tuple[int, int]] = {}
        #: the last free distance along a shared path: (ranges, path, pose, metres), so the
        #: leaf's speed cap (``waiterbt/nav/slowdown.py``) reads it without measuring again
        self.path_free: tuple[Sequence[float], SweptPath, Vec, float] | None = None

    def blocked(
        self,
        ranges: Sequence[float],
        pose: tuple[float, float],
        vx: float,
        vy: float,
        swept: SweptPath | None = None,
        stop_m: float = 0.0,
        blend_m: float = 0.0,
        range_m: float | None = None,
    ) -> Blocked | None:
        """Why moving along (vx, vy) from ``pose`` is not allowed, or None when it is clear.
        ``range_m`` stands for the rule's ``range`` in this judgement (the guard's range
        at the present speed, ``waiterbt/nodes/estop_guard.py``); None: ``range``.

        With ``swept`` (the path a leaf follows, ``sensors="corridor"`` only) the free
        distance is measured along that path (:meth:`Corridor.along_path`) instead of the
        straight ray along (vx, vy), and echoes of the place it closes on are left out; the
        straight ray along (vx, vy) still counts over ``stop_m`` (the stopping distance at
        the current speed: what the robot sweeps whatever its plan), and, for the people
        the leaf marks (``SweptPath.people``), up to the next vertex plus ``blend_m`` (how
        far a turn's blend runs on straight: the stopping distance at the mission's
        limits), at most ``range`` and the path's length."""
        within = self.range_m if range_m is None else range_m
        if swept is not None and self.sensors == "corridor":
            return self._blocked_along(ranges, pose, vx, vy, swept, stop_m, blend_m, within)
        if self.sensors == "heading":
            pair = self._pair(vx, vy)
            ahead = combine_ranges([ranges[i] for i in pair])
            sensor: int | None = min(pair, key=lambda i: _finite_or_inf(ranges[i]))
        else:
            ahead, sensor = self.corridor.nearest(ranges, vx, vy, self.margin_m)
        if math.isnan(ahead):
            return Blocked(math.nan, "no IR data")
        if ahead < within:
            return Blocked(ahead, f"sensor {sensor}")
        if self.zones and self._near_a_zone(pose):
            limit, index = self._nearest_zone(pose, vx, vy)
            if limit < within:
                return Blocked(limit, f"keep-out box {index}")
        return None

    def _blocked_along(
        self,
        ranges: Sequence[float],
        pose: tuple[float, float],
        vx: float,
        vy: float,
        swept: SweptPath,
        stop_m: float,
        blend_m: float = 0.0,
        within: float | None = None,
    ) -> Blocked | None:
        within = self.range_m if within is None else within
        x, y = pose
        outline = [(ox - x, oy - y) for ox, oy in swept.outline]
        explained = swept.explained_m
        corridor, margin = self.corridor, self.margin_m
        path = swept.ahead(pose)
        # the people the leaf marks are judged across the blind wedges beside their cones: a
        # guest seen at a cone's edge may stand across the path where no cone sees them
        spread = swept.people(ranges, pose) if swept.people is not None else None
        ahead, sensor = corridor.along_path(ranges, path, margin, outline, explained, spread)
        self.path_free = (ranges, swept, pose, ahead)
        if math.isnan(ahead):
            return Blocked(math.nan, "no IR data")
        if ahead < within:
            return Blocked(ahead, f"sensor {sensor} on the path")
        speed = math.hypot(vx, vy)
        if speed > 0.0 and stop_m > 0.0:
            # the robot's own way: over the stopping distance whatever the plan, and over the
            # whole range when it does not head along the path (it is off it) -- unless the
            # path's end is within the stopping distance: there the way to it is a few
            # millimetres across the line the robot lands on (waiterbt/nav/follow.py)
            reach = stop_m
            if len(path) > 1:
                px, py = path[1]
                n = math.hypot(px, py)
                arriving = len(path) == 2 and n <= stop_m
                if n > 1e-9 and not arriving and (px * vx + py * vy) / (n * speed) < AGREE_COS:
                    reach = max(stop_m, within)
            ray = [(0.0, 0.0), (vx / speed * reach, vy / speed * reach)]
            near, sensor = corridor.along_path(ranges, ray, margin, outline, explained, spread)
            if near < reach:
                return Blocked(near, f"sensor {sensor}")
            if swept.people is not None:
                # a person straight ahead of the motion within the range: the robot sweeps
                # that way in a turn's blend (the follower's velocity lags the polyline's
                # corner), up to the path's end, where it stops
                person = self._person_ahead(
                    ranges, pose, vx, vy, swept, path, outline, stop_m + blend_m, within
                )
                if person is not None:
                    return person
        if self.zones and self._near_a_zone(pose) and speed > 0.0:
            limit, index = self._nearest_zone(pose, vx, vy)
            if limit < within:
                return Blocked(limit, f"keep-out box {index}")
        return None

    def _person_ahead(
        self,
        ranges: Sequence[float],
        pose: Vec,
        vx: float,
        vy: float,
        swept: SweptPath,
        path: Sequence[Vec],
        outline: Sequence[Vec],
        run_on_m: float,
        within: float,
    ) -> Blocked | None:
        """A person (an echo ``swept.people`` marks) in the corridor along (vx, vy) nearer
        than ``within`` (the range), than the rest of the path (the robot stops at its end)
        and than the next vertex plus ``run_on_m`` (the blend of the turn there)."""
        assert swept.people is not None
        mask = swept.people(ranges, pose)
        if not any(mask):
            return None
        vertex = math.hypot(*path[1]) if len(path) > 1 else 0.0
        reach = min(within, _length(path), vertex + run_on_m)
        if reach <= 0.0:
            return None
        speed = math.hypot(vx, vy)
        people = [r if m else math.inf for r, m in zip(ranges, mask)]
        ray = [(0.0, 0.0), (vx / speed * reach, vy / speed * reach)]
        near, sensor = self.corridor.along_path(
            people, ray, self.margin_m, outline, swept.explained_m, True
        )
        if near < reach:
            return Blocked(near, f"sensor {sensor}: someone ahead")
        return None

    def free_along(
        self,
        ranges: Sequence[float],
        pose: Vec,
        swept: SweptPath,
        spread: Sequence[bool] | bool | None = None,
    ) -> float:
        """The free distance (m) along the shared path ``swept`` from ``pose`` (as the guard
        judges it: the disc plus ``margin``, the place's own echoes left out, ``spread`` as
        for :meth:`Corridor.along_path`); the guard's own measure of this tick when it has
        made one."""
        last = self.path_free
        if last is not None and last[0] is ranges and last[1] is swept and last[2] == pose:
            return last[3]
        x, y = pose
        outline = [(ox - x, oy - y) for ox, oy in swept.outline]
        ahead, _ = self.corridor.along_path(
            ranges, swept.ahead(pose), self.margin_m, outline, swept.explained_m, spread
        )
        self.path_free = (ranges, swept, pose, ahead)
        return ahead

    def _pair(self, vx: float, vy: float) -> tuple[int, int]:
        heading = math.atan2(vy, vx)
        pair = self._pairs.get(heading)
        if pair is None:
            if len(self._pairs) > 256:
                self._pairs.clear()
            pair = self._pairs[heading] = sensors_near(self.bearings_deg, vx, vy)
        return pair

    def _near_a_zone(self, pose: tuple[float, float]) -> bool:
        """Could a keep-out box be within the e-stop range of the robot's disc?"""
        x, y = pose
        reach = self.radius_m + self.margin_m + self.range_m
        for x0, y0, x1, y1 in self.zones:
            dx = max(x0 - x, 0.0, x - x1)
            dy = max(y0 - y, 0.0, y - y1)
            if dx * dx + dy * dy < reach * reach:
                return True
        return False

    def _nearest_zone(self, pose: tuple[float, float], vx: float, vy: float) -> tuple[float, int]:
        """The free distance along (vx, vy) to the nearest keep-out box, and that box's index."""
        best, index = math.inf, 0
        for i, zone in enumerate(self.zones):
            limit = box_clearance(zone, pose, vx, vy, self.radius_m, self.margin_m)
            if limit < best:
                best, index = limit, i
        return best, index


def _length(path: Sequence[Vec]) -> float:
    """The length of a polyline (m)."""
    return sum(math.hypot(bx - ax, by - ay) for (ax, ay), (bx, by) in zip(path, path[1:]))


def _finite_or_inf(r: float) -> float:
    return math.inf if r != r else r


def as_zones(boxes: Sequence[Any]) -> list[tuple[float, float, float, float]]:
    """Keep-out boxes [[x0, y0], [x1, y1]] (any corner order) as (x0, y0, x1, y1)."""
    return [(min(a[0], b[0]), min(a[1], b[1]), max(a[0], b[0]), max(a[1], b[1])) for a, b in boxes]
