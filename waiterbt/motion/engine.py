"""The shared jerk-limited S-curve motion engine (docs/motion.md).

One ``MotionEngine`` per robot, ticked once per control step in Ruckig's style: the kinematic
state goes in and comes out of every ``step`` explicitly; the engine instance holds only the
current *intent* (a velocity, a position, or a stop) and the plan it made for it.

    engine = MotionEngine(Limits(speed=0.1, accel=0.5, jerk=1.8))
    state = MotionState()                     # at rest at the origin
    engine.velocity(0.1, 0.0)                 # Accelerate / Cruise
    out = engine.step(state, 0.05)            # out.state -> command out.state.velocity
    state = out.state                         # ... next tick, feed it back
    engine.stop("emergency")                  # any intent, from any state

Intents: ``velocity(vx, vy)`` reaches and holds a velocity (m/s; its norm is capped at the speed
limit, or each component with ``planar="manhattan"``); ``move_to(x, y)`` / ``move_by(dx, dy)``
land at rest exactly on a position (m; ``move_by`` is relative to the position of the state
given at the next step); ``stop(kind)`` brings the robot to rest: ``"smooth"`` with the mission
limits, ``"emergency"`` with the engine's emergency limits (still jerk-limited), ``"hard"`` to
zero velocity in one step (the report's e-stop, kept for comparison). Setting the same intent
again keeps the running plan (a node may set it every tick); ``move_by`` is always a new move.

Profiles: ``"optimal"`` plans time-optimal jerk-limited pieces with Ruckig (``motion_plan``);
``"seed"`` is the report's incremental rule (``motion_seed``). Planar modes: ``"synchronized"``
keeps every piece on one straight line, so the limits hold on the norm of the planar vectors;
``"manhattan"`` treats the axes independently with the limits per axis (the report's
alternation for ``seed``; for ``optimal`` each axis its own 1-D time-optimal profile, since
advancing the axes on alternate steps would break the jerk limit).

Seed moves (``move_to``/``move_by`` with ``profile="seed"``): the seed rule ramps to the speed
limit along the line to the target and brakes by its own rule at the last slot from which it can
still stop short of the target (per line, or per axis with ``manhattan``). The discrete rule
stops short by up to a slot's worth of speed gain: measured 0.2-2.4 cm (synchronized) and
4-12 cm (manhattan, whose per-axis prediction is rougher) at the report's values and 0.2 m/s.
An optimal rest-to-rest move under the mission limits then covers the residual and lands to
1e-9 m, so ``reached`` always means "on the target".

Emergency stops use ``emergency_limits``: the harder of ``emergency`` and the mission's accel and
jerk (an emergency stop is never gentler than a smooth one), under the mission's speed limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from waiterbt.motion.estop import SPARE, GlassObserver, stop_ladder
from waiterbt.motion.limits import (
    EMERGENCY,
    Limits,
    rest_to_rest_duration,
    stop_time_distance,
    stopping_distance,
)
from waiterbt.motion.plan import Planner
from waiterbt.motion.seed import SeedProfile, SeedRun
from waiterbt.motion.shaping import SHAPERS, ShapedRun, Shaper
from waiterbt.motion.slosh import Glass

PROFILES = ("optimal", "seed", "slosh")
PLANAR_MODES = ("synchronized", "manhattan")
STOP_KINDS = ("smooth", "emergency", "hard")

__all__ = [
    "EMERGENCY",
    "Limits",
    "MotionEngine",
    "MotionState",
    "SeedProfile",
    "Step",
    "rest_to_rest_duration",
    "stop_time_distance",
    "stopping_distance",
]


@dataclass(frozen=True)
class MotionState:
    """Planar kinematic state: position m, velocity m/s, acceleration m/s², as (x, y)."""

    position: tuple[float, float] = (0.0, 0.0)
    velocity: tuple[float, float] = (0.0, 0.0)
    acceleration: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True)
class Step:
    """One engine step: the new state (``state.velocity`` is the command), the step's mean jerk
    (m/s³, the change of acceleration over the step divided by dt), and whether the intent's
    target is reached (velocity held, position landed on, or at rest after a stop)."""

    state: MotionState
    jerk: tuple[float, float]
    reached: bool


class MotionEngine:
    """The robot's one motion engine: intents in, one ``step(state, dt)`` per control tick.

    Args:
        limits: the mission's speed, acceleration and jerk limits.
        emergency: the limits of an emergency stop (never gentler than ``limits``).
        profile: ``"optimal"`` (time-optimal, jerk-limited) or ``"seed"`` (the report's
            incremental rule, docs/motion.md#profiles).
        planar: ``"synchronized"`` (one straight-line profile) or ``"manhattan"`` (the axes
            independently, docs/motion.md#planar-modes).
        seed_profile: the ``seed`` profile's step and periods.
        glass: the glass the ``slosh`` profile shapes its commands for (default: the
            default robot's glass, docs/motion.md#the-slosh-profile).
        shaper: the ``slosh`` profile's input shaper, one of ``zv``, ``zvd``, ``ei``.
        lag_s: the base's motor lag (s): with the ``slosh`` and ``optimal`` profiles the engine
            models what its commands do to the glass and plans emergency stops from that
            state (docs/motion.md#glass-aware-emergency-stops).
        glass_stops: plan emergency stops from the glass's state (default: with the
            ``slosh`` and ``optimal`` profiles; False: the fixed emergency limits).

    Raises:
        ValueError: an unknown profile, planar mode or shaper.
    """

    def __init__(
        self,
        limits: Limits,
        emergency: Limits = EMERGENCY,
        profile: str = "optimal",
        planar: str = "synchronized",
        seed_profile: SeedProfile = SeedProfile(),  # noqa: B008 (frozen, immutable)
        glass: Glass | None = None,
        shaper: str = "zv",
        lag_s: float = 0.1,
        glass_stops: bool | None = None,
    ) -> None:
        if profile not in PROFILES:
            raise ValueError(f"unknown motion profile {profile!r}; expected one of {PROFILES}")
        if planar not in PLANAR_MODES:
            raise ValueError(f"unknown planar mode {planar!r}; expected one of {PLANAR_MODES}")
        if shaper not in SHAPERS:
            raise ValueError(f"unknown shaper {shaper!r}; expected one of {SHAPERS}")
        self.glass = glass if glass is not None else Glass()
        self.shaper = Shaper.design(shaper, self.glass.omega1, self.glass.damping)
        self._shaped: ShapedRun | None = None
        if glass_stops is None:
            glass_stops = profile in ("slosh", "optimal")
        #: the glass as the commands leave it (with glass-aware emergency stops only)
        self.observer = GlassObserver(self.glass, lag_s) if glass_stops else None
        #: the last glass-aware emergency stop: (its limits, predicted peak m, distance m)
        self.last_stop: tuple[Limits, float, float] | None = None
        #: the longest an emergency stop may run (m), e.g. the guard's range less its
        #: latency: glass-aware stops longer than this are not chosen (None: no limit)
        self.stop_within_m: float | None = None
        self._dt = 0.05
        self.emergency = emergency
        self.profile = profile
        self.planar = planar
        self.seed_profile = seed_profile
        self._limits = limits
        self._planner = Planner()
        #: (emergency, limits, the emergency_limits of the two), made once per pair
        self._emergency_of: tuple[Limits, Limits, Limits] | None = None
        self._intent: tuple = ("stop", "smooth")
        self._run = None  # the executor of the intent, built at the next step
        self._last: MotionState | None = None
        self._reached = False

    # -- configuration and introspection ---------------------------------------------------

    @property
    def limits(self) -> Limits:
        """The mission limits; setting them re-plans the current intent at the next step."""
        return self._limits

    @limits.setter
    def limits(self, limits: Limits) -> None:
        self._limits = limits
        self._run = None

    @property
    def emergency_limits(self) -> Limits:
        """Limits of an emergency stop: the harder of ``emergency`` and the mission's accel and
        jerk, so an emergency stop is never gentler than a smooth one."""
        e, m = self.emergency, self._limits
        kept = self._emergency_of
        # the guard asks every tick: one Limits (frozen) per pair of limits, not one a call
        if kept is None or kept[0] is not e or kept[1] is not m:
            kept = self._emergency_of = (
                e,
                m,
                Limits(m.speed, max(e.accel, m.accel), max(e.jerk, m.jerk)),
            )
        return kept[2]

    @property
    def target_kind(self) -> str:
        """``"velocity"``, ``"position"`` or ``"stop"``."""
        kind = self._intent[0]
        return "position" if kind in ("move_to", "move_by") else kind

    @property
    def stop_kind(self) -> str | None:
        """The kind of the current stop (``"smooth"``, ``"emergency"``, ``"hard"``), or None."""
        return self._intent[1] if self._intent[0] == "stop" else None

    @property
    def target(self) -> tuple[float, float] | None:
        """Velocity target (m/s), position target (m; a ``move_by`` once resolved), or None."""
        kind, arg = self._intent
        return None if kind in ("stop", "move_by") else arg

    @property
    def reached(self) -> bool:
        """Whether the last step reached the current intent's target (False after a new one)."""
        return self._reached

    @property
    def reference(self) -> tuple | None:
        """The state a new intent is planned from, (x, y, vx, vy, ax, ay), when it is not the
        command's own: with the ``slosh`` profile, the unshaped reference the shaped command
        follows (``waiterbt/motion/shaping.py``); else None."""
        return self._shaped.reference() if self._shaped is not None else None

    # -- intents -----------------------------------------------------------------------------

    def velocity(self, vx: float, vy: float) -> None:
        """Reach and hold velocity (vx, vy) m/s."""
        self._set(("velocity", _pair(vx, vy)))

    def move_to(self, x: float, y: float) -> None:
        """Land at rest on position (x, y) m."""
        self._set(("move_to", _pair(x, y)))

    def move_by(self, dx: float, dy: float) -> None:
        """Land at rest (dx, dy) m away from the position given at the next step."""
        self._intent = ("move_by", _pair(dx, dy))
        self._run, self._reached = None, False

    def stop(self, kind: str = "smooth") -> None:
        """Come to rest.

        Args:
            kind: ``"smooth"`` (mission limits), ``"emergency"`` (the emergency limits) or
                ``"hard"`` (zero in one step, the report's e-stop).

        Raises:
            ValueError: an unknown kind.
        """
        if kind not in STOP_KINDS:
            raise ValueError(f"unknown stop kind {kind!r}; expected one of {STOP_KINDS}")
        self._set(("stop", kind))

    def _set(self, intent: tuple) -> None:
        if intent != self._intent:
            self._intent = intent
            self._run, self._reached = None, False

    # -- the control step --------------------------------------------------------------------

    def step(self, state: MotionState, dt: float) -> Step:
        """Advance one control step.

        Args:
            state: the robot's motion state now (fed back from the previous step).
            dt: the step, s (> 0).

        Returns:
            The state to command and feed back next, the jerk and whether the intent's target
            is reached.

        Raises:
            ValueError: ``dt`` is not a positive finite number.
        """
        if not (dt > 0.0 and math.isfinite(dt)):
            raise ValueError(f"control step dt must be a positive number of seconds, got {dt!r}")
        (x, y), (vx, vy), (ax, ay) = state.position, state.velocity, state.acceleration
        s = (x, y, vx, vy, ax, ay)
        run = self._run
        self._dt = dt
        # the runner feeds the last step's state back: the same object, equal without
        # comparing its three pairs field by field
        if run is None or (run.replans and state is not self._last and state != self._last):
            run = self._run = self._build(s)
        nx, ny, nvx, nvy, nax, nay, reached = run.step(s, dt)
        if self.observer is not None:
            self.observer.advance((nvx, nvy), dt)
        out = MotionState((nx, ny), (nvx, nvy), (nax, nay))
        self._last, self._reached = out, reached
        return Step(out, ((nax - ax) / dt, (nay - ay) / dt), reached)

    def _build(self, s: tuple):
        kind, arg = self._intent
        if kind == "move_by":
            arg = (s[0] + arg[0], s[1] + arg[1])
            self._intent = ("move_to", arg)
            kind = "move_to"
        seed = self.profile == "seed"
        if kind == "stop" and arg == "hard":
            self._shaped = None
            return _HardRun()
        if self.profile == "slosh" and not (kind == "stop" and arg == "emergency"):
            return self._shaped_run(s, kind, arg)
        self._shaped = None
        if kind == "stop" and arg == "emergency" and self.observer is not None:
            self._shaped = None
            return self._glass_stop(s)
        if kind == "stop" and arg == "emergency":
            start = s[:4] + (0.0, 0.0) if seed else s  # seed velocities are piecewise constant
            return _PlanRun(self._velocity_plan(start, (0.0, 0.0), self.emergency_limits), not seed)
        target = (0.0, 0.0) if kind == "stop" else arg
        if seed:
            if kind == "move_to":
                return SeedRun(
                    s,
                    target,
                    self.seed_profile,
                    self.planar == "manhattan",
                    self._limits.speed,
                    self._settle,
                )
            return SeedRun(s, self._cap(target), self.seed_profile, self.planar == "manhattan")
        if kind == "move_to":
            return _PlanRun(self._position_plan(s, target, self._limits), True)
        return _PlanRun(self._velocity_plan(s, target, self._limits), True)

    def _glass_stop(self, s: tuple) -> _PlanRun:
        """The glass-aware emergency stop (docs/motion.md#glass-aware-emergency-stops): of the
        ladder's stops within ``stop_within_m``, the shortest whose predicted peak rise stays
        under ``SPARE`` times the freeboard; if none is, the one with the lowest peak; if no
        stop is within the distance, the shortest. The ``slosh`` profile tries the whole
        ladder; the others the emergency limits first and then only the ladder's stops that
        are no harder (so a stop that is safe is today's)."""
        assert self.observer is not None
        dt, glass = self._dt, self.glass
        settle = glass.period_s + 3.0 * self.observer.lag_s
        tried = []
        ladder = stop_ladder(self._limits.speed, glass)
        if self.profile != "slosh":
            e = self.emergency_limits
            ladder = [e] + [m for m in ladder if m.accel <= e.accel and m.jerk <= e.jerk]
        for lim in ladder:
            pieces = self._velocity_plan(s, (0.0, 0.0), lim)
            end = sum(p.duration for p in pieces[:-1])
            probe = _PlanRun(pieces, False)
            commands, last = [], s
            for _ in range(max(1, math.ceil(end / dt - 1e-9))):
                last = probe.step(last, dt)[:6]
                commands.append((last[2], last[3]))
            peak = self.observer.predict_peak(commands, dt, settle)
            tried.append((lim, peak, math.hypot(last[0] - s[0], last[1] - s[1]), pieces))
            if self.profile != "slosh" and len(tried) == 1 and peak < SPARE * glass.freeboard_m:
                room = self.stop_within_m
                if room is None or tried[0][2] <= room:
                    break  # the emergency limits are safe here: the shortest of the ladder
        room = self.stop_within_m
        within = [t for t in tried if room is None or t[2] <= room]
        safe = [t for t in within if t[1] < SPARE * glass.freeboard_m]
        if safe:
            best = min(safe, key=lambda t: t[2])
        elif within:
            best = min(within, key=lambda t: t[1])
        else:
            best = min(tried, key=lambda t: t[2])
        self.last_stop = best[:3]
        return _PlanRun(best[3], True)

    def _shaped_run(self, s: tuple, kind: str, arg) -> ShapedRun:
        """The ``slosh`` profile: the S-curve to the intent, from the reference's own state,
        appended to the running shaped run (a new one when the state came from outside)."""
        run = self._shaped
        last = self._last
        if run is None or last is None or s != (*last.position, *last.velocity, *last.acceleration):
            run = self._shaped = ShapedRun(self.shaper, s)
        ref = run.reference()
        if kind == "move_to":
            run.add(self._position_plan(ref, arg, self._limits))
        else:
            target = (0.0, 0.0) if kind == "stop" else arg
            run.add(self._velocity_plan(ref, target, self._limits))
        return run

    def _velocity_plan(self, s: tuple, v1: tuple[float, float], lim: Limits) -> list:
        v1 = self._cap(v1)
        if self.planar == "manhattan":
            return self._planner.axes(s, lim, v1=v1)
        return self._planner.velocity(s, v1, lim, self._limits.speed)

    def _position_plan(self, s: tuple, p1: tuple[float, float], lim: Limits) -> list:
        if self.planar == "manhattan":
            return self._planner.axes(s, lim, p1=p1)
        return self._planner.position(s, p1, lim)

    def _settle(self, s: tuple, goal: tuple[float, float]) -> _PlanRun:
        """The optimal rest-to-rest move finishing a seed move."""
        return _PlanRun(self._position_plan(s, goal, self._limits), False)

    def _cap(self, v: tuple[float, float]) -> tuple[float, float]:
        """The velocity target within the speed limit (norm, or per axis for manhattan)."""
        vmax = self._limits.speed
        if self.planar == "manhattan":
            return (max(-vmax, min(vmax, v[0])), max(-vmax, min(vmax, v[1])))
        n = math.hypot(v[0], v[1])
        return v if n <= vmax else (v[0] * vmax / n, v[1] * vmax / n)


def _pair(a: float, b: float) -> tuple[float, float]:
    a, b = float(a), float(b)
    if not (math.isfinite(a) and math.isfinite(b)):
        raise ValueError(f"motion target must be finite numbers, got ({a!r}, {b!r})")
    return (a, b)


class _PlanRun:
    """Samples a plan of pieces on its own clock; the last piece (a ``Hold``) is the target."""

    __slots__ = ("pieces", "i", "t", "t0", "replans")

    def __init__(self, pieces: list, replans: bool) -> None:
        self.pieces, self.i, self.t, self.t0, self.replans = pieces, 0, 0.0, 0.0, replans

    def step(self, s: tuple, dt: float) -> tuple:
        self.t += dt
        pieces = self.pieces
        while self.t - self.t0 >= pieces[self.i].duration:
            self.t0 += pieces[self.i].duration
            self.i += 1
        piece = pieces[self.i]
        return (*piece.sample(self.t - self.t0), self.i == len(pieces) - 1)


class _HardRun:
    """Zero velocity at once, where the robot is; reports the acceleration that implies."""

    replans = False

    def step(self, s: tuple, dt: float) -> tuple:
        x, y, vx, vy, _, _ = s
        return (x, y, 0.0, 0.0, -vx / dt, -vy / dt, True)
