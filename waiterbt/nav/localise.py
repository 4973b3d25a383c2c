"""Localisation against the map: a map -> odometry correction from the IR ranges.

The odometry drifts (``docs/navigation.md#odometry-drift``), so the walls and tables of the
map stand a few centimetres off where the belief puts them. As AMCL or a scan matcher does
for a ROS robot, this module estimates the offset between the odometry frame and the map
frame from the ranges the IR reads against the ranges the map predicts, and publishes it as
a correction of the map <-> odometry transform
(``docs/navigation.md#localisation-against-the-map``):

    map = odometry + start + offset

The odometry itself is never changed: what follows a path in the odometry frame (the
follower, the guards judging the shared path) keeps one consistent belief, and only the
transform the paths are planned through moves.

- **The estimate** is a linear Kalman filter on ``offset`` (x, y; the robot never turns,
  and the drift is in the wheels' distances, not in a heading) and on the odometry's
  systematic error ``A`` (the offset changes by ``A`` times each displacement: a wheel's
  radius off by a few per cent, ``SCALE_SIGMA``), so the offset is carried on where no wall
  is in reach -- and undone on the way back. The uncertainty grows with the distance driven
  (``A``'s share, and ``SLIP_M_PER_SQRT_M`` for the random part) and falls with each IR
  reading the map explains.
- **A reading** of sensor ``i`` is compared with the range the map predicts from the
  corrected belief (the world model's ray casting against the map's shapes, through the
  same 17 deg cone: :class:`~waiterbt.world.raycast.IRArray`); its sensitivity to the
  offset is the predicted range's gradient (central differences of 1 cm).
- **Gating**: a reading is used only if both it and the prediction are within the IR's
  range, the prediction is smooth there (the two one-sided differences agree: no table's
  edge or the cone's nearest ray switching between walls), the echo is not grazing (slope at
  most ``MAX_SLOPE``), and its difference from the prediction is within ``GATE_SIGMAS``
  standard deviations (at least ``GATE_MIN_M``, at most ``GATE_MAX_M``) -- and never more
  than ``NEAR_MAX_M`` nearer than predicted: a reading that much nearer is something the
  map does not have in front of the wall (a person), not drift.
- **Applied smoothly**: the correction the paths are converted with (``applied``) follows
  the estimate at most ``APPLY_MPS``, so a path being followed is moved under the robot by
  at most a centimetre every update -- a re-aim of half a degree, never a jump.

Only :class:`~waiterbt.robot.perception.Observation` is read (its odometry ``pose`` and
``ranges``), the interface the simulator and the real and ROS drivers all fill: on the real
robot the same correction runs from the Multiflex ranges.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from waiterbt.robot.profile import RobotProfile
    from waiterbt.world.places import NavMap

#: the odometry's systematic error: the offset changes by ``A`` times each displacement the
#: odometry reports, ``A`` a 2 x 2 matrix fixed for the run (a wheel's effective radius off
#: by a few per cent: ``wheel_scale`` of ``docs/navigation.md#odometry-drift``); its entries'
#: prior standard deviation
SCALE_SIGMA = 0.03
#: ... and the random part (roller slip): the offset's standard deviation grows by this
#: times the square root of the distance driven (m per sqrt(m))
SLIP_M_PER_SQRT_M = 0.01
#: one reading's standard deviation against the map (m): the IR's 1 cm noise plus the map's
#: and the cone's approximation
READING_SIGMA_M = 0.02
#: a reading further from the prediction than this many standard deviations is not used ...
GATE_SIGMAS = 3.0
#: ... but the gate is never narrower than this (m)
GATE_MIN_M = 0.04
#: ... nor wider than this (m): a reading farther off the map than the drift ever puts it is
#: the map being wrong there (a table moved) or something in front, not the drift
GATE_MAX_M = 0.15
#: a reading more than this (m) nearer than the map predicts is something in front of the
#: map's surface (a person), never used
NEAR_MAX_M = 0.12
#: the gradient of the predicted range: central differences of this step (m); a reading is
#: used only if its one-sided differences agree to within ``SMOOTH_SLOPE`` ...
STEP_M = 0.01
SMOOTH_SLOPE = 0.3
#: ... and the slope is at most this (a surface met at a grazing angle is not used)
MAX_SLOPE = 2.5
#: the correction the paths use follows the estimate at most this fast (m/s)
APPLY_MPS = 0.05
#: an update this long (s) after the last one follows a drive nobody watched (another node
#: drove: ``seek_guest``, ``dock``): the offset is not carried on by ``A`` over it (the
#: odometry's net displacement says nothing of the path driven, and ``A`` learned near a few
#: walls is least sure over metres), its uncertainty grows instead
#: (``docs/navigation.md#localisation-against-the-map``)
GAP_S = 1.0


class MapLocaliser:
    """The map -> odometry correction of one run, from the IR against the map.

    Call :meth:`update` with each observation (odometry pose, IR ranges) and the mission
    time; :attr:`estimate` is the filter's offset and :attr:`applied` the smoothed one the
    paths are converted with (both m, added to ``odometry + start`` to give the map frame).
    """

    def __init__(self, nav_map: NavMap, robot: RobotProfile):
        from waiterbt.world.geometry import build_scene
        from waiterbt.world.raycast import IRArray

        self.nav_map = nav_map
        self.max_range_m = robot.ir.max_range_m
        self.ir = IRArray(robot.ir, robot.radius_m, build_scene(nav_map.world))
        #: the offset (m) and ``A`` (row by row)
        self.state = np.zeros(6)
        #: their covariance: the start pose is known, ``A`` is not
        self.cov = np.diag([0.0, 0.0] + [SCALE_SIGMA**2] * 4)
        self.applied = np.zeros(2)
        self._last_pose: tuple[float, float] | None = None
        self._last_t: float | None = None
        self._prev: np.ndarray | None = None
        self._none = (np.zeros((0, 2)), np.zeros(0))
        #: readings used and gated out, for the tests and the benchmarks
        self.used = 0
        self.gated = 0

    @property
    def estimate(self) -> np.ndarray:
        """The filter's offset (m)."""
        return self.state[:2]

    @property
    def offset_cov(self) -> np.ndarray:
        """The offset's covariance (m^2)."""
        return self.cov[:2, :2]

    def to_map(self, odom: Sequence[float], applied: bool = True) -> tuple[float, float]:
        """``odom`` (odometry frame) in the map frame, corrected."""
        c = self.applied if applied else self.estimate
        s = self.nav_map.start
        return (float(odom[0]) + s[0] + float(c[0]), float(odom[1]) + s[1] + float(c[1]))

    def to_odometry(self, p: Sequence[float]) -> tuple[float, float]:
        """``p`` (map frame) in the odometry frame, through the applied correction."""
        s, c = self.nav_map.start, self.applied
        return (float(p[0]) - s[0] - float(c[0]), float(p[1]) - s[1] - float(c[1]))

    def predicted(self, x: float, y: float) -> np.ndarray:
        """The ranges the map predicts for a robot at (x, y) of the map frame (m)."""
        return self.ir.true_ranges(x, y, *self._none)

    def rows(
        self, here: tuple[float, float], ranges: Sequence[float] | np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The readings the map explains at ``here`` (map frame): their innovations
        (reading less prediction, m), gradients (the prediction's change per metre of the
        offset, one row each) and the sensors' indices; smooth, in range, not grazing."""
        x, y = here
        h = STEP_M
        # the five casts as one, in the order (and so with the culls) of five predicted()s
        casts = self.ir.true_ranges_many(((x, y), (x + h, y), (x - h, y), (x, y + h), (x, y - h)))
        return _gated(casts.tolist(), _floats(ranges), h, self.max_range_m)

    def update(self, t: float, pose: tuple[float, float], ranges: Sequence[float]) -> None:
        """One observation at mission time ``t``: the odometry ``pose`` and the IR
        ``ranges``. A reading is used on the observation where it is new (it differs from
        the last one): the IR frame is measured then, where the odometry is -- between
        frames the array repeats its last (up to 0.16 s old on the Multiflex, a few
        centimetres behind a moving robot). Then the offset is carried on by ``A`` times the
        distance driven since the last update, the new readings the map explains are folded
        in, and :attr:`applied` moves towards the estimate (at most ``APPLY_MPS``)."""
        r = np.asarray(ranges, dtype=float)
        prev, self._prev = self._prev, r
        last_t, self._last_t = self._last_t, t
        if prev is None or last_t is None or self._last_pose is None or prev.shape != r.shape:
            self._last_pose = pose
            return
        with np.errstate(invalid="ignore"):
            fresh = ~((r == prev) | (np.isnan(r) & np.isnan(prev)))
        if fresh.any() and t - last_t > GAP_S:
            # a drive nobody watched: no carry by A; the offset is as unsure as the drive
            # could have made it (A's prior and the slip over at least the net distance)
            last = self._last_pose
            d = math.hypot(pose[0] - last[0], pose[1] - last[1])
            self._last_pose = pose
            grow = (SCALE_SIGMA * d) ** 2 + SLIP_M_PER_SQRT_M**2 * d
            self.cov[:2, :2] += np.eye(2) * grow
            self.cov[:2, 2:] = 0.0
            self.cov[2:, :2] = 0.0
            if self.cov[0, 0] + self.cov[1, 1] > 0.0:
                self._fold(self.to_map(pose, applied=False), np.where(fresh, r, np.nan))
        elif fresh.any():
            last = self._last_pose
            dx, dy = pose[0] - last[0], pose[1] - last[1]
            self._last_pose = pose
            # predict: the offset moves by A times the displacement
            f = np.eye(6)
            f[0, 2:4] = (dx, dy)
            f[1, 4:6] = (dx, dy)
            self.state = f @ self.state
            self.cov = f @ self.cov @ f.T
            self.cov[:2, :2] += np.eye(2) * (SLIP_M_PER_SQRT_M**2 * math.hypot(dx, dy))
            if self.cov[0, 0] + self.cov[1, 1] > 0.0:
                self._fold(self.to_map(pose, applied=False), np.where(fresh, r, np.nan))
        step = APPLY_MPS * max(t - last_t, 0.0)
        gap = self.estimate - self.applied
        n = float(np.hypot(*gap))
        self.applied = self.applied + (gap if n <= step else gap * (step / n))

    def _fold(self, here: tuple[float, float], ranges: Sequence[float] | np.ndarray) -> None:
        """The Kalman update with the gated readings at ``here`` (map frame, the estimate's)."""
        z, g, _ = self.rows(here, ranges)
        if not len(z):
            return
        # the prediction grows by g . d when the true offset is d more than the estimate
        p = self.cov[:2, :2]
        spread = np.einsum("ij,jk,ik->i", g, p, g) + READING_SIGMA_M**2
        gate = np.clip(GATE_SIGMAS * np.sqrt(spread), GATE_MIN_M, GATE_MAX_M)
        keep = (np.abs(z) <= gate) & (z >= -NEAR_MAX_M)
        self.gated += int((~keep).sum())
        z, g = z[keep], g[keep]
        if not len(z):
            return
        self.used += len(z)
        # the reading is the map's prediction at the true position, here + d (d: the true
        # offset less the estimate), so r - p(here) = g . d
        h = np.zeros((len(z), 6))
        h[:, :2] = g
        s = h @ self.cov @ h.T + np.eye(len(z)) * READING_SIGMA_M**2
        k = self.cov @ h.T @ np.linalg.inv(s)
        self.state = self.state + k @ z
        self.cov = (np.eye(6) - k @ h) @ self.cov
        self.cov = (self.cov + self.cov.T) / 2.0


# the squared slope's bounds outside which ``hypot(gx, gy) <= MAX_SLOPE`` is decided by
# ``gx * gx + gy * gy`` alone (each within a few ulps, hypot within one): between them
# NumPy's hypot decides, as it did over the arrays
_SLOPE2_LOW = MAX_SLOPE * MAX_SLOPE * (1.0 - 1e-12)
_SLOPE2_HIGH = MAX_SLOPE * MAX_SLOPE * (1.0 + 1e-12)


def _floats(values: Sequence[float] | np.ndarray) -> list[float]:
    if isinstance(values, np.ndarray):
        return values.astype(float, copy=False).tolist()
    return [float(v) for v in values]


def _gated(
    casts: list[list[float]], r: list[float], h: float, top: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`MapLocaliser.rows` from the five casts (here, x + h, x - h, y + h, y - h) and
    the readings, in plain floats: per sensor the same operations NumPy did elementwise on
    the eight (8 sensors: a dozen NumPy calls on arrays of 8 cost more than the loop)."""
    p0s, pxa, pxb, pya, pyb = casts
    two_h = 2 * h
    isfinite = math.isfinite
    z: list[float] = []
    g: list[list[float]] = []
    idx: list[int] = []
    for i, (p0, ri) in enumerate(zip(p0s, r)):
        if not (isfinite(ri) and isfinite(p0) and p0 <= top and ri <= top):
            continue
        ax, bx, ay, by = pxa[i], pxb[i], pya[i], pyb[i]
        gx = (ax - bx) / two_h
        gy = (ay - by) / two_h
        if not (isfinite(gx) and isfinite(gy)):
            continue
        if not (
            abs((ax - p0) - (p0 - bx)) / h <= SMOOTH_SLOPE
            and abs((ay - p0) - (p0 - by)) / h <= SMOOTH_SLOPE
        ):
            continue
        s2 = gx * gx + gy * gy
        if s2 > _SLOPE2_HIGH or (s2 >= _SLOPE2_LOW and not np.hypot(gx, gy) <= MAX_SLOPE):
            continue
        z.append(ri - p0)
        g.append([gx, gy])
        idx.append(i)
    if not idx:
        return np.zeros(0), np.zeros((0, 2)), np.zeros(0, dtype=np.intp)
    return np.array(z), np.array(g), np.array(idx, dtype=np.intp)


def localiser(run: object) -> MapLocaliser | None:
    """The run's :class:`MapLocaliser` (made on first use), or None when the run has no map.
    One per run, shared by every node of the mission that plans on the map (``navigate``,
    ``seek_guest``, ``guest_ahead``)."""
    loc = getattr(run, "_map_localiser", None)
    if loc is None:
        nav_map = getattr(run, "nav_map", None)
        if nav_map is None:
            return None
        loc = MapLocaliser(nav_map, run.robot)  # type: ignore[attr-defined]
        setattr(run, "_map_localiser", loc)  # noqa: B010 - per-run state, not a context field
    return loc


def to_map(run: object, odom: Sequence[float]) -> tuple[float, float]:
    """``odom`` (odometry frame) in the map frame through the run's correction: what every
    node that plans on the map or places an echo on it converts the belief with, so that
    ``navigate``, ``seek_guest`` and ``guest_ahead`` share one estimate of where the robot
    is. Only for a run with a map (the nodes that call it require one)."""
    return _required(run).to_map(odom)


def to_odometry(run: object, p: Sequence[float]) -> tuple[float, float]:
    """``p`` (map frame) in the odometry frame through the run's correction (the inverse of
    :func:`to_map`): a path planned on the map is followed in the odometry frame."""
    return _required(run).to_odometry(p)


def _required(run: object) -> MapLocaliser:
    """The run's localiser; a run without a map has none (a caller's mistake, not a state)."""
    loc = localiser(run)
    if loc is None:
        raise RuntimeError("no map: the run's belief has no map frame to convert to")
    return loc


def localise(run: object) -> tuple[float, float]:
    """Fold the run's latest observation into its map correction; returns how far (m, in
    the odometry frame) a path being followed moves with the applied correction's change
    -- (0, 0) when it did not change, or when there is no map or observation. Called by
    the node that drives, every tick: a second call in the same tick changes nothing (the
    frame is no longer new and no time has passed)."""
    loc = localiser(run)
    obs = getattr(run, "obs", None)
    if loc is None or obs is None:
        return (0.0, 0.0)
    before = loc.applied
    loc.update(run.clock.now(), run.pose(), obs.ranges)  # type: ignore[attr-defined]
    dx, dy = (float(v) for v in before - loc.applied)
    return (dx, dy)
