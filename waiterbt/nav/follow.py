"""Follow a path as one continuous motion with the shared motion engine.

A path is a polyline. On each straight the follower asks the engine for the mission's top
speed along it (a velocity intent: Ruckig's time-optimal, jerk-limited ramp) and, exactly
when the jerk-limited braking distance to the next corner's speed is left (a 1-D Ruckig
solve from the current state, every tick), for that corner speed. At the corner it asks for
the same speed along the next straight: the engine turns the velocity along a straight line
in velocity space, one jerk-limited change of ``dv = 2 v sin(theta / 2)`` for a turn of
``theta``, started ``L = v T / 2`` before the corner so that it ends ``L`` after it
(``T``: the change's duration). The robot never stops at a corner.

Corner speeds (:func:`corner_speed`): the largest speed, up to the top speed, for which

- the slosh model (:func:`~waiterbt.motion.slosh.simulate_slosh`, the glass at rest before
  the turn, 3 s of liquid after it) keeps the rise within ``margin`` of the freeboard;
- the turn cuts the corner by at most its allowance (the closest approach of the blended
  path to the corner, ``docs/navigation.md``: it comes off the clearance): ``cut_m`` plus
  the room the free space leaves round that corner (:func:`corner_room`), so where the room
  allows the arc is wider and the corner faster;
- the turn's run-in and run-out ``L`` fit in half of each straight.

After each corner, and on a straight whenever the belief (odometry) is more than half a
degree off the line to the next corner, the heading is re-aimed from the belief at that
corner, so odometry errors do not add up along the path.

The last straight lands on the goal in its own deceleration (``docs/navigation.md``): a little
before its braking point the follower sets a position intent along the line, at the point
where the *command* must end for the odometry to end on the goal -- the belief's error, the
motors' lag and the ticks' hold all folded in (:meth:`PathFollower.landing_offset`) -- and
re-targets it while the robot can still stop there without turning back. Ruckig's
time-optimal landing from cruise is the same braking as the velocity intent's, so the trip
ends when the path's motion ends. Only a residual above ``tolerance_m`` that this could not
take up (sideways, or at a speed cap) is left to a short rest-to-rest move.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from ruckig import (
    ControlInterface,
    InputParameter,
    Result,
    Ruckig,
    RuckigError,
    Trajectory,
)

from waiterbt.motion.engine import MotionEngine, MotionState
from waiterbt.motion.limits import Limits
from waiterbt.motion.plan import Planner
from waiterbt.motion.shaping import Shaper
from waiterbt.motion.slosh import Glass, simulate_slosh

Vec = tuple[float, float]

#: on a straight, the heading is re-aimed at the corner when it is off by this much (deg) ...
REAIM_DEG = 0.5
#: ... and the corner is still this far away (m)
REAIM_MIN_M = 0.3
#: a speed cap lifted by less than this (m/s) does not speed the robot up again: no new
#: intent every tick for a cap that wavers with the IR's noise
CAP_RAISE_MPS = 0.03
#: the liquid is followed this long after a turn when judging its slosh (s)
SLOSH_AFTER_S = 3.0
#: the last straight's position intent starts this much (m) before the braking distance from
#: the top speed (the time-optimal landing cruises it first: it costs nothing)
LANDING_SPARE_M = 0.02
#: the landing's target is moved when the belief says it is off by more than this (m) ...
RETARGET_M = 0.002
#: ... and only if the move costs at most this share of a tick (a retarget near the end
#: would cost more time than the few millimetres are worth)
RETARGET_TICKS = 0.5


@dataclass(frozen=True)
class Turn:
    """A corner: its speed (m/s), run-in/run-out ``blend_m`` and corner cut ``cut_m``;
    ``extra_m``: how much longer the run-out is than the run-in (a shaped turn's)."""

    speed: float
    blend_m: float
    cut_m: float
    slosh_ratio: float
    extra_m: float = 0.0


def turn_profile(
    speed: float,
    theta: float,
    limits: Limits,
    glass: Glass,
    dt: float,
    shaper: Shaper | None = None,
    lag_s: float = 0.0,
) -> Turn:
    """What turning by ``theta`` (rad) at ``speed`` does: run-in, corner cut, peak slosh.

    With ``shaper`` (the ``slosh`` profile's) the whole corner is modelled as the engine and
    the follower drive it: braking from the top speed, the turn, speeding up again, each
    shaped, through the motors' ``lag_s``, the liquid followed to rest
    (:func:`_shaped_turn`)."""
    if speed <= 0.0 or theta <= 1e-9:
        return Turn(speed, 0.0, 0.0, 0.0)
    if shaper is not None:
        return _shaped_turn(speed, theta, limits, glass, dt, shaper, lag_s)
    d2 = (math.cos(theta), math.sin(theta))
    pieces = Planner().velocity(
        (0.0, 0.0, speed, 0.0, 0.0, 0.0), (speed * d2[0], speed * d2[1]), limits, limits.speed
    )
    line = pieces[0]
    duration = line.duration
    n = max(int(math.ceil(duration / dt)), 2)
    t = np.linspace(0.0, duration, n + 1)
    samples = np.array([line.sample(float(s)) for s in t])
    blend = speed * duration / 2.0
    mid = line.sample(duration / 2.0)
    # the corner is `blend` ahead of the start along x
    cut = math.hypot(mid[0] - blend, mid[1])
    after = np.arange(1, int(SLOSH_AFTER_S / dt) + 1) * dt + duration
    tt = np.concatenate([t, after])
    ax = np.concatenate([samples[:, 4], np.zeros(len(after))])
    ay = np.concatenate([samples[:, 5], np.zeros(len(after))])
    rise = simulate_slosh(tt, ax, ay, glass)
    return Turn(speed, blend, cut, float(rise.max()) / glass.freeboard_m)


def _shaped_turn(
    speed: float, theta: float, limits: Limits, glass: Glass, dt: float, shaper: Shaper, lag: float
) -> Turn:
    """A corner of the ``slosh`` profile (docs/motion.md#corners-limited-by-the-liquid).

    The reference (the unshaped S-curve) brakes from the top speed to ``speed``, holds it for
    the shaper's length (until the shaped command has braked too: the follower starts the
    turn when the command reaches the run-in), turns, holds for the shaper's length again
    (until the engine reports the turn done) and speeds up to the top speed along the new
    heading. The command is the shaped reference; the base follows it through the lag, and
    its true acceleration drives the liquid. The shaped command runs ``speed`` times the
    shaper's mean delay behind the reference, so the run-in is that much longer: the
    reference's turn, symmetric about the corner, is then on the path's corner, and the cut
    is the command's closest approach to it."""
    top, d2 = limits.speed, (math.cos(theta), math.sin(theta))
    planner, wait = Planner(), shaper.delay_s
    chain: list[tuple[float, list]] = []  # (begins at, pieces)
    braked = 0.0
    if speed < top - 1e-12:
        chain.append(
            (0.0, planner.velocity((0.0, 0.0, top, 0.0, 0.0, 0.0), (speed, 0.0), limits, top))
        )
        braked = sum(p.duration for p in chain[-1][1][:-1])
    turn_at = braked + wait
    h = dt / 4.0

    def ref(t: float) -> tuple:
        if not chain or t < chain[0][0]:
            return (top * t, 0.0, top, 0.0, 0.0, 0.0)
        i = len(chain) - 1
        while chain[i][0] > t:
            i -= 1
        local = t - chain[i][0]
        for piece in chain[i][1]:
            if local < piece.duration:
                return piece.sample(local)
            local -= piece.duration
        return chain[i][1][-1].sample(local)

    start = ref(turn_at)
    pieces = planner.velocity(start, (speed * d2[0], speed * d2[1]), limits, top)
    turn_s = sum(p.duration for p in pieces[:-1])
    chain.append((turn_at, pieces))
    t1 = turn_at + turn_s + wait
    chain.append((t1, planner.velocity(ref(t1), (top * d2[0], top * d2[1]), limits, top)))
    end = t1 + sum(p.duration for p in chain[-1][1][:-1]) + wait + SLOSH_AFTER_S
    times = np.arange(-wait, end + h / 2.0, h)
    cmd = np.zeros((times.size, 6))
    for amp, delay in zip(shaper.amplitudes, shaper.times):
        cmd += amp * np.array([ref(float(t) - delay) for t in times])
    # the base through the lag (exact for a command held over each sub-step)
    decay = math.exp(-h / max(lag, 1e-9)) if lag > 0.0 else 0.0
    v = np.array([top, 0.0])
    acc = np.zeros((times.size, 2))
    for k in range(times.size):
        u = cmd[k, 2:4]
        acc[k] = (u - v) / lag if lag > 0.0 else cmd[k, 4:6]
        v = u + (v - u) * decay
    rise = simulate_slosh(times, acc[:, 0], acc[:, 1], glass)
    half = speed * turn_s / 2.0
    corner = (start[0] + half, start[1])
    during = (times >= turn_at - h) & (times <= turn_at + turn_s + wait + h)
    cut = float(np.min(np.hypot(cmd[during, 0] - corner[0], cmd[during, 1] - corner[1])))
    lead = speed * sum(a * t for a, t in zip(shaper.amplitudes, shaper.times))
    ratio = float(rise.max()) / glass.freeboard_m
    # run-in: half the turn plus the lead; run-out: half the turn plus the shaper's length less
    # the lead
    return Turn(speed, half + lead, cut, ratio, speed * wait - 2.0 * lead)


def corner_speed(
    theta: float,
    limits: Limits,
    glass: Glass,
    margin: float,
    cut_m: float,
    max_blend_m: float,
    dt: float,
    shaper: Shaper | None = None,
    lag_s: float = 0.0,
) -> Turn:
    """The fastest turn by ``theta`` (rad) within the slosh ``margin``, ``cut_m`` and
    ``max_blend_m`` (bisection on the speed, 1 mm/s); ``shaper`` and ``lag_s``: see
    :func:`turn_profile`."""

    def fits(turn: Turn) -> bool:
        return (
            turn.slosh_ratio <= margin
            and turn.cut_m <= cut_m
            and turn.blend_m + max(turn.extra_m, 0.0) <= max_blend_m
        )

    top = turn_profile(limits.speed, theta, limits, glass, dt, shaper, lag_s)
    if fits(top):
        return top
    lo, hi = 0.0, limits.speed
    best = Turn(0.0, 0.0, 0.0, 0.0)
    while hi - lo > 1e-3:
        mid = (lo + hi) / 2.0
        turn = turn_profile(mid, theta, limits, glass, dt, shaper, lag_s)
        if fits(turn):
            lo, best = mid, turn
        else:
            hi = mid
    return best


def corner_room(path: Sequence[Vec], free: object) -> list[float]:
    """The room (m) round each inner corner of ``path``: how far the path within half a leg of
    the corner (as far as a turn's run-in and run-out may reach) stays inside ``free`` (a
    shapely area: where the robot's centre keeps the planner's clearance).

    A blended turn keeps within its cut of the path it rounds, so cutting a corner by
    ``cut_m`` plus this room keeps at least the planner's clearance less ``cut_m`` -- what a
    fixed cut of ``cut_m`` keeps (docs/motion.md#corners-limited-by-the-liquid). A corner
    on an obstacle's grown outline (every corner of a shortest path) has no room; 0 as well
    where the path leaves ``free``.
    """
    import shapely

    boundary = shapely.boundary(free)
    pts = [(float(p[0]), float(p[1])) for p in path]
    out = []
    for k in range(1, len(pts) - 1):
        a, b, c = pts[k - 1], pts[k], pts[k + 1]
        ua, uc = _unit(b, a), _unit(b, c)
        ha, hc = math.dist(a, b) / 2.0, math.dist(b, c) / 2.0
        near = shapely.LineString(
            [(b[0] + ha * ua[0], b[1] + ha * ua[1]), b, (b[0] + hc * uc[0], b[1] + hc * uc[1])]
        )
        inside = bool(shapely.covers(free, near))
        out.append(float(shapely.distance(near, boundary)) if inside else 0.0)
    return out


def wider_corners(
    path: Sequence[Vec], free: object, limits: Limits, off_m: float = 0.2
) -> list[Vec]:
    """``path`` with each pair of corners that turn the same way on either side of a straight
    too short for both their turns at the top speed (their run-ins, ``L = v T / 2``, add up
    to more than it) taken as one corner, where the legs on either side meet (at most
    ``off_m`` from that straight), when the way there stays inside ``free`` (a shapely area:
    where the robot's centre keeps the planner's clearance). A shortest path rounds a
    table's grown polygon by two small turns 0.42 m apart: at 0.4879 m/s, 0.3 m/s², 0.5
    m/s³ each blended turn gets only half of that straight and is taken at 0.36-0.38 m/s;
    one turn of both angles has whole legs and is taken at the top speed
    (docs/motion.md#corners-limited-by-the-liquid). The meeting point lies on the far side
    of the short straight from the table, so the path keeps its clearance; the path is a
    few centimetres longer, so corners that fit as they are stay as they are."""
    import shapely

    pts = [(float(p[0]), float(p[1])) for p in path]
    k = 1
    while k + 2 < len(pts):
        a, b, c, d = pts[k - 1], pts[k], pts[k + 1], pts[k + 2]
        runs = _run_in(turn_angle(a, b, c), limits) + _run_in(turn_angle(b, c, d), limits)
        meet = _meeting(a, b, c, d) if math.dist(b, c) < runs else None
        if meet is not None and _off_segment(meet, b, c) <= off_m:
            way = shapely.LineString([b, meet, c])
            if bool(shapely.covers(free, way)):
                pts[k : k + 2] = [meet]
                continue  # the new corner may pair with the next one
        k += 1
    return pts


def _run_in(theta: float, limits: Limits) -> float:
    """A turn's run-in at the top speed: ``L = v T / 2`` (m), ``T`` the duration of the
    jerk-limited change of velocity by ``theta`` (rad)."""
    v = limits.speed
    dv = 2.0 * v * math.sin(theta / 2.0)
    a, j = limits.accel, limits.jerk
    change = dv / a + a / j if dv * j >= a * a else 2.0 * math.sqrt(dv / j)
    return v * change / 2.0


def _meeting(a: Vec, b: Vec, c: Vec, d: Vec) -> Vec | None:
    """Where the line a -> b, on beyond ``b``, meets the line d -> c, on beyond ``c``, when
    the turns at ``b`` and ``c`` go the same way; else None."""
    u, w = _unit(a, b), _unit(c, d)
    m = _unit(b, c)
    turn1 = u[0] * m[1] - u[1] * m[0]
    turn2 = m[0] * w[1] - m[1] * w[0]
    if turn1 * turn2 <= 1e-12:
        return None
    den = u[0] * w[1] - u[1] * w[0]
    if abs(den) < 1e-9:
        return None
    # b + s u = c - t w
    ex, ey = c[0] - b[0], c[1] - b[1]
    s = (ex * w[1] - ey * w[0]) / den
    t = -(ex * u[1] - ey * u[0]) / den
    if s < 0.0 or t < 0.0:
        return None
    return (b[0] + s * u[0], b[1] + s * u[1])


def _off_segment(p: Vec, a: Vec, b: Vec) -> float:
    """The distance from ``p`` to the segment a-b."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    n2 = dx * dx + dy * dy
    t = 0.0 if n2 == 0.0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / n2))
    return math.hypot(a[0] + t * dx - p[0], a[1] + t * dy - p[1])


class Braking:
    """Jerk-limited braking distances along a line (one reused 1-D Ruckig solver)."""

    def __init__(self) -> None:
        self._otg = Ruckig(1)
        self._inp = InputParameter(1)
        self._inp.control_interface = ControlInterface.Velocity

    def distance(self, v0: float, a0: float, v1: float, limits: Limits) -> float:
        """How far the robot goes from speed ``v0``, acceleration ``a0`` until it holds ``v1``."""
        inp = self._inp
        inp.current_position = [0.0]
        inp.current_velocity = [v0]
        inp.current_acceleration = [a0]
        inp.target_velocity = [v1]
        inp.target_acceleration = [0.0]
        inp.max_velocity = [max(limits.speed, abs(v0), abs(v1))]
        inp.max_acceleration = [max(limits.accel, abs(a0))]
        inp.max_jerk = [limits.jerk]
        traj = Trajectory(1)
        try:
            result = self._otg.calculate(inp, traj)
        except RuckigError:  # no braking profile: as if it never stopped (the caller waits)
            return math.inf
        if result not in (Result.Working, Result.Finished):
            return math.inf
        pos, _, _ = traj.at_time(traj.duration)
        return float(pos[0])


def _along(a: Vec, b: Vec, u: Vec) -> float:
    """How far ``b`` lies beyond ``a`` along the unit vector ``u``."""
    return (b[0] - a[0]) * u[0] + (b[1] - a[1]) * u[1]


def _unit(a: Vec, b: Vec) -> Vec:
    dx, dy = b[0] - a[0], b[1] - a[1]
    n = math.hypot(dx, dy)
    return (dx / n, dy / n) if n > 1e-12 else (1.0, 0.0)


def turn_angle(a: Vec, b: Vec, c: Vec) -> float:
    """The heading change at ``b`` on the way a -> b -> c, in [0, pi] rad."""
    u, w = _unit(a, b), _unit(b, c)
    return math.acos(max(-1.0, min(1.0, u[0] * w[0] + u[1] * w[1])))


class PathFollower:
    """Drives the engine along ``path`` (odometry frame) with the robot's belief each tick.

    Call :meth:`step` once per tick, before the engine steps; it returns True once the
    robot is at rest at the path's end (within ``tolerance_m`` of its belief). ``cache``
    (a dict the caller keeps) remembers corner speeds between paths; ``lag_s`` is the
    motors' lag: the belief is carried that far ahead along the commanded velocity, and at
    the end the wheels are given three of it to come to rest before a residual is measured.
    ``room`` (one per inner corner, :func:`corner_room`) widens each corner's cut beyond
    ``cut_m`` where the room allows. ``shaper``: the engine's, with the ``slosh`` profile
    (its corners are modelled shaped, through the lag: :func:`turn_profile`).
    """

    def __init__(
        self,
        path: Sequence[Vec],
        limits: Limits,
        glass: Glass,
        margin: float,
        cut_m: float,
        dt: float,
        tolerance_m: float = 0.02,
        cache: dict | None = None,
        lag_s: float = 0.0,
        room: Sequence[float] | None = None,
        shaper: Shaper | None = None,
    ):
        self.path: list[Vec] = [(float(p[0]), float(p[1])) for p in path]
        self.limits = limits
        self.dt = dt
        self.tolerance_m = tolerance_m
        self.lag_s = lag_s
        legs = [math.dist(a, b) for a, b in zip(self.path, self.path[1:])]
        self.turns: list[Turn] = [Turn(0.0, 0.0, 0.0, 0.0)]  # the start: from rest
        self.braking = Braking()
        self._planner = Planner()
        #: a shaped command runs this long (the shaper's mean delay) behind its reference
        self.lead_s = sum(a * t for a, t in zip(shaper.amplitudes, shaper.times)) if shaper else 0.0
        #: ... and ends a change this much later (the shaper's length)
        self.shaper_s = shaper.delay_s if shaper else 0.0
        #: the last straight lands by a position intent from this far (m) before its end: the
        #: braking distance from the top speed, a tick and a spare
        top = limits.speed
        self.landing_reach_m = self.braking.distance(top, 0.0, 0.0, limits) + top * self.lead_s
        self.landing_reach_m += top * dt + LANDING_SPARE_M
        allowances: list[tuple[float, float]] = [(0.0, 0.0)]  # (turn, cut) per corner
        for k in range(1, len(self.path) - 1):
            theta = turn_angle(self.path[k - 1], self.path[k], self.path[k + 1])
            reach = min(legs[k - 1], legs[k]) / 2.0
            extra = math.floor(max(0.0, room[k - 1]) * 100.0) / 100.0 if room else 0.0
            cut = cut_m + extra  # whole cm, never more than the room
            key: tuple = (round(theta, 2), round(reach, 2), limits, margin, cut, dt)
            if shaper is not None:
                key += (shaper, lag_s)
            turn = cache.get(key) if cache is not None else None
            if turn is None:
                turn = corner_speed(
                    round(theta, 2), limits, glass, margin, cut, reach, dt, shaper, lag_s
                )
                if cache is not None:
                    cache[key] = turn
            self.turns.append(turn)
            allowances.append((round(theta, 2), cut))
        self.turns.append(Turn(0.0, 0.0, 0.0, 0.0))  # the end: at rest
        allowances.append((0.0, 0.0))
        # each straight long enough for the run-out of the turn before it, the change of speed
        # to the next turn's (or to rest at the goal) and that turn's run-in: else the slower
        # of its corners is too fast to brake for the next (docs/navigation.md)
        turns = self.turns
        for _ in range(4 * len(self.path)):  # each round lowers a corner: it ends
            short = [k for k in range(len(legs)) if not self._fits(turns[k], turns[k + 1], legs[k])]
            if not short:
                break
            k = short[0]
            key = ("fit", legs[k], turns[k], turns[k + 1], allowances[k], allowances[k + 1])
            key += (limits, margin, dt, shaper, lag_s)
            pair = cache.get(key) if cache is not None else None
            if pair is None:
                pair = self._slower(k, legs[k], allowances, glass, margin, shaper, lag_s)
                if cache is not None:
                    cache[key] = pair
            self.turns[k], self.turns[k + 1] = pair
        self.leg = 0  # heading from path[leg] to path[leg + 1]
        self.phase = "start"
        self._wait = 0
        self._waited = False
        self.heading: Vec = (1.0, 0.0)
        #: the speed the follower last asked for along ``heading`` (m/s), for the cap
        self.asked = 0.0
        #: the base's velocity as the motors' lag makes it follow the commands (m/s)
        self._base_v: Vec | None = None
        #: the landing's position target (the engine's frame) while the phase is "home"
        self.landing: Vec | None = None

    def _fits(self, a: Turn, b: Turn, leg: float) -> bool:
        """Does the straight of ``leg`` m between turns ``a`` and ``b`` hold ``a``'s run-out,
        the jerk-limited change from ``a``'s speed to ``b``'s, ``b``'s run-in and a tick?"""
        out = a.blend_m + max(a.extra_m, 0.0)
        change = 0.0
        if abs(a.speed - b.speed) > 1e-9:
            change = self.braking.distance(a.speed, 0.0, b.speed, self.limits)
            # a shaped command ends its change farther on, by the lead it loses
            change += abs(a.speed - b.speed) * self.lead_s
        # and a tick's travel: a turn starts at the nearest tick, the ticks' hold carries the
        # base half a tick further than the engine's own profile
        return out + change + b.blend_m + max(a.speed, b.speed) * self.dt <= leg + 1e-9

    def _slower(
        self,
        k: int,
        leg: float,
        allowances: Sequence[tuple[float, float]],
        glass: Glass,
        margin: float,
        shaper: Shaper | None,
        lag_s: float,
    ) -> tuple[Turn, Turn]:
        """The turns at both ends of straight ``k`` (of ``leg`` m), each no faster than the
        largest speed for which the straight :meth:`_fits` (bisection, 1 mm/s; the start and
        the end stay at rest). A slower turn is gentler on the glass and cuts less; it is
        kept within the liquid's ``margin`` and its corner's cut all the same."""
        now = (self.turns[k], self.turns[k + 1])
        inner = (k > 0, k + 1 < len(self.path) - 1)

        def capped(cap: float) -> tuple[Turn, Turn] | None:
            out = []
            for turn, (theta, cut), free in zip(now, (allowances[k], allowances[k + 1]), inner):
                if free and turn.speed > cap:
                    turn = turn_profile(cap, theta, self.limits, glass, self.dt, shaper, lag_s)
                    if turn.slosh_ratio > margin or turn.cut_m > cut:
                        return None
                out.append(turn)
            return (out[0], out[1]) if self._fits(out[0], out[1], leg) else None

        lo, hi = 0.0, max(now[0].speed, now[1].speed)
        best = capped(lo) or (
            Turn(0.0, 0.0, 0.0, 0.0) if inner[0] else now[0],
            Turn(0.0, 0.0, 0.0, 0.0) if inner[1] else now[1],
        )
        while hi - lo > 1e-3:
            mid = (lo + hi) / 2.0
            pair = capped(mid)
            if pair is not None:
                lo, best = mid, pair
            else:
                hi = mid
        return best

    def shift(self, dx: float, dy: float) -> None:
        """Move the path by (dx, dy) (m) under the robot, as the map correction moves
        (``docs/navigation.md#localisation-against-the-map``): a translation keeps every
        leg's length and turn the speeds were planned for."""
        self.path = [(x + dx, y + dy) for x, y in self.path]

    @property
    def peak_turn_slosh(self) -> float:
        return max(t.slosh_ratio for t in self.turns)

    def _track_base(self, motion: MotionState) -> None:
        """Advance the model of the base's velocity by one tick: the command ``motion`` carries
        was held over the last tick, and the base follows it through the first-order lag
        (``wheels.motor_lag``), as the simulator's base does (``waiterbt/sim/base.py``)."""
        vc = motion.velocity
        vb = self._base_v
        if vb is None or self.lag_s <= 0.0:
            self._base_v = (vc[0], vc[1])
            return
        k = math.exp(-self.dt / self.lag_s)
        self._base_v = (vc[0] + (vb[0] - vc[0]) * k, vc[1] + (vb[1] - vc[1]) * k)

    def landing_offset(self, odometry: Vec, motion: MotionState) -> Vec:
        """Where the command must end for the odometry to end on a point, relative to that
        point: the command's position less where the odometry will be once the command, from
        here on, and the base have come to rest (m, engine frame minus odometry frame).

        The base follows the command through the first-order lag ``tau``, so its position
        plus ``tau`` times its velocity moves exactly as the command's own position does; and
        each tick's command is the engine's velocity at the tick's *end*, held over the tick,
        which carries the base ``v dt / 2`` less far than the engine's smooth profile from
        here to rest. Without drift the offset is the same at every tick; the odometry's drift
        moves it, and the landing's target with it."""
        vb = self._base_v if self._base_v is not None else motion.velocity
        vc = motion.velocity
        tau, half = self.lag_s, self.dt / 2.0 if self.lag_s > 0.0 else 0.0
        final = (
            odometry[0] + tau * vb[0] - half * vc[0],
            odometry[1] + tau * vb[1] - half * vc[1],
        )
        x, y = motion.position
        return (x - final[0], y - final[1])

    def _landing_target(self, odometry: Vec, motion: MotionState) -> Vec:
        """The landing's target in the engine's frame, on the line of ``heading`` through the
        command (a position intent off the line of motion would stop first, docs/motion.md)."""
        ox, oy = self.landing_offset(odometry, motion)
        goal = self.path[-1]
        x, y = motion.position
        hx, hy = self.heading
        along = (goal[0] + ox - x) * hx + (goal[1] + oy - y) * hy
        return (x + along * hx, y + along * hy)

    def _on_line(self, motion: MotionState) -> bool:
        """Are the command's velocity and acceleration along ``heading`` (either may be 0)?"""
        hx, hy = self.heading
        for vx, vy in (motion.velocity, motion.acceleration):
            n = math.hypot(vx, vy)
            if n > 1e-12 and abs(vx * hy - vy * hx) > 1e-9 * n:
                return False
        return True

    def _retarget(self, engine: MotionEngine, odometry: Vec, motion: MotionState) -> None:
        """Move the landing's target where the belief now says the goal is, if it is off by
        more than :data:`RETARGET_M` and the move costs at most :data:`RETARGET_TICKS` of a
        tick: the time-optimal landing from the state the engine plans from to the new target
        against the one to the old (a target moved in the last jerk phase of the braking costs
        0.4-0.7 s, a nearer one once the braking has begun more: it would turn back)."""
        assert self.landing is not None
        new = self._landing_target(odometry, motion)
        if math.dist(new, self.landing) <= RETARGET_M:
            return
        # planned from the command's state (the slosh profile: from its unshaped reference)
        s = engine.reference or (*motion.position, *motion.velocity, *motion.acceleration)
        old_s = sum(p.duration for p in self._planner.position(s, self.landing, self.limits)[:-1])
        new_s = sum(p.duration for p in self._planner.position(s, new, self.limits)[:-1])
        if new_s <= old_s + RETARGET_TICKS * self.dt:
            self.landing = new
            engine.move_to(*new)

    def _aim(self, engine: MotionEngine, belief: Vec, speed: float) -> None:
        self.heading = _unit(belief, self.path[self.leg + 1])
        engine.velocity(speed * self.heading[0], speed * self.heading[1])
        self.asked = speed

    def _reaim(
        self,
        engine: MotionEngine,
        belief: Vec,
        corner: Vec,
        speed: float,
        room_m: float = math.inf,
    ) -> None:
        """At cruising speed, steer at the corner again once the belief is off the line by
        more than :data:`REAIM_DEG` (a small, jerk-limited turn) -- unless the turn would not
        be over within ``room_m`` (the way left before the landing starts on the line)."""
        u = _unit(belief, corner)
        if u[0] * self.heading[0] + u[1] * self.heading[1] < math.cos(math.radians(REAIM_DEG)):
            if speed * self._turn_s(speed, self.heading, u) > room_m:
                return
            self.heading = u
            engine.velocity(speed * u[0], speed * u[1])
            self.asked = speed

    def _aim_last(
        self, engine: MotionEngine, belief: Vec, odometry: Vec, motion: MotionState, top: float
    ) -> None:
        """Out of the last turn: land from here if the goal is within the landing's reach
        already; else aim at the goal (and speed up to ``top``) if that change of velocity is
        over before the landing must start; else speed up along the way the robot goes,
        which keeps the motion on one line for the landing."""
        goal = self.path[-1]
        u = _unit(belief, goal)
        vx, vy = motion.velocity
        v = math.hypot(vx, vy)
        landing = self._landing_target(odometry, motion)
        room = _along(motion.position, landing, self.heading) - self.landing_reach_m
        dv = math.hypot(top * u[0] - vx, top * u[1] - vy)
        if room <= 0.0 and self._on_line(motion):
            self.landing = landing  # within reach already: land from here
            engine.move_to(*landing)
            self.phase = "home"
        elif (v + top) / 2.0 * self._change_s(dv) <= room:
            self._aim(engine, belief, top)
        else:
            hx, hy = self.heading
            engine.velocity(top * hx, top * hy)
            self.asked = top

    def _change_s(self, dv: float) -> float:
        """How long the engine takes for a change of velocity of ``dv`` (m/s): one
        jerk-limited change (shaped: the shaper's length more), plus a tick."""
        a, j = self.limits.accel, self.limits.jerk
        change = dv / a + a / j if dv * j >= a * a else 2.0 * math.sqrt(dv / j)
        return change + self.shaper_s + self.dt

    def _turn_s(self, speed: float, h0: Vec, h1: Vec) -> float:
        """How long the engine takes to turn the velocity from ``speed`` along ``h0`` to
        ``speed`` along ``h1`` (:meth:`_change_s`)."""
        return self._change_s(speed * math.hypot(h1[0] - h0[0], h1[1] - h0[1]))

    def _cap(self, engine: MotionEngine, top: float) -> None:
        """Honour the speed cap ``top`` (m/s) on the way: slow down to it (the engine's
        jerk-limited ramp at the mission's limits) when the speed asked for is above it, and
        speed up again, to what the phase would ask for, once it is lifted."""
        want = top
        if self.phase == "brake":
            want = min(top, self.turns[self.leg + 1].speed)
        lifted = want > self.asked + CAP_RAISE_MPS or (
            want > self.asked + 1e-9 and top >= self.limits.speed  # no cap any more
        )
        if want < self.asked - 1e-9 or lifted:
            hx, hy = self.heading
            engine.velocity(want * hx, want * hy)
            self.asked = want

    def step(
        self, engine: MotionEngine, belief: Vec, motion: MotionState, speed_cap: float = math.inf
    ) -> bool:
        """Set this tick's intent; True when the path is done. ``speed_cap`` (m/s) is a
        separate upper bound on the speed asked for (``waiterbt/nav/slowdown.py``: the free
        distance ahead), applied as ``min()`` with the top and corner speeds."""
        self._track_base(motion)
        odometry = belief
        # the odometry lags the commands by the motors' lag: carry the belief that far ahead
        cvx, cvy = motion.velocity
        belief = (belief[0] + cvx * self.lag_s, belief[1] + cvy * self.lag_s)
        top = min(self.limits.speed, speed_cap)
        if self.phase == "home" and top < math.hypot(cvx, cvy) - 1e-9:
            # a speed cap below the landing's speed: slow down to it by the velocity intents
            self.phase, self.asked, self.landing = "brake", math.hypot(cvx, cvy), None
        if self.phase in ("cruise", "brake"):  # not in a turn: its blend is one change
            self._cap(engine, top)
        elif self.phase == "corner" and top < self.asked - 1e-9:
            # the cap fell inside a turn's blend: end the blend along the new leg at the cap
            # (a blend left to run on at the corner's speed e-stopped for a guest the cap had
            # said stop for 1.4 s: docs/navigation.md#slowing-down-before-people)
            self.asked = top
            engine.velocity(top * self.heading[0], top * self.heading[1])
        last = self.leg == len(self.path) - 2
        if self.phase == "start":
            if len(self.path) < 2:
                self.phase = "settle"
            else:
                self._aim(engine, belief, top)
                self.phase = "cruise"
        if self.phase in ("cruise", "brake"):
            hx, hy = self.heading
            corner = self.path[self.leg + 1]
            nxt = self.turns[self.leg + 1]
            rem = (corner[0] - belief[0]) * hx + (corner[1] - belief[1]) * hy - nxt.blend_m
            vx, vy = motion.velocity
            ax, ay = motion.acceleration
            v = vx * hx + vy * hy
            need = self.braking.distance(v, ax * hx + ay * hy, nxt.speed, self.limits)
            # a shaped command ends its braking farther on, by the lead it loses
            need += (v - nxt.speed) * self.lead_s
            landing = self._landing_target(odometry, motion) if last else None
            # on the last straight, the way left before the landing starts on the line
            room = math.inf
            if landing is not None:
                room = _along(motion.position, landing, self.heading) - self.landing_reach_m
            if self.phase == "cruise" and engine.reached and math.hypot(vx, vy) < 1e-9:
                self._aim(engine, belief, top)  # stopped by someone else: set off again
            elif self.phase == "cruise" and engine.reached and rem > REAIM_MIN_M:
                self._reaim(engine, belief, corner, top, room)
            if self.phase == "cruise":
                if (
                    landing is not None
                    and top >= self.limits.speed  # no speed cap
                    and self._on_line(motion)
                    and room <= 0.0
                ):
                    # within the braking distance from the top speed: land on the goal, by a
                    # position intent on the line (time-optimal from here: no slower than
                    # braking at the last moment, which it does when that is quickest)
                    self.landing = landing
                    engine.move_to(*landing)
                    self.phase = "home"
                elif rem <= need + v * self.dt / 2.0:  # the nearest tick: off by < v dt / 2
                    self.asked = min(nxt.speed, top)
                    engine.velocity(self.asked * hx, self.asked * hy)
                    self.phase = "brake"
            elif last:
                if engine.reached and math.hypot(vx, vy) < 1e-9:
                    near = rem <= self.tolerance_m + 0.05
                    if near or (top > 0.0 and rem <= REAIM_MIN_M):
                        self.phase = "settle"
                    elif top > 0.0:  # stopped short by the speed cap, now lifted: go on
                        self._aim(engine, belief, top)
                        self.phase = "cruise"
            elif rem <= max(v, 0.0) * self.dt / 2.0 or (
                nxt.speed <= 0.0 and engine.reached and math.hypot(vx, vy) < 1e-9
            ):  # at the corner (or stopped before one taken from rest)
                self.leg += 1
                w = _unit(self.path[self.leg], self.path[self.leg + 1])
                self.asked = min(nxt.speed, top)
                engine.velocity(self.asked * w[0], self.asked * w[1])
                self.heading = w
                self.phase = "corner"
        if self.phase == "corner" and engine.reached:
            self.phase = "cruise"
            if self.leg == len(self.path) - 2 and top >= self.limits.speed:
                self._aim_last(engine, belief, odometry, motion, top)
            else:
                self._aim(engine, belief, top)
        if self.phase == "home":
            if engine.reached and math.hypot(*motion.velocity) < 1e-9:
                # where the odometry comes to rest (the lag's last millimetres): no wait
                vb = self._base_v or (0.0, 0.0)
                belief = (odometry[0] + self.lag_s * vb[0], odometry[1] + self.lag_s * vb[1])
                self.phase, self._waited = "settle", True
            else:
                self._retarget(engine, odometry, motion)
                return False
        if self.phase == "settle" and self._wait > 0:
            self._wait -= 1
            return False
        if self.phase == "settle":
            goal = self.path[-1]
            off = (goal[0] - belief[0], goal[1] - belief[1])
            if math.hypot(*off) > self.tolerance_m and not self._waited:
                self._waited = True  # let the wheels come to rest, then measure again
                self._wait = math.ceil(3.0 * self.lag_s / self.dt)
                return False
            if math.hypot(*off) > self.tolerance_m:
                x, y = motion.position
                engine.move_to(x + off[0], y + off[1])
                self.phase = "land"
            else:
                return True
        if self.phase == "land":
            return engine.reached and math.hypot(*motion.velocity) < 1e-9
        return False
