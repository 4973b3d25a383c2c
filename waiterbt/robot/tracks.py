"""A short memory of the people the IR has seen, in the odometry frame, and where they walk.

The eight 17-degree cones leave 28-degree gaps: a guest seen by one cone can fall into a gap
as the robot moves and be seen again only inside the guard's range, too late for the speed
cap of ``waiterbt/nav/slowdown.py`` to ease up in time. So every echo the map does not
explain (a person) is kept as the points the guard would judge it by -- the edges and the
centre of its cone at the reading (``waiterbt/robot/corridor.py``) -- fixed in the odometry
frame where the robot was when the frame was measured:

- **remembered** for :data:`KEEP_S` after it was last seen, unless a cone that looks at the
  point (within :data:`LOOK_DEG` of its axis, nearer than its maximum range) reads clearly
  farther (:data:`THROUGH_M`): someone the robot sees through is gone, so a memory never holds
  the robot for nothing once a cone can look;
- **followed**: an echo of the same sensor in consecutive frames moves with the person, and
  its world-frame velocity (over :data:`TRACK_FRAMES` frames, at least :data:`WALK_MPS`,
  at most :data:`MAX_MPS`) says where they walk: the points along that motion for the next
  :data:`AHEAD_S` are judged too -- a walker closing on the path from the side counts where
  they will cross it, not only where they are.

These points feed the speed cap only (:func:`waiterbt.nav.slowdown.path_cap`): the robot
eases up and stops gently before a person it remembers or sees coming; the e-stop guard
judges only what the IR sees now, so a memory can never e-stop the robot
(``docs/navigation.md#the-guards-blind-spots``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from waiterbt.robot.profile import RobotProfile

Vec = tuple[float, float]

#: a person's echo is remembered this long after it was last seen (s)
KEEP_S = 1.5
#: a cone "looks at" a remembered point within this angle of its axis (deg; half the cone
#: is 8.5 deg: its edges are where a reading says least)
LOOK_DEG = 6.0
#: a cone looking at a remembered point that reads this much farther (m) sees through it
THROUGH_M = 0.1
#: frames of one sensor's echo the walking speed is measured over (the first and the last)
TRACK_FRAMES = 3
#: two frames' echoes of one sensor this far apart (m) are not one person
GATE_M = 0.35
#: slower than this (m/s) a track is taken to stand: the cone's width and the noise move a
#: standing guest's echo by a few centimetres a frame
WALK_MPS = 0.25
#: a measured speed is capped at this (m/s): the fastest guests walk about 1.2 m/s
MAX_MPS = 1.5
#: how far ahead in time (s) a walker's way is judged, in steps of ``AHEAD_STEP_S``
AHEAD_S = 1.0
AHEAD_STEP_S = 0.25


@dataclass
class _Track:
    """One sensor's echo of a person: its recent centre points (time, x, y) and the last
    frame's cone points (odometry frame)."""

    sensor: int
    seen_t: float
    history: list[tuple[float, float, float]] = field(default_factory=list)
    points: tuple[Vec, ...] = ()

    def velocity(self) -> Vec:
        """The world-frame velocity (m/s) over the last ``TRACK_FRAMES`` frames; (0, 0)
        with fewer, or below ``WALK_MPS``."""
        if len(self.history) < TRACK_FRAMES:
            return 0.0, 0.0
        t0, x0, y0 = self.history[-TRACK_FRAMES]
        t1, x1, y1 = self.history[-1]
        if t1 - t0 <= 1e-9:
            return 0.0, 0.0
        vx, vy = (x1 - x0) / (t1 - t0), (y1 - y0) / (t1 - t0)
        v = math.hypot(vx, vy)
        if v < WALK_MPS:
            return 0.0, 0.0
        if v > MAX_MPS:
            vx, vy = vx * MAX_MPS / v, vy * MAX_MPS / v
        return vx, vy


