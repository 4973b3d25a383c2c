"""``estop_guard``: the emergency stop, placed first in a reactive selector."""

from __future__ import annotations

import math
from typing import Any

from py_trees.common import Status

from waiterbt.bt.hold import HoldState
from waiterbt.core.errors import Diagnostics
from waiterbt.core.params import Param, ParamMarks, Reader, describe_number
from waiterbt.core.yamlio import MarkedList
from waiterbt.motion.limits import stopping_distance
from waiterbt.nodes.base import Leaf
from waiterbt.robot.corridor import Blocked, ClearRule, as_zones

#: added to the stopping distance over which the straight way ahead is judged when a leaf
#: shares its path (m): the IR's noise and a tick's travel
STOP_SPARE_M = 0.03

#: a lost reading (NaN: no data from a sensor this frame) stands for that sensor's last
#: reading for at most this long (s; two of the IR's frames), brought nearer at the rate its
#: echo was closing (``docs/navigation.md#the-guards-blind-spots``); older, it is no data
LOST_HOLD_S = 0.35

#: the base is at rest when its measured speed (odometry) is below this (m/s) and no motion
#: is commanded: the motors' lag lets it coast on after the command is zero (from 1 cm/s
#: under a millimetre more with the 0.1 s lag)
REST_M_S = 0.01

#: at most this many motor lags (and half a second) from the commanded rest the base is taken
#: to be at rest whatever the odometry says (a wheel's reading that never settles)
COAST_LAGS = 5.0


