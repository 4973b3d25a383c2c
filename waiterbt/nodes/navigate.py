"""``navigate``: go to a named place or a point of the map along a collision-free path."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from typing import TYPE_CHECKING, Any

import numpy as np
from py_trees.common import Status

from waiterbt.core.errors import Diagnostics
from waiterbt.core.params import Param, ParamMarks
from waiterbt.motion.slosh import Glass
from waiterbt.nav import require
from waiterbt.nav.follow import PathFollower, corner_room, wider_corners
from waiterbt.nav.localise import localise, to_map, to_odometry
from waiterbt.nodes.base import MotionLeaf
from waiterbt.world.places import NavMap

if TYPE_CHECKING:
    from waiterbt.nav.planner import PathPlanner
    from waiterbt.robot.corridor import SweptPath
    from waiterbt.world.shapes import Shape

#: ``side`` of a named place (``waiterbt/nav/goals.py``)
SIDES = ("nearest", "north", "south", "east", "west")

#: an echo this far from every outline of the map is a person (m, docs/navigation.md)
EXPLAINED_M = 0.3
#: a named place is tried from this many of its free spots, nearest first
TRIES = 6
#: while no free path starts clear (people in the way), plan again this often (s)
REPLAN_S = 1.0
#: on arrival at a named place, an IR-measured error along the way to it larger than this
#: is closed by a short move (m; docs/navigation.md#arriving-by-the-ir)
CLOSE_MIN_M = 0.02
#: ... and one larger than this is not the odometry's drift but someone between the robot and
#: the place (a guest at the bar): nothing is closed (m)
CLOSE_MAX_M = 0.35
#: a place read nearer than the map predicts may be a guest in front of it rather than drift,
#: and backing off from a guest can take the robot out of the bar's reach: the robot backs
#: off at most this much (m)
CLOSE_BACK_MAX_M = 0.1
#: ... measured by the sensor facing the place, if one is within this of the line to it (deg)
FACING_DEG = 25.0
#: a path round the people seen that is this much longer than the map's own path to the same
#: goal (m) is taken only after waiting ``DETOUR_WAIT_S`` (s) for them to move out of the way
DETOUR_M = 2.0
DETOUR_WAIT_S = 3.0
#: started again by an e-stop within this (m) of where the last start was, navigate is stuck
#: among people: it waits at rest before it moves again, twice as long each time from
#: ``STUCK_WAIT_S`` up to ``STUCK_WAIT_MAX_S`` (s), and fails once it has been stuck so for
#: ``blocked_timeout`` (docs/navigation.md#e-stopped-at-every-start)
STUCK_M = 0.1
STUCK_WAIT_S = 1.0
STUCK_WAIT_MAX_S = 8.0
#: ... and from the ``STUCK_ASIDE``-th such start in a row, with an echo nearer than
#: ``PRESSED_M`` (m: someone pressed against the robot, whom each new plan brushes), it first
#: steps aside (the clearest way, as when no path starts clear) before it plans again
STUCK_ASIDE = 2
PRESSED_M = 0.1
#: closing on a named place by ``off``, an echo within ``|off|`` plus this (m) of the map's
#: outline of it is the place's own (the IR put it there), which the guards expect and do not
#: judge
EXPECTED_SPARE_M = 0.05
#: held by a guard this long (s), navigate plans round the people seen and offers the guard
#: that way (docs/navigation.md#the-guard-and-the-planner-share-the-path) -- unless the guard
#: has a ``hold_timeout``: then after that long, and the way round is taken when the hold
#: runs out; the same wait applies to a stop short of something on the path (the speed cap)
HELD_REPLAN_S = 3.0
#: held this long (s) with no way round that starts clear, a step aside is offered even with
#: nobody pressed against the robot: held next to a guest, every way round from where the
#: robot stands can start through them, and the hold would last until ``blocked_timeout``
#: (docs/navigation.md#the-guard-and-the-planner-share-the-path)
HELD_ASIDE_S = 6.0
#: paths are planned with this much more clearance (m) where the room allows it: a margin
#: for the odometry's drift, which puts the walls and tables a few centimetres nearer the
#: path than planned, where the guard judging the path stopped the robot
WIDE_SPARE_M = 0.05
#: a step aside keeps the robot's disc this far (m) off the map
TOUCH_SPARE_M = 0.03
#: no free path, but the IR puts the robot's rim within this of ``gap`` from the place, and
#: the belief within ``ARRIVED_BELIEF_M``: it is there (m)
ARRIVED_M = 0.12
ARRIVED_BELIEF_M = 0.15
#: the progress watch (docs/navigation.md#the-progress-watch): the length of the map's own
#: path from the belief to the goal (m) is measured every ``PROGRESS_EVERY_S`` (s); when it
#: has not fallen ``PROGRESS_M`` (m) below the least measured so far for ``PROGRESS_S`` (s),
#: navigate fails (``navigate: no progress for 90 s``) -- whatever it was doing (held,
#: stepping aside, a way round that meets the next guest), so no run freezes to the end
PROGRESS_M = 0.5
PROGRESS_S = 90.0
PROGRESS_EVERY_S = 1.0
#: the speed cap that says stop (0) only once the robot moves: at rest the way along the path
#: is clear, the follower sets off, and the cap stops it again a tick later -- the robot
#: creeps a tenth of a millimetre a cycle and never stands "stopped short" (ballroom evening
#: seed 199: held after 110 s of it). The cap falling to 0 this many times again without the
#: robot getting ``CAPPED_AWAY_M`` (m) from where it last fell is a stop short of something
#: too (docs/navigation.md#slowing-down-before-people)
CAPPED_RELAPSES = 2
CAPPED_AWAY_M = 0.1
#: where the planner round the people seen (0.3 m discs at their echoes, kept off by the full
#: clearance) finds no path, a second plan models each person by their body -- a disc of
#: ``PERSON_BODY_RADIUS_M`` (the largest guest) centred ``PERSON_BODY_M`` beyond the echo,
#: along the sensor's ray (the echo is the near side of them) -- kept ``PEOPLE_CLEARANCE_M``
#: off the robot's rim: more than the guard's margin, so the guard does not stop for them,
#: and less than the map's clearance (m; docs/navigation.md#close-past-people)
PERSON_BODY_M = 0.25
PERSON_BODY_RADIUS_M = 0.28
PEOPLE_CLEARANCE_M = 0.1


class Navigate(MotionLeaf):
    """Go to ``to`` -- a place of the map (``bar``, ``table 3``) or a point ``[x, y]`` in the
    map frame -- along the shortest path that keeps the robot's disc ``clearance`` off every
    object of the map, as one continuous motion (``docs/navigation.md``).

    A named place is approached from ``side`` (``nearest``: the free spot nearest the robot
    on a ring ``gap`` from the object's outline; or the ``north``/``south``/``east``/``west``
    side of it). Reads: the map (the run's world, or the mission's ``map:``), the odometry
    (the robot's belief of where it is) and the engine's state. Commands: velocity intents
    along the path with slosh-limited corner speeds (``slosh_margin`` of the freeboard), and a
    final stop on the goal.

    On the way its speed is capped by the free distance along the path to the people the IR
    sees (``waiterbt/nav/slowdown.py``): it eases up and stops short of a guest ahead at the
    mission's limits rather than at the guard's emergency ones, and, stopped so (or held by a
    guard) for the guard's ``hold_timeout`` (3 s without one), plans a way round them.

    RUNNING while on the way (and while an ``estop_guard`` in resume mode holds the robot;
    when the hold is released the path is planned again from where the robot is), and while
    no free path starts clear -- people stand in the way: it waits at rest and plans again
    every second, round the people it sees then; started over by an e-stop where it last
    started, it waits at rest (1, 2, 4, 8 s) before it moves again. SUCCESS at rest on the
    goal. FAILURE when it has been held, found no free path, or been e-stopped at every start
    like that, for ``blocked_timeout`` seconds, or when the guard's ``hold_timeout`` ran out
    and no way round starts clear -- each with its reason in the trace.
    """

    TYPE = "navigate"
    SUMMARY = "go to a named place or a map point along a collision-free, continuous path"
    PARAMS = (
        Param("to", "place", "m", doc="a place name of the map, or [x, y] in the map frame"),
        Param("side", "choice", default="nearest", choices=SIDES, doc="which side of a place"),
        Param("gap", "float", "m", 0.45, "robot rim to the place's outline at the goal", min=0),
        Param("clearance", "float", "m", 0.15, "robot rim to any object on the way", min=0.0),
        Param(
            "corner_cut", "float", "m", 0.05, "most a corner may be cut (off the clearance)", min=0
        ),
        Param(
            "slosh_margin",
            "float",
            None,
            0.5,
            "a turn keeps the rise within this share of the freeboard",
            min=0.0,
            exclusive_min=True,
            max=1.0,
        ),
        Param(
            "blocked_timeout",
            "float",
            "s",
            20.0,
            "FAILURE after being held this long",
            min=0.0,
            exclusive_min=True,
        ),
        Param(
            "short_wait",
            "float",
            "s",
            math.inf,
            "stopped short of someone on the path: plan a way round after at most this long"
            " (inf: the guard's hold_timeout, else 3 s)",
            min=0.0,
        ),
    )

    @staticmethod
    def check(params: dict[str, Any], marks: ParamMarks, diags: Diagnostics) -> None:
        if params["corner_cut"] > params["clearance"]:
            diags.error(
                marks.of("corner_cut"),
                f"corner_cut {params['corner_cut']:g} m is more than the clearance"
                f" {params['clearance']:g} m: a corner would touch the furniture",
            )

    @property
    def nav_map(self) -> NavMap:
        """The run's map (:meth:`~waiterbt.nodes.run_context.MissionContext.require_map`)."""
        return self.run.require_map(self.name)

    def __init__(
        self,
        name: str,
        to: str | tuple[float, float],
        side: str,
        gap: float,
        clearance: float,
        corner_cut: float,
        slosh_margin: float,
        blocked_timeout: float,
        short_wait: float = math.inf,
    ):
        super().__init__(name)
        self.to = to
        self.side = side
        #: with ``side: nearest``, the free spots of the place are tried nearest this point
        #: (map frame) first instead of nearest the robot: ``deliver`` sets it to where a
        #: table last took its drinks (docs/serving.md#table-service); None: the robot
        self.prefer: tuple[float, float] | None = None
        self.gap_m = gap
        self.clearance_m = clearance
        self.corner_cut_m = corner_cut
        self.slosh_margin = slosh_margin
        self.blocked_timeout_s = blocked_timeout
        self.short_wait_s = short_wait
        self.planner: PathPlanner | None = None
        self.wide: PathPlanner | None = None
        self.touch: PathPlanner | None = None
        self.corridor: Any = None
        self.outlines: Any = None
        self.turns: dict = {}  # corner speeds, kept between paths
        self.follower: PathFollower | None = None
        self.held_since: float | None = None
        #: when a way round (or a step aside) was last offered in this hold (mission s)
        self.offered_at = -math.inf
        #: the offer was a step aside: taken when the guard releases the hold
        self.offer_aside = False
        self.no_path_since: float | None = None  # waiting for a way on since (mission s)
        self.planned_at = 0.0
        self.closing = False  # the last, IR-measured short move (or stop) at a named place
        self.detour_since: float | None = None  # waiting for people to clear the short way
        self.aside = False  # following a step aside (hemmed in), not a path to the place
        self.expected: Any = None  # the IR ranges the map predicts (arriving by the IR)
        #: the named place's outline in the odometry frame (shared with the guards)
        self.place_outline: tuple[tuple[float, float], ...] | None = None
        #: where (belief), when and at which e-stop count this node last started, how many
        #: starts in a row an e-stop has cut short there, and since when (stuck among people)
        self.started: tuple[float, float] | None = None
        self.started_at = 0.0
        self.started_estops = 0
        self.stuck = 0
        self.stuck_since: float | None = None
        #: the place (``to``, ``side``) of a run cut short while running (terminated INVALID),
        #: None when the last run ended or none ran: only such a run is "started over"
        self.interrupted: tuple[Any, str] | None = None
        #: the path shared with the guards now (its free distance caps the speed)
        self.shared: Any = None
        #: stopped short of something on the path by the speed cap, since (mission s)
        self.capped_since: float | None = None
        #: where the speed cap last fell to 0 (odometry; None: not since the robot got
        #: ``CAPPED_AWAY_M`` from there), whether it has lifted since, and how often it fell
        #: again after lifting
        self.capped_at: tuple[float, float] | None = None
        self.cap_lifted = False
        self.cap_relapses = 0
        #: since when the cap has counted as 0 that way (mission s; None: not): the plans
        #: round it get ``blocked_timeout`` between them to take the robot away from there
        self.relapsed_since: float | None = None
        self._bearings: np.ndarray | None = None  # the IR's bearings (rad)
        #: the last people mask worked out: (ranges, pose, mask)
        self._mask: tuple[Any, tuple[float, float], Any] | None = None
        #: the progress watch: the goal (map frame) of the latest plan, the least remaining
        #: length measured towards it (m), when it last fell by ``PROGRESS_M``, and when it
        #: was last measured (mission s)
        self.goal: tuple[float, float] | None = None
        self.best_m = math.inf
        self.best_at = 0.0
        self.measured_at = -math.inf

    def planner_static(self) -> PathPlanner:
        """The map's own planner (without the people seen now), built once."""
        if self.planner is None:
            require()
            from waiterbt.nav.people import map_outlines
            from waiterbt.nav.planner import SHORTCUT_M, PathPlanner

            inflate = self.run.robot.radius_m + self.planning_clearance()
            self.planner = PathPlanner(self.nav_map.world, inflate, shortcut_m=SHORTCUT_M)
            self.outlines = map_outlines(self.nav_map)
        return self.planner

    def planner_touch(self) -> PathPlanner:
        """The map's free space for the robot's disc plus ``TOUCH_SPARE_M`` only, built
        once: a step aside must keep off the map even where the robot already stands inside
        the clearance (among guests), for a wall's end straight ahead lies in the gap
        between two IR cones and is not seen (a collision in generated two rooms 30)."""
        if self.touch is None:
            from waiterbt.nav.planner import PathPlanner

            inflate = self.run.robot.radius_m + TOUCH_SPARE_M
            self.touch = PathPlanner(self.nav_map.world, inflate)
        return self.touch

    def planner_wide(self) -> PathPlanner:
        """The map's planner with ``WIDE_SPARE_M`` more clearance, built once: tried first,
        so that a path keeps the odometry's drift off what the guards judge where the room
        allows it (``docs/navigation.md#the-guard-and-the-planner-share-the-path``)."""
        if self.wide is None:
            from waiterbt.nav.planner import SHORTCUT_M, PathPlanner

            inflate = self.planner_static().inflate_m + WIDE_SPARE_M
            self.wide = PathPlanner(self.nav_map.world, inflate, shortcut_m=SHORTCUT_M)
        return self.wide

    def planning_clearance(self) -> float:
        """The clearance the planner keeps (m): ``clearance``, and never less than the widest
        corridor margin of the run's guards plus ``corner_cut`` and the simplified path's
        shortcut (``SHORTCUT_M``) -- so nothing of the map lies where a guard judging the
        path would stop for it, even at a cut corner
        (``docs/navigation.md#the-guard-and-the-planner-share-the-path``)."""
        margins = [r.margin_m for r in self.run.guard.clear_rules() if r.sensors == "corridor"]
        from waiterbt.nav.planner import SHORTCUT_M

        return max([self.clearance_m] + [m + self.corner_cut_m + SHORTCUT_M for m in margins])

    def _planners(self) -> Iterator[PathPlanner]:
        """The planners to try, in turn, each built when asked for: the map's own when nobody
        the map does not know is seen; else one round the people seen (0.3 m discs at their
        echoes, the full clearance), then one that passes them closer (their bodies,
        ``PEOPLE_CLEARANCE_M`` off; ``docs/navigation.md#close-past-people``)."""
        from waiterbt.nav.people import PERSON_RADIUS_M, unexplained_echoes
        from waiterbt.nav.planner import SHORTCUT_M, PathPlanner

        static = self.planner_static()
        run = self.run
        if run.obs is None:
            yield static
            return
        here = self._to_map(run.pose())
        bearings = np.radians(np.asarray(run.robot.ir.bearings_deg, dtype=float))
        people = unexplained_echoes(
            self.outlines, here, run.obs.ranges, bearings, run.robot.radius_m, EXPLAINED_M
        )
        if not people:
            yield static
            return
        # someone the map does not know is near: plan round them this time
        world, inflate = self.nav_map.world, static.inflate_m
        yield PathPlanner(world, inflate, [(p, PERSON_RADIUS_M) for p in people], SHORTCUT_M)
        # the planner grows every disc by its inflation (the map's clearance): take that back
        # so each body is kept PEOPLE_CLEARANCE_M off
        grow = max(PERSON_BODY_RADIUS_M + PEOPLE_CLEARANCE_M - (inflate - run.robot.radius_m), 0)
        bodies = []
        for x, y in people:
            d = math.hypot(x - here[0], y - here[1])
            ux, uy = ((x - here[0]) / d, (y - here[1]) / d) if d > 1e-9 else (0.0, 0.0)
            bodies.append(((x + PERSON_BODY_M * ux, y + PERSON_BODY_M * uy), grow))
        yield PathPlanner(world, inflate, bodies, SHORTCUT_M)

    def initialise(self) -> None:
        self.held_since = None
        self.capped_since = None
        self.capped_at, self.cap_lifted, self.cap_relapses = None, False, 0
        self.relapsed_since = None
        self.no_path_since = None
        self.follower = None
        self.closing = False
        self.detour_since = None
        run = self.run
        here = run.pose()
        last = self.started
        # started over by an e-stop: the last run was cut short while running (terminated
        # INVALID, towards the same place) and the e-stop count has grown since it started.
        # A run that ended (SUCCESS or FAILURE) hands nothing on: before, a fresh leg after
        # e-stops elsewhere took over a watch whose least was its last arrival, minutes old,
        # and failed `no progress for 90 s` at its first measure
        again = (
            self.interrupted == (self.to, self.side)
            and run.counters.estops > self.started_estops
            and last is not None
        )
        self.interrupted = None
        if again and last is not None and math.dist(here, last) < STUCK_M:
            self.stuck += 1  # an e-stop started it over where it started last time
            if self.stuck_since is None:
                self.stuck_since = self.started_at
        else:
            self.stuck, self.stuck_since = 0, None
        if not again:
            # a fresh start (not started over by an e-stop): the progress watch starts afresh
            self.goal, self.best_m, self.best_at = None, math.inf, run.clock.now()
            self.measured_at = -math.inf
        estops = run.counters.estops
        self.started, self.started_at, self.started_estops = here, run.clock.now(), estops
        super().initialise()

    def command(self) -> None:
        """Plan from the robot's belief and start following (again, after a hold)."""
        run = self.run
        if self.offer_aside:  # released after a step aside was offered: take it first
            self.offer_aside = False
            if self._step_aside("navigate: held: stepping aside"):
                return
        if self.stuck and self.follower is None and self.no_path_since is None:
            wait = min(STUCK_WAIT_S * 2 ** (self.stuck - 1), STUCK_WAIT_MAX_S)
            if run.clock.now() - self.started_at < wait - 1e-9:
                # stuck (among people): stand still a while before trying to move again
                if self.planned_at < self.started_at:
                    run.emit(f"navigate: e-stopped again where it started; waiting {wait:g} s")
                self.planned_at = run.clock.now()
                self.follower = None
                run.engine.stop("smooth")
                return
        if (
            self.stuck >= STUCK_ASIDE
            and self.follower is None
            and not self.aside
            and run.obs is not None
            and any(r < PRESSED_M for r in run.obs.ranges)  # -inf counts, NaN never
            and self._step_aside("navigate: stuck; stepping aside")
        ):
            # e-stopped again and again where it started (someone pressed against the robot
            # beside its way, which each new plan brushes): stepping away first, then plan
            return
        here = self._to_map(run.pose())
        from waiterbt.robot.corridor import Corridor

        if self.corridor is None:
            self.corridor = Corridor(run.robot)
        ranges = run.obs.ranges if run.obs is not None else ()
        path, planner = self._plan(here, ranges)
        self.planned_at = run.clock.now()
        self.aside = False
        self.closing = False  # planned afresh (after a hold, too): not the last move any more
        self._share(None)
        if path is not None:
            self.goal = path[-1]
        if path is not None and self._wait_out_detour(planner, here, path):
            self.follower = None
            run.engine.stop("smooth")
            return
        there = self._there_by_ir() if path is None else None
        if there is not None:
            run.emit(f"navigate: at {self._label()} by the IR")
            self.follower = None
            u, short = there
            if short > CLOSE_MIN_M:  # a little farther than gap: close that, straight at it
                self._close(u, short)
            else:
                run.engine.stop("smooth")
                self.closing = True
            return
        if path is None:
            if self.no_path_since is None:
                self.no_path_since = self.planned_at
                run.emit(f"navigate: no free path to {self._label()} now")
            from waiterbt.nav.people import escape_path

            spread = self._people(ranges, run.pose()) if len(ranges) else None
            path = escape_path(self.corridor, self.planner_touch(), ranges, here, spread)
            if path is None:
                self.follower = None
                run.engine.stop("smooth")
                return
            self.aside = True  # hemmed in: step aside, then plan again
            run.emit("navigate: stepping aside")
        else:
            self.no_path_since = None
            run.emit(f"navigate: {len(path) - 1} legs to {self._label()}")
        self._follow(path, planner)

    def _plan(
        self,
        here: tuple[float, float],
        ranges: Any,
        planners: Iterator[PathPlanner] | None = None,
    ) -> tuple[list[tuple[float, float]] | None, PathPlanner]:
        """The first path (map frame) to one of the place's goals, up to ``TRIES``, that
        starts clear in the IR, by the first of :meth:`_planners` that has one (the map's
        own tried wider first, ``WIDE_SPARE_M``) -- but a path round the people seen that is
        more than ``DETOUR_M`` longer than the map's own to its goal gives way to a shorter
        one of the next planner, closer past them (``docs/navigation.md#close-past-people``);
        and the planner it came from (the first one when none has a path)."""
        from waiterbt.nav.goals import goal_candidates
        from waiterbt.nav.people import CLEAR_START_M, first_leg_clear
        from waiterbt.nav.planner import path_length

        run = self.run
        spread = self._people(ranges, run.pose()) if len(ranges) else None
        first: PathPlanner | None = None
        #: a way round the people seen that is a detour (DETOUR_M longer than the map's own
        #: path to its goal): taken only if the next planner (closer past them) has no
        #: shorter one (docs/navigation.md#close-past-people)
        detour: tuple[list[tuple[float, float]], PathPlanner, float] | None = None
        static = self.planner_static()
        for planner in planners if planners is not None else self._planners():
            first = first or planner
            near = here if self.prefer is None else self.prefer
            goals = goal_candidates(
                self.nav_map, planner, self.to, self.side, near, self.gap_m, run.robot
            )
            wide = self.planner_wide() if planner is static else None
            for goal in goals[:TRIES]:
                path = None
                if wide is not None and wide.is_free(goal):
                    path = wide.plan(here, goal)  # wider of the map where the room allows
                if path is None:
                    path = planner.plan(here, goal)
                if path is None or not first_leg_clear(
                    self.corridor, ranges, path, CLEAR_START_M, spread
                ):
                    continue  # else it would start straight at someone the IR sees close by
                length = path_length(path)
                if detour is not None:
                    return (path, planner) if length < detour[2] else detour[:2]
                if planner is not static and _may_be_detour(here, path):
                    direct = static.plan(here, path[-1])
                    if direct is not None and length - path_length(direct) > DETOUR_M:
                        detour = (path, planner, length)
                        break  # the next planner, closer past people, may have a shorter way
                return path, planner
        if detour is not None:
            return detour[:2]
        assert first is not None  # there is always the map's own, or the one round people
        return None, first

    def _step_aside(self, why: str) -> bool:
        """Start a step aside (up to 0.3 m the clearest way, ``escape_path``) if there is
        one; False when there is none."""
        from waiterbt.nav.people import escape_path
        from waiterbt.robot.corridor import Corridor

        run = self.run
        if self.corridor is None:
            self.corridor = Corridor(run.robot)
        ranges = run.obs.ranges if run.obs is not None else ()
        here = self._to_map(run.pose())
        spread = self._people(ranges, run.pose()) if len(ranges) else None
        path = escape_path(self.corridor, self.planner_touch(), ranges, here, spread)
        if path is None:
            return False
        self.planned_at = run.clock.now()
        self.closing = False
        self.aside = True
        run.emit(why)
        self._follow(path)
        return True

    def _follow(self, path: list[tuple[float, float]], planner: PathPlanner | None = None) -> None:
        """Start following ``path`` (map frame) and share it with the guards."""
        run = self.run
        glass = Glass.from_config(run.robot.glass)
        # corners cut by corner_cut plus the room the free space leaves round each
        # (docs/motion.md#corners-limited-by-the-liquid); none on a step aside, nor on a way
        # round people (``planner`` None: only the fixed cut)
        if not self.aside and planner is not None:  # close turns as one where that is faster
            path = wider_corners(path, planner.free, run.engine.limits)
        room = None if self.aside or planner is None else corner_room(path, planner.free)
        odom = [self._to_odom(p) for p in path]
        self.follower = PathFollower(
            odom,
            run.engine.limits,
            glass,
            self.slosh_margin,
            self.corner_cut_m,
            run.dt_s,
            cache=self.turns,
            lag_s=run.robot.wheels.motor_lag_s,
            room=room,
            shaper=run.engine.shaper if run.engine.profile == "slosh" else None,
        )
        self._share(odom)  # the guards judge this path, the robot's sweep, not a straight ray
        self.cap_lifted, self.cap_relapses = False, 0  # a new way: its cap is counted afresh

    def replan_after_s(self) -> float:
        """How long a hold (or a stop short of something on the path) lasts before navigate
        plans a way round: the guards' ``hold_timeout`` if one has it, else
        ``HELD_REPLAN_S``."""
        timeouts = [r.hold_timeout_s for r in self.run.guard.clear_rules() if r.hold_timeout_s]
        return min(timeouts) if timeouts else HELD_REPLAN_S

    def update(self) -> Status:
        from waiterbt.bt.hold import HoldState

        run = self.run
        hold = run.guard.hold
        if hold.held:
            now = run.clock.now()
            if self.held_since is None:
                self.held_since = now
                self.offered_at = -math.inf
                self.offer_aside = False
            if hold.state is HoldState.ABORTED:
                return self._hold_ran_out(now - self.held_since)
            timeouts = [r.hold_timeout_s for r in run.guard.clear_rules() if r.hold_timeout_s]
            if (
                not timeouts
                and now - self.held_since >= HELD_REPLAN_S - 1e-9
                and now - self.offered_at >= HELD_REPLAN_S - 1e-9
            ):
                self.offered_at = now  # and again every HELD_REPLAN_S while the hold lasts
                self._offer_way_round()
            if now - self.held_since >= self.blocked_timeout_s - 1e-9:
                return self._blocked("blocked")
        else:
            self.held_since = None
        self._localise()
        return super().update()

    def _hold_ran_out(self, held_s: float) -> Status:
        """The guard's ``hold_timeout`` ran out: plan round the people seen (the echoes the
        map does not explain, as temporary obstacles) and take that way if it starts clear,
        else fail, saying so (``docs/navigation.md#the-guard-and-the-planner-share-the-path``)."""
        run = self.run
        grant = self._grant
        if grant is not None:
            grant.check()  # takes the aborted hold: released, so this node may move again
        path = self._way_round()
        if path is None:
            run.emit(f"navigate: held for {held_s:.0f} s: no way round to {self._label()}")
            self.feedback_message = "held: no way round"
            return Status.FAILURE
        run.emit(f"navigate: held for {held_s:.0f} s: a way round to {self._label()}")
        self.held_since = None
        self.aside = self.closing = False
        self.no_path_since = None
        self.planned_at = run.clock.now()
        self._follow(path)
        return Status.RUNNING

    def progress(self) -> Status:
        if self.closing:  # the last short move (or stop) at the place: done once at rest
            return self.settled()
        run = self.run
        now = run.clock.now()
        stuck = self.stuck_since
        if stuck is not None and now - stuck >= self.blocked_timeout_s - 1e-9:
            run.emit(f"navigate: stuck for {self.blocked_timeout_s:g} s")
            self.feedback_message = "stuck: e-stopped at every start"
            self.stuck, self.stuck_since = 0, None
            return Status.FAILURE
        if self._no_progress(now):
            run.emit(f"navigate: no progress for {PROGRESS_S:g} s")
            self.feedback_message = "no progress towards the goal"
            return Status.FAILURE
        since = self.no_path_since
        waiting = self.follower is None or self.aside
        if since is not None and waiting and now - since >= self.blocked_timeout_s - 1e-9:
            run.emit(f"navigate: no free path for {self.blocked_timeout_s:g} s")
            self.feedback_message = "no free path"
            return Status.FAILURE
        if self.follower is None:  # no free path yet: wait, plan again every REPLAN_S
            if now - self.planned_at >= REPLAN_S - 1e-9:
                self.command()
            return Status.RUNNING
        cap = self._capped(self._speed_cap())
        relapsed = self.relapsed_since
        if relapsed is not None and now - relapsed >= self.blocked_timeout_s - 1e-9:
            return self._blocked("blocked: something on the path")
        if cap == 0.0 and not run.moving():
            # stopped short of something on the path: wait, then plan a way round it
            if self.capped_since is None:
                self.capped_since = now
                run.emit(f"navigate: stopped short of something on the way to {self._label()}")
            waited = now - self.capped_since
            if waited >= self.blocked_timeout_s - 1e-9:
                return self._blocked("blocked: something on the path")
            wait = min(self.short_wait_s, self.replan_after_s())
            if waited >= wait - 1e-9 and now - self.planned_at >= REPLAN_S - 1e-9:
                self.command()  # plans round the people seen now
                return Status.RUNNING
        elif cap > 0.0:
            self.capped_since = None
        if self.follower.step(run.engine, run.pose(), run.motion, cap):
            if self.aside:  # stepped aside: plan again from here
                self.command()
                return Status.RUNNING
            return Status.SUCCESS if not self._close_by_ir() else Status.RUNNING
        return Status.RUNNING

    def _blocked(self, why: str) -> Status:
        """FAILURE after ``blocked_timeout`` held or stopped short, with its reason."""
        self.run.emit(f"navigate: blocked for {self.blocked_timeout_s:g} s")
        self.feedback_message = why
        return Status.FAILURE

    def _capped(self, cap: float) -> float:
        """The speed cap, 0 also while it keeps falling to 0 again as soon as the robot sets
        off from rest (:data:`CAPPED_RELAPSES`): what it stops short of is there all the same."""
        here = self.run.pose()
        if self.capped_at is not None and math.dist(here, self.capped_at) >= CAPPED_AWAY_M:
            self.capped_at, self.cap_lifted, self.cap_relapses = None, False, 0
            self.relapsed_since = None
        if cap == 0.0:
            if self.capped_at is not None and self.cap_lifted:
                self.cap_relapses += 1
            self.capped_at, self.cap_lifted = here, False
            return cap
        if self.capped_at is not None:
            self.cap_lifted = True
            if self.cap_relapses >= CAPPED_RELAPSES:
                if self.relapsed_since is None:
                    self.relapsed_since = self.run.clock.now()
                return 0.0
        return cap

    def _no_progress(self, now: float) -> bool:
        """The progress watch: has the length of the map's own path from the belief to the
        goal of the latest plan not fallen ``PROGRESS_M`` below its least for
        ``PROGRESS_S``? Measured every ``PROGRESS_EVERY_S``; the straight distance where the
        map's planner finds no path from where the robot stands (inside the clearance)."""
        if now - self.measured_at < PROGRESS_EVERY_S - 1e-9:
            return False
        self.measured_at = now
        goal = self.goal
        if goal is None:
            return now - self.best_at >= PROGRESS_S - 1e-9
        from waiterbt.nav.planner import path_length

        here = self._to_map(self.run.pose())
        path = self.planner_static().plan(here, goal)
        left = path_length(path) if path is not None else math.dist(here, goal)
        if left <= self.best_m - PROGRESS_M or left <= PROGRESS_M:
            self.best_m, self.best_at = left, now
        return now - self.best_at >= PROGRESS_S - 1e-9

    def _offer_way_round(self) -> None:
        """Held by a guard (someone stands in the way): plan round the people seen now -- the
        echoes the map does not explain, as temporary obstacles -- and, if a path starts
        clear, share it through the grant. The guard judges the shared path when it decides
        to release (``waiterbt/bt/hold.py``), so a way round the person lets it resume, and
        the leaf, released, plans that way (trace: ``navigate: held: a way round``)."""
        path = self._way_round()
        self.offer_aside = False
        if path is not None:
            self.run.emit(f"navigate: held: a way round to {self._label()}")
            self._share([self._to_odom(p) for p in path])
            return
        # no way round starts clear and someone is pressed against the robot (a planner
        # round them finds no start), or none has for HELD_ASIDE_S: offer a step aside, the
        # clearest way, which the robot takes once released, and plans again from there
        # (generated two rooms 26 and crowded restaurant 60, held to `blocked for 20 s`)
        run = self.run
        if run.obs is None:
            return
        pressed = any(r < PRESSED_M for r in run.obs.ranges)
        held_s = run.clock.now() - self.held_since if self.held_since is not None else 0.0
        if not pressed and held_s < HELD_ASIDE_S - 1e-9:
            return
        from waiterbt.nav.people import escape_path
        from waiterbt.robot.corridor import Corridor

        if self.corridor is None:
            self.corridor = Corridor(run.robot)
        here = self._to_map(run.pose())
        ranges = run.obs.ranges
        spread = self._people(ranges, run.pose())
        aside = escape_path(self.corridor, self.planner_touch(), ranges, here, spread)
        if aside is not None:
            run.emit("navigate: held: a step aside offered")
            self.offer_aside = True
            self._share([self._to_odom(p) for p in aside])

    def _way_round(self) -> list[tuple[float, float]] | None:
        """A path (map frame) round the people seen now that starts clear, or None (nobody
        the map does not know is seen, or no such path)."""
        from waiterbt.robot.corridor import Corridor

        run = self.run
        if run.obs is None:
            return None
        if self.corridor is None:
            self.corridor = Corridor(run.robot)
        planners = self._planners()
        first = next(planners)
        if first is self.planner_static():
            return None  # nobody the map does not know: nothing to plan round
        path, _ = self._plan(
            self._to_map(run.pose()), run.obs.ranges, itertools.chain([first], planners)
        )
        return path

    def _wait_out_detour(
        self, planner: PathPlanner, here: tuple[float, float], path: list[tuple[float, float]]
    ) -> bool:
        """Should the robot wait rather than take ``path``? Yes while ``path`` (planned round
        the people seen) is more than ``DETOUR_M`` longer than the map's own path to the same
        goal, for up to ``DETOUR_WAIT_S``: people move, and a long way round the room, planned
        from a glimpse of 1.2 m, is often worse than a few seconds' wait."""
        from waiterbt.nav.planner import path_length

        static = self.planner_static()
        if planner is static or not _may_be_detour(here, path):
            self.detour_since = None
            return False
        direct = static.plan(here, path[-1])
        if direct is None or path_length(path) - path_length(direct) <= DETOUR_M:
            self.detour_since = None
            return False
        now = self.run.clock.now()
        if self.detour_since is None:
            self.detour_since = now
            self.run.emit(f"navigate: people in the way to {self._label()}; waiting")
        return now - self.detour_since < DETOUR_WAIT_S - 1e-9

    def _facing(self) -> tuple[tuple[float, float], float, float, float, float] | None:
        """The sensor facing the named place: the unit vector ``u`` to the place's nearest
        point and the distance ``d`` to it from the belief's centre, and that sensor's
        reading, the reading the map predicts from the belief (m) and its cosine to ``u``;
        None when the place is black or a point, or no sensor is within ``FACING_DEG`` of
        ``u`` with a reading, or the place is beyond the IR. ``(reading - predicted) * cos``
        is how much farther the place truly is than the belief says: the sensor's cone
        returns its nearest echo, not the one along its axis, and comparing with the
        prediction (the same cone) cancels that, where the reading alone would not."""
        run = self.run
        place = self.nav_map.place(self.to) if isinstance(self.to, str) else None
        if place is None or place.black or run.obs is None:
            return None
        here = self._to_map(run.pose())
        px, py = _nearest_on(place, here)
        dx, dy = px - here[0], py - here[1]
        d = math.hypot(dx, dy)
        if d < 1e-9:
            return None
        u = (dx / d, dy / d)
        if self.expected is None:
            from waiterbt.world.geometry import build_scene
            from waiterbt.world.raycast import IRArray

            self.expected = IRArray(
                run.robot.ir, run.robot.radius_m, build_scene(self.nav_map.world)
            )
        # only a sensor within 25 degrees of u: one further off grazes a round table, where
        # a small sideways error reads as a big one
        predicted = self.expected.true_ranges(here[0], here[1], np.zeros((0, 2)), np.zeros(0))
        bearings = run.robot.ir.bearings_deg
        cosines = [
            math.cos(math.radians(b)) * u[0] + math.sin(math.radians(b)) * u[1] for b in bearings
        ]
        i = max(range(len(bearings)), key=lambda k: cosines[k])
        r, p = run.obs.ranges[i], float(predicted[i])
        ok = math.isfinite(r) and r > 0 and p <= run.robot.ir.max_range_m
        if not ok or cosines[i] < math.cos(math.radians(FACING_DEG)):
            return None
        return u, d, float(r), p, cosines[i]

    def _there_by_ir(self) -> tuple[tuple[float, float], float] | None:
        """Already at the named place? The sensor facing it puts the robot's rim within
        ``ARRIVED_M`` of ``gap`` from it, and the belief agrees to within
        ``ARRIVED_BELIEF_M`` (so the echo is the place, not someone in front of it). A robot
        that drifted to the bar with guests on both sides has nowhere left to plan to, and is
        there all the same. Returns the way to the place and how much farther than ``gap``
        the IR puts it (m; at most ``ARRIVED_M``, below zero when nearer), or None."""
        facing = self._facing()
        if facing is None:
            return None
        u, d, r, p, cos = facing
        believed = d - self.run.robot.radius_m  # rim to the place, by the belief
        seen = believed + (r - p) * cos  # ... and by the IR
        gap = self.gap_m
        if abs(seen - gap) <= ARRIVED_M and abs(believed - gap) <= ARRIVED_BELIEF_M:
            return u, seen - gap
        return None

    def _close_by_ir(self) -> bool:
        """At rest by the belief at a named place the IR can see: compare the sensor facing
        it with the range the map predicts from the belief, and start a short move that
        closes the difference (the odometry has drifted;
        ``docs/navigation.md#arriving-by-the-ir``). False when there is nothing
        to close: the place is black or a point, unseen (beyond the IR's range), already
        within ``CLOSE_MIN_M`` of ``gap``, or more than ``CLOSE_MAX_M`` off, or more than
        ``CLOSE_BACK_MAX_M`` nearer than the map says (someone may stand between the robot and
        the place)."""
        facing = self._facing()
        if facing is None:
            return False
        run = self.run
        u, _, r, p, cos = facing
        off = (r - p) * cos
        if abs(off) <= CLOSE_MIN_M:
            return False
        if abs(off) > CLOSE_MAX_M or off < -CLOSE_BACK_MAX_M:
            run.emit(f"navigate: something {off * 100:+.0f} cm off before {self._label()}")
            return False
        run.emit(f"navigate: the IR puts {self._label()} {off * 100:+.0f} cm off; closing")
        self._close(u, off)
        return True

    def _close(self, u: tuple[float, float], off: float) -> None:
        """Start the last short move: ``off`` metres along ``u`` (towards the place), a
        controlled stop at the gap: the guards are told the move and the place it closes on
        (through the grant, ``waiterbt/bt/hold.py``), so they judge the short way it sweeps
        and leave the place's own echoes -- which the move is measured by -- out."""
        x, y = self.run.motion.position
        self.run.engine.move_to(x + off * u[0], y + off * u[1])
        self.closing = True
        bx, by = self.run.pose()
        end = (bx + off * u[0], by + off * u[1])
        self._share([(bx, by), end], closing=True, expected_m=abs(off) + EXPECTED_SPARE_M)

    def _to_map(self, odom: tuple[float, float]) -> tuple[float, float]:
        return to_map(self.run, odom)  # corrected against the map (waiterbt/nav/localise.py)

    def _to_odom(self, p: tuple[float, float]) -> tuple[float, float]:
        return to_odometry(self.run, p)

    def _localise(self) -> None:
        """Fold this tick's IR into the map correction; a path being followed moves with the
        correction's (smoothed) change (docs/navigation.md#localisation-against-the-map)."""
        dx, dy = localise(self.run)
        if self.follower is not None and not self.closing and (dx or dy):
            # the guards get it again only if they judge it now (not a way round offered)
            mine = self.shared is not None and self.shared.points == tuple(self.follower.path)
            self.follower.shift(dx, dy)
            if mine:
                self._share(self.follower.path)

    def _speed_cap(self) -> float:
        """The speed cap (m/s) from the free distance along the shared path, the least over
        the guards' corridor rules (``waiterbt/nav/slowdown.py``); ``inf`` when nothing is
        on it, or while closing on the place (a short rest-to-rest move)."""
        run = self.run
        swept = self.shared
        if swept is None or run.obs is None or self.closing:
            return math.inf
        from waiterbt.nav.slowdown import path_cap, ray_cap

        pose = run.pose()
        ranges = run.obs.ranges
        mask = self._people(ranges, pose)
        if not any(mask):
            return math.inf  # nobody the map does not know: the path keeps off the rest
        # only the people: what the map explains the planner keeps off the path already
        people = tuple(r if m else math.inf for r, m in zip(ranges, mask))
        cap = path_cap(run, swept, people)
        # ... and straight along the motion, which a turn's blend sweeps (as the guard judges)
        return min(cap, ray_cap(run, swept, people, run.motion.velocity))

    def _people(self, ranges: Any, pose: tuple[float, float]) -> Any:
        """Which readings of ``ranges`` (taken at the odometry ``pose``) the map does not
        explain: people (``waiterbt/nav/people.py``); the guards ask it through the shared
        path, so it is worked out once a tick."""
        last = self._mask
        if last is not None and last[0] is ranges and last[1] == pose:
            return last[2]
        from waiterbt.nav.people import unexplained_mask

        run = self.run
        if self._bearings is None:
            self._bearings = np.radians(np.asarray(run.robot.ir.bearings_deg, dtype=float))
        self.planner_static()  # the map's outlines
        mask = unexplained_mask(
            self.outlines,
            self._to_map(pose),
            ranges,
            self._bearings,
            run.robot.radius_m,
            EXPLAINED_M,
        )
        self._mask = (ranges, pose, mask)
        return mask

    def _share(
        self,
        odom: list[tuple[float, float]] | None,
        closing: bool = False,
        expected_m: float = 0.0,
    ) -> None:
        """Share the path followed now (odometry frame; None: none) with the guards."""
        grant = self._grant
        if grant is None:
            self.shared = None
            return
        self.shared = self._swept(odom, closing, expected_m) if odom is not None else None
        grant.offer(self.shared)

    def _swept(
        self, odom: list[tuple[float, float]], closing: bool, expected_m: float
    ) -> SweptPath:
        """The guards' view of ``odom``: closing on a named place, its outline and how far
        from it an echo still counts as the place's."""
        from waiterbt.robot.corridor import SweptPath

        outline: tuple[tuple[float, float], ...] = ()
        place = ""
        if closing and isinstance(self.to, str):
            place = self.to
            if self.place_outline is None:
                from waiterbt.nav.planner import outline_geometry

                shape = self.nav_map.place(self.to)
                coords = list(outline_geometry(shape, 16).coords) if shape is not None else []
                self.place_outline = tuple(
                    self._to_odom((float(px), float(py))) for px, py in coords
                )
            outline = self.place_outline
        return SweptPath(
            tuple(odom), place, outline, expected_m if outline else 0.0, people=self._people
        )

    def terminate(self, new_status: Status) -> None:
        if self._grant is not None:
            self._grant.withdraw()
        if new_status == Status.INVALID and self.status == Status.RUNNING:
            self.interrupted = (self.to, self.side)  # cut short on the way (an e-stop?)
        super().terminate(new_status)

    def _label(self) -> str:
        if isinstance(self.to, str):
            return self.to
        return f"({self.to[0]:g} {self.to[1]:g})"  # no comma: trace events are CSV fields


def _may_be_detour(here: tuple[float, float], path: list[tuple[float, float]]) -> bool:
    """Can ``path`` (from ``here``) be more than ``DETOUR_M`` longer than the map's own path
    to its end? Not when it is no more than that longer than the straight line there: the
    map's path (from ``here`` to the same end) is never shorter than the straight line, so
    the map's planner need not be asked (one plan fewer per replan, the same decisions)."""
    from waiterbt.nav.planner import path_length

    return path_length(path) - math.dist(here, path[-1]) > DETOUR_M - 1e-9


def _nearest_on(place: Shape, p: tuple[float, float]) -> tuple[float, float]:
    """The point of a place's outline nearest ``p`` (map frame)."""
    from shapely.geometry import Point
    from shapely.ops import nearest_points

    from waiterbt.nav.planner import outline_geometry

    q = nearest_points(outline_geometry(place, 64), Point(p))[0]
    return (float(q.x), float(q.y))
