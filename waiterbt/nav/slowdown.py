"""Slow down before people, e-stop for the unexpected: a speed cap from the free distance.

The e-stop guard brakes at the emergency limits (1 m/s², 5 m/s³ in the shipped missions)
when something is within its ``range`` on the path the robot will sweep. A guest standing
ahead on a planned path is no surprise: the IR sees them from 1.45 m. So ``navigate`` caps
its speed from the free distance along the path it shares with the guards (the same
:meth:`~waiterbt.robot.corridor.Corridor.along_path` the guard judges by, with the guard's
margin): the cap is the largest speed from which braking at the *mission's* limits -- the
jerk-limited ramp every motion uses, the one the slosh margin was chosen for
(``docs/benchmarks.md``, "The waiter-motion question") -- plus the motors' lag and a tick
of travel, stops the robot before the free distance shrinks to the guard's range plus
:data:`SPARE_M`. The robot eases up and stops short of a guest ahead instead of braking
hard at the range; the guard stays for what the IR did not see coming (a guest stepping
in, something behind a cone's edge). The follower honours the cap as a separate input
(``PathFollower.step(..., speed_cap=...)``), applied as ``min()`` with its own corner
speeds (``docs/navigation.md#slowing-down-before-people``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, Protocol

from waiterbt.motion.limits import Limits, stopping_distance

if TYPE_CHECKING:
    from waiterbt.robot.corridor import SweptPath
    from waiterbt.robot.profile import RobotProfile


class RunContext(Protocol):
    """What :func:`path_cap` reads of the run a leaf is ticked in (the nodes' mission
    context, ``waiterbt/nodes/run_context.py``, which this layer does not import)."""

    @property
    def robot(self) -> RobotProfile: ...

    @property
    def guard(self) -> Any: ...  # the corridor guards' view: clear_rules()

    @property
    def engine(self) -> Any: ...  # the motion engine: its limits

    @property
    def dt_s(self) -> float: ...

    def pose(self) -> tuple[float, float]: ...


#: the cap stops the robot this far outside the guard's range (m): the IR's noise, a tick's
#: travel and a guest's small step
SPARE_M = 0.12
#: caps are rounded down to this (m/s), so the follower asks the engine for a new speed only
#: when the cap has changed by as much
CAP_STEP_MPS = 0.01
#: below this cap the robot stops (m/s): creeping at 1 cm/s gets nowhere
CAP_MIN_MPS = 0.03


def speed_cap(free_m: float, range_m: float, limits: Limits, lag_s: float, dt: float) -> float:
    """The speed cap (m/s) for a free distance ``free_m`` along the path (``inf``: nothing
    on it) before a guard of ``range_m``: the largest speed whose jerk-limited stop at the
    mission's ``limits`` (after ``lag_s`` and one tick ``dt``) ends at least ``SPARE_M``
    outside the range; 0 when even a crawl would not; ``inf`` when nothing is on the path or
    the top speed already stops in time."""
    if not math.isfinite(free_m):
        return math.inf
    room = free_m - range_m - SPARE_M
    if room <= 0.0:
        return 0.0

    def stop(v: float) -> float:
        return stopping_distance(v, limits.accel, limits.jerk, lag_s + dt)

    top = limits.speed
    if stop(top) <= room:
        return math.inf
    lo, hi = 0.0, top
    while hi - lo > CAP_STEP_MPS / 4:
        mid = (lo + hi) / 2.0
        if stop(mid) <= room:
            lo = mid
        else:
            hi = mid
    cap = math.floor(lo / CAP_STEP_MPS) * CAP_STEP_MPS
    return cap if cap >= CAP_MIN_MPS else 0.0


def path_cap(run: RunContext, swept: SweptPath, ranges: Sequence[float]) -> float:
    """The speed cap (m/s) for the path ``swept`` a leaf shares, from the free distance along
    it over ``ranges`` (the echoes to slow down for: the people), the least over the run's
    corridor guards (:func:`speed_cap`); ``inf`` when nothing is on it."""
    cap = math.inf
    lag = run.robot.wheels.motor_lag_s
    pose = run.pose()
    for rule in run.guard.clear_rules():
        if rule.sensors != "corridor":
            continue
        free = rule.free_along(ranges, pose, swept, True)  # people: as the guard judges them
        if free == free:  # NaN (no data): the guard's to judge
            cap = min(cap, speed_cap(free, rule.range_m, run.engine.limits, lag, run.dt_s))
    return cap


#: how far along the present velocity :func:`ray_cap` looks (m): the IR's range
RAY_M = 1.2


def ray_cap(
    run: RunContext, swept: SweptPath, ranges: Sequence[float], velocity: tuple[float, float]
) -> float:
    """The speed cap (m/s) from the free distance straight along ``velocity`` over
    ``ranges`` (the people), up to ``RAY_M``, the shared path's end (where the robot
    stops) and the next vertex plus the stopping distance at the mission's limits: in a
    turn's blend the robot sweeps that way before the path's, and a corridor guard judges
    it so for people (``waiterbt/robot/corridor.py``); ``inf`` at rest or when nobody is
    on it."""
    vx, vy = velocity
    speed = math.hypot(vx, vy)
    if speed == 0.0:
        return math.inf
    pose = run.pose()
    path = swept.ahead(pose)
    left = sum(math.hypot(bx - ax, by - ay) for (ax, ay), (bx, by) in zip(path, path[1:]))
    vertex = math.hypot(*path[1]) if len(path) > 1 else 0.0
    lim, lag = run.engine.limits, run.robot.wheels.motor_lag_s
    # up to the next vertex and on by a blend's run (the mission's stopping distance), as
    # the guard judges it: at rest nothing beyond the vertex, so a start is not cut short
    reach = min(RAY_M, left, vertex + stopping_distance(speed, lim.accel, lim.jerk, lag))
    if reach <= 0.0:
        return math.inf
    ray = [(0.0, 0.0), (vx / speed * reach, vy / speed * reach)]
    cap = math.inf
    for rule in run.guard.clear_rules():
        if rule.sensors != "corridor":
            continue
        free, _ = rule.corridor.along_path(ranges, ray, rule.margin_m, spread=True)
        if free == free and free < reach:
            cap = min(cap, speed_cap(free, rule.range_m, run.engine.limits, lag, run.dt_s))
    return cap