class EchoTracks:
    """The people the IR has seen lately (:func:`update` once a frame), as echo points in the
    odometry frame: remembered, and followed along their walk (module docstring)."""

    def __init__(self, robot: RobotProfile):
        self.radius_m = robot.radius_m
        self.max_range_m = robot.ir.max_range_m
        half = math.radians(robot.ir.fov_deg) / 2.0
        self.bearings = [math.radians(b) for b in robot.ir.bearings_deg]
        self.spread = (-half, 0.0, half)
        self.look_cos = math.cos(math.radians(LOOK_DEG))
        self.tracks: list[_Track] = []
        self._frame: Sequence[float] | None = None
        self._frame_values: tuple[float, ...] | None = None

    def update(self, t: float, pose: Vec, ranges: Sequence[float], people: Sequence[bool]) -> bool:
        """Take in the IR frame ``ranges`` (all the readings, at the odometry ``pose``) whose
        readings ``people`` marks as the map's unexplained echoes; False (nothing done) when
        it is the frame taken in last (a driver returns a frame again until the next); the
        echoes not seen for ``KEEP_S`` are forgotten either way."""
        self.tracks = [tr for tr in self.tracks if t - tr.seen_t <= KEEP_S]
        if ranges is self._frame:
            return False
        values = tuple(ranges)
        if values == self._frame_values:
            return False
        self._frame, self._frame_values = ranges, values
        x, y = pose
        r0 = self.radius_m
        old = {tr.sensor: tr for tr in self.tracks if tr.seen_t < t}
        kept: list[_Track] = []
        for i, (b, r, person) in enumerate(zip(self.bearings, values, people)):
            if not person or not math.isfinite(r):
                continue
            sx, sy = x + r0 * math.cos(b), y + r0 * math.sin(b)
            cx, cy = sx + r * math.cos(b), sy + r * math.sin(b)
            pts = tuple((sx + r * math.cos(b + d), sy + r * math.sin(b + d)) for d in self.spread)
            tr = old.pop(i, None)
            if tr is None or math.hypot(cx - tr.history[-1][1], cy - tr.history[-1][2]) > GATE_M:
                if tr is not None:
                    kept.append(tr)  # another person in that cone now: keep the old as memory
                tr = _Track(i, t)
            tr.seen_t = t
            tr.history = [*tr.history[-(TRACK_FRAMES - 1) :], (t, cx, cy)]
            tr.points = pts
            kept.append(tr)
        taken = {id(tr) for tr in kept}
        for tr in self.tracks:
            if id(tr) in taken:
                continue
            if t - tr.seen_t <= KEEP_S and not self._seen_through(tr, pose, values):
                kept.append(tr)
        self.tracks = kept
        return True

    def _seen_through(self, tr: _Track, pose: Vec, ranges: Sequence[float]) -> bool:
        """Does a cone look at the track's remembered centre and read clearly farther?"""
        _, px, py = tr.history[-1]
        x, y = pose
        r0 = self.radius_m
        for b, r in zip(self.bearings, ranges):
            if r != r:
                continue  # no data: it says nothing
            cb, sb = math.cos(b), math.sin(b)
            dx, dy = px - (x + r0 * cb), py - (y + r0 * sb)
            d = math.hypot(dx, dy)
            if d <= 1e-9 or d > self.max_range_m - THROUGH_M:
                continue
            if (dx * cb + dy * sb) / d < self.look_cos:
                continue
            if r == math.inf or r > d + THROUGH_M:
                return True
        return False

    def points(self, t: float) -> list[Vec]:
        """The echo points to judge at time ``t`` (odometry frame): every remembered track's
        cone points, and for a walking one those points moved along its velocity every
        ``AHEAD_STEP_S`` up to ``AHEAD_S`` ahead of ``t``."""
        out: list[Vec] = []
        steps = round(AHEAD_S / AHEAD_STEP_S)
        for tr in self.tracks:
            out.extend(tr.points)
            vx, vy = tr.velocity()
            if vx == 0.0 and vy == 0.0:
                continue
            since = t - tr.seen_t
            for k in range(1, steps + 1):
                tau = since + k * AHEAD_STEP_S
                out.extend((qx + vx * tau, qy + vy * tau) for qx, qy in tr.points)
        return out

    def __bool__(self) -> bool:
        return bool(self.tracks)