class EstopGuard(Leaf):
    """Stop the robot when something is closer than ``range`` in the direction of motion.

    Place it first in a (reactive) ``selector`` so it is checked on every tick
    (docs/report.md#39-obstacle-behaviour-e-stop-and-dock).
    Reads: the latest IR ranges and the motion engine's state. With ``sensors: corridor``
    (default) every sensor's echo that lies in the corridor the robot's disc (plus
    ``margin``) sweeps along the direction of motion counts, and ``range`` bounds the free
    distance along the path (``waiterbt/robot/corridor.py``) -- an obstacle at the edge of the path,
    seen only by a side sensor, stops the robot too. With ``sensors: heading`` only the two
    sensors nearest the heading count and ``range`` bounds their reading (the report's way).
    ``-inf`` (too close to measure) counts as 0 m; a lost reading (NaN) stands for the
    sensor's last reading, brought nearer as its echo was closing, for up to 0.35 s; no data
    from every sensor that faces the motion counts as blocked. ``range`` holds at the
    mission's top speed and at rest (a hold's release); below the top speed the guard judges
    by the emergency stop from the present speed plus what ``range`` leaves beyond the top
    speed's stop (:meth:`range_at`),
    so the robot stops as far short of what it sees at every speed -- a slow robot is not
    e-stopped for what it can stop short of that far (``docs/navigation.md``).
    Commands, when triggered: a stop -- ``emergency`` (the mission's emergency limits,
    jerk-limited) or ``hard`` (velocity to zero in one step, the report's e-stop); counts one
    e-stop.

    ``restart`` mode (the cocktail roam): FAILURE while the way is clear or the robot stands
    still, so the selector goes on to its next child; RUNNING from the trigger until the robot
    is at rest (the selector stops the branch below it); then SUCCESS, and the enclosing
    ``repeat`` starts the roam over with a new direction.

    ``abort`` mode (one attempt, as the report's set-up 1 runs): a condition for the first
    place of a ``reactive_sequence`` -- SUCCESS while the way is clear or the robot stands
    still, RUNNING from the trigger until at rest (the sequence stops the branch after it),
    then FAILURE, so an enclosing ``retry`` makes a new attempt with a new direction.

    ``resume`` mode (routes): always FAILURE, so the route below keeps its place. On a trigger
    it stops the robot and puts the run on hold: motion nodes then wait (RUNNING) instead of
    commanding. Once the robot is at rest and the way in the held direction has been clear
    for ``clear_for`` seconds, it releases the hold and the interrupted leg resumes towards
    the same target. With ``hold_timeout``, a hold that lasts that long ends the held motion
    node with FAILURE (the hold is released), so a ``retry`` or a ``selector`` above the
    route can route around what blocks it (``navigate`` first plans a way round the people it
    sees and takes it, if one starts clear: docs/navigation.md); without it the runner ends
    a run that makes no progress for its hold limit with status ``held``
    (``docs/outcomes.md``).

    The rule for "blocked" (:class:`~waiterbt.robot.corridor.ClearRule`) is registered on the
    run, so ``random_direction`` draws only among the directions this guard allows.
    """

    TYPE = "estop_guard"
    #: a guard that is stopping the robot counts towards the runner's hold watch
    EXPECTS_PROGRESS = True
    SUMMARY = "emergency stop when the range in the direction of motion is below range"
    PARAMS = (
        Param(
            "range",
            "float",
            "m",
            0.3,
            "trigger when the range ahead is below this",
            min=0.0,
            exclusive_min=True,
        ),
        Param(
            "mode",
            "choice",
            default="restart",
            choices=("restart", "resume", "abort"),
            doc="after the stop: SUCCESS (start over), wait for a clear way, or FAILURE",
        ),
        Param(
            "stop",
            "choice",
            default="emergency",
            choices=("emergency", "hard"),
            doc="jerk-limited emergency limits, or zero in one step",
        ),
        Param(
            "sensors",
            "choice",
            default="corridor",
            choices=("corridor", "heading"),
            doc="every echo in the swept path, or the two sensors nearest the heading (report)",
        ),
        Param(
            "keep_out",
            "list",
            None,
            (),
            "boxes [[x0, y0], [x1, y1]] (m, odometry frame) the IR cannot see: kept clear too",
        ),
        Param(
            "margin",
            "float",
            "m",
            0.05,
            "corridor: extra half-width beyond the robot's radius",
            min=0.0,
            max=1.0,
        ),
        Param(
            "clear_for",
            "float",
            "s",
            1.0,
            "resume mode: how long the way must be clear before resuming",
            min=0.0,
        ),
        Param(
            "hold_timeout",
            "float",
            "s",
            None,
            "resume mode: a hold this long fails the held motion node (none: no limit)",
            min=0.0,
            exclusive_min=True,
        ),
    )

    @staticmethod
    def check(params: dict[str, Any], marks: ParamMarks, diags: Diagnostics) -> None:
        zones = params["keep_out"]
        for i, zone in enumerate(zones):
            where = zone.mark if hasattr(zone, "mark") else marks.of("keep_out")
            if not (
                isinstance(zone, (list, tuple))
                and len(zone) == 2
                and all(isinstance(p, (list, tuple)) and len(p) == 2 for p in zone)
            ):
                diags.error(
                    where,
                    f"'keep_out[{i}]' must be a box [[x0, y0], [x1, y1]] of two corners in m",
                    "e.g. keep_out: [[[5.35, -0.55], [5.85, -0.05]]]",
                )
            elif _check_corners(zone, i, where, diags) and (
                zone[0][0] == zone[1][0] or zone[0][1] == zone[1][1]
            ):
                diags.error(where, f"'keep_out[{i}]' has no area: its corners share x or y")
        if params["mode"] == "restart" and marks.given("clear_for"):
            diags.warning(marks.of("clear_for"), "'clear_for' has no effect in mode restart")
        if params["mode"] != "resume" and marks.given("hold_timeout"):
            diags.warning(marks.of("hold_timeout"), "'hold_timeout' has effect only in mode resume")

    def __init__(
        self,
        name: str,
        range: float,  # noqa: A002 - the name missions use
        mode: str,
        stop: str,
        clear_for: float,
        sensors: str,
        keep_out: list,
        margin: float,
        hold_timeout: float | None = None,
    ):
        super().__init__(name)
        self.sensors = sensors
        self.margin_m = margin
        self.zones = as_zones(keep_out)
        self.range_m = range
        #: ((top speed, emergency accel, jerk, lag), keep): range_at's margin, worked out once
        self._keep: tuple[tuple[float, float, float, float], float] | None = None
        #: range_at's last answer below the top speed: (speed, the _keep and range it used,
        #: the answer)
        self._within: tuple[float, tuple, float, float] | None = None
        self.mode = mode
        self.stop_kind = stop
        self.clear_for_s = clear_for
        self.hold_timeout_s = hold_timeout
        self.stopping = False
        #: per sensor: (time, reading, closing rate m/s) of its last reading with data
        self._last: list[tuple[float, float, float] | None] = []
        #: the ranges read at the last tick, and whether a reading of them was lost
        self._read: tuple[float, ...] | None = None
        self._lost = False
        #: when the commanded motion came to rest while the base still coasted (s; None: not)
        self.coast_since: float | None = None
        self.held_heading = (0.0, 0.0)
        self.clear_since: float | None = None
        self.held_since = 0.0

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self.rule = ClearRule(
            self.run.robot,
            self.range_m,
            self.margin_m,
            self.sensors,
            self.zones,
            self.hold_timeout_s if self.mode == "resume" else None,
        )
        self.run.guard.provide(self.rule)  # random_direction draws by the same rule

    def why_blocked(self, vx: float, vy: float) -> Blocked | None:
        """What blocks motion along (vx, vy) now, or None when the way is clear.

        While a motion leaf shares the path it follows (``waiterbt/bt/hold.py``), the path
        is judged -- what the robot will sweep -- with the echoes of a place it closes on left
        out, and the straight way along (vx, vy) only over the stopping distance from the
        current speed (``waiterbt/robot/corridor.py``)."""
        run = self.run
        obs = run.obs
        assert obs is not None  # the runner reads the driver before every tick
        ranges = self.ranges(obs.t, obs.ranges)
        swept = run.guard.hold.swept
        speed = math.hypot(*run.motion.velocity)
        within = self.range_at(speed)
        if swept is None:
            return self.rule.blocked(ranges, run.pose(), vx, vy, range_m=within)
        e = run.engine.emergency_limits
        lag = run.robot.wheels.motor_lag_s
        stop_m = stopping_distance(speed, e.accel, e.jerk, lag) + STOP_SPARE_M if speed else 0.0
        m = run.engine.limits  # a turn's blend runs on about the mission's stopping distance
        blend_m = stopping_distance(speed, m.accel, m.jerk, lag) if speed else 0.0
        return self.rule.blocked(ranges, run.pose(), vx, vy, swept, stop_m, blend_m, range_m=within)

    def ranges(self, t: float, ranges: tuple[float, ...]) -> tuple[float, ...]:
        """The IR frame read at time ``t`` as the guard judges it: a lost reading (NaN)
        stands for the sensor's last reading with data if that came within
        :data:`LOST_HOLD_S`, brought nearer at the rate its echo closed between its last two
        readings (never farther); an echo too close to measure stays so, nothing seen stays
        no data. One sensor's dropout is no view of its cone: judged as nothing, a guest
        closing on the robot in that cone went unseen for a frame while its neighbour saw
        nothing (the crowded restaurant evening seed 21, a collision;
        ``docs/navigation.md#the-guards-blind-spots``). A reading is new when it differs
        from the sensor's last one (a frame lasts several ticks)."""
        if ranges is self._read and not self._lost:
            return ranges  # the frame of the last tick, nothing lost in it
        self._read = ranges
        last = self._last
        if len(last) != len(ranges):
            last[:] = [None] * len(ranges)
        out: list[float] | None = None
        for i, r in enumerate(ranges):
            before = last[i]
            if r == r:  # data: remember a new reading, and how fast its echo closed
                if before is None or r != before[1]:
                    rate = 0.0
                    if before is not None and math.isfinite(r) and math.isfinite(before[1]):
                        dt = t - before[0]
                        if 0.0 < dt <= LOST_HOLD_S:
                            rate = max(0.0, (before[1] - r) / dt)
                    last[i] = (t, r, rate)
                continue
            if before is None or t - before[0] > LOST_HOLD_S or before[1] == math.inf:
                continue  # no data, as read
            t0, r0, rate = before
            if out is None:
                out = list(ranges)
            out[i] = r0 if r0 == -math.inf else max(0.0, r0 - rate * (t - t0))
        self._lost = any(r != r for r in ranges)
        return ranges if out is None else tuple(out)

    def range_at(self, speed: float) -> float:
        """The range (m) the guard judges by at ``speed`` (m/s): ``range`` at rest (a hold's
        release) and at the mission's top speed; below it, the emergency stop from
        ``speed`` (the motors' lag included) plus the 3 cm spare plus ``keep`` -- what
        ``range`` leaves beyond the stop from the top speed -- so at every speed the robot
        stops at least ``keep`` short of what it sees on its way
        (``docs/navigation.md#the-guards-blind-spots``)."""
        run = self.run
        if speed <= 0.0:
            return self.range_m
        e = run.engine.emergency_limits
        lag = run.robot.wheels.motor_lag_s
        top = run.engine.limits.speed
        if speed >= top:
            return self.range_m
        key = (top, e.accel, e.jerk, lag)
        if self._keep is None or self._keep[0] != key:  # the limits rarely change: once
            stop = stopping_distance(top, e.accel, e.jerk, lag)
            self._keep = (key, self.range_m - stop - STOP_SPARE_M)
        keep = self._keep[1]
        if keep <= 0.0:
            return self.range_m
        # the last answer: the speed holds from tick to tick while cruising below the top
        last = self._within
        if (
            last is not None
            and last[0] == speed
            and last[1] is self._keep
            and last[2] == self.range_m
        ):
            return last[3]
        within = min(
            self.range_m, stopping_distance(speed, e.accel, e.jerk, lag) + STOP_SPARE_M + keep
        )
        self._within = (speed, self._keep, self.range_m, within)
        return within

    def at_rest(self) -> bool:
        """Is the robot at rest: no motion commanded and the base measured below
        :data:`REST_M_S`? The motors' lag lets the base coast on for a few tenths of a second
        after the command reaches zero; a stop that ends at the command would start the next
        motion (a restart, a hold's release) from a robot still rolling towards what it
        stopped for (``docs/navigation.md#the-guards-blind-spots``). After
        :data:`COAST_LAGS` motor lags (at least 0.5 s) at a commanded rest it is at rest."""
        run = self.run
        if run.moving():
            self.coast_since = None
            return False
        obs = run.obs
        vx, vy = obs.velocity if obs is not None else (0.0, 0.0)
        if math.hypot(vx, vy) < REST_M_S:
            self.coast_since = None
            return True
        now = run.clock.now()
        if self.coast_since is None:
            self.coast_since = now
        wait = max(0.5, COAST_LAGS * run.robot.wheels.motor_lag_s)
        return now - self.coast_since >= wait - 1e-9

    def blocked(self, vx: float, vy: float) -> bool:
        return self.why_blocked(vx, vy) is not None

    def trigger(self, why: Blocked) -> None:
        run = self.run
        run.guard.stopped(f"estop_guard '{self.name}': {why}")
        # a glass-aware stop stays within the range less the latency's run-on
        # (docs/motion.md#glass-aware-emergency-stops)
        speed = math.hypot(*run.motion.velocity)
        lag = run.robot.wheels.motor_lag_s
        within = self.range_at(speed)
        run.engine.stop_within_m = max(0.0, within - speed * lag - STOP_SPARE_M)
        run.engine.stop(self.stop_kind)
        run.counters.estops += 1
        run.emit("estop")
        self.feedback_message = "e-stop"

    def update(self) -> Status:
        run = self.run
        if self.mode == "resume":
            return self._resume()
        abort = self.mode == "abort"
        if self.stopping:
            if not self.at_rest():
                return Status.RUNNING
            self.stopping = False
            return Status.FAILURE if abort else Status.SUCCESS
        if run.moving():
            why = self.why_blocked(*run.motion.velocity)
            if why is not None:
                self.trigger(why)
                self.stopping = True
                return Status.RUNNING
        return Status.SUCCESS if abort else Status.FAILURE

    def _resume(self) -> Status:
        """Hold, release or abort through the run's hold channel (``waiterbt/bt/hold.py``)."""
        run = self.run
        hold = run.guard.hold
        if hold.state is HoldState.ABORTED:  # no motion node took the aborted hold: end it
            hold.release()
        if hold.held:
            rest = self.at_rest()
            why = None if not rest else self.why_blocked(*self.held_heading)
            if why is not None:
                hold.explain(f"estop_guard '{self.name}' holding: {why}")
            if not rest or why is not None:
                self.clear_since = None
            elif self.clear_since is None:
                self.clear_since = run.clock.now()
            elif run.clock.now() - self.clear_since >= self.clear_for_s - 1e-9:
                hold.release()
                run.emit("resume")
            if (
                hold.held
                and self.hold_timeout_s is not None
                and run.clock.now() - self.held_since >= self.hold_timeout_s - 1e-9
            ):
                hold.abort()
                run.emit("hold timeout")
                self.feedback_message = f"held for {self.hold_timeout_s:g} s: giving up"
        elif run.moving():
            why = self.why_blocked(*run.motion.velocity)
            if why is not None:
                self.held_heading = run.motion.velocity
                self.trigger(why)
                hold.hold(f"estop_guard '{self.name}' holding: {why}")
                self.held_since = run.clock.now()
                self.clear_since = None
        return Status.FAILURE


#: one coordinate of a keep-out corner: a plain number of metres, within the length bound
_CORNER = Param("corner", "float", "m")


def _check_corners(zone: Any, i: int, where: Any, diags: Diagnostics) -> bool:
    """Every coordinate of the box ``zone`` is a number in bounds (reported if not)."""
    reader = Reader(diags)
    for j, corner in enumerate(zone):
        corner_mark = zone.item_marks[j] if isinstance(zone, MarkedList) else where
        for k, v in enumerate(corner):
            mark = corner.item_marks[k] if isinstance(corner, MarkedList) else corner_mark
            what = f"'keep_out[{i}][{j}][{k}]'"
            if isinstance(v, bool) or not isinstance(v, (int, float)):
                reader.error(mark, f"{what} must be a number (in m), not {describe_number(v)}")
            else:
                reader.value(v, _CORNER, mark, what)
    return reader.problems == 0
