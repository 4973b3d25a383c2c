"""``seek_guest``: roam the map and head for the echoes the map does not explain -- people."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from py_trees.common import Status

from waiterbt.core.params import Param
from waiterbt.motion.slosh import Glass
from waiterbt.nav import require
from waiterbt.nav.follow import PathFollower
from waiterbt.nav.localise import localise, to_map, to_odometry
from waiterbt.nodes.base import MotionLeaf
from waiterbt.world.places import NavMap

if TYPE_CHECKING:
    from waiterbt.nav.planner import PathPlanner

#: a guest someone else stands in front of is left alone this long (s)
BLOCKED_S = 30.0
#: hemmed in (no roaming path starts clear): look for a way again this often (s)
REPLAN_S = 1.0
#: the roaming grid's cell size (m): the room is covered cell by cell (docs/navigation.md)
CELL_M = 1.0
#: a roaming target costs this many seconds of "not seen for" per metre away
SECONDS_PER_M = 20.0
#: roaming targets tried (best first) before stepping aside for this tick
_TRIES = 12
#: a step aside (hemmed in by people) is taken only where the map leaves the way free this
#: far (m) beyond its end: not into the furniture's pockets
#: (:func:`~waiterbt.nav.people.escape_path`)
ESCAPE_ROOM_M = 0.35
#: ... until the robot has been hemmed in this long (s): then a step into a pocket is taken
#: rather than none (a pressed guest and a wall left one way out, and it was refused)
ESCAPE_ROOM_WAIT_S = 10.0
#: ... and then a step may end inside the planner's inflation where the map keeps this gap
#: (m, rim to the furniture) all along it (:func:`~waiterbt.nav.people.escape_path`)
ESCAPE_GAP_M = 0.1
#: a guest nearer than this (m, rim to echo) is stepped back from before the approach, so
#: the robot comes in towards them (an offer is made in front: docs/serving.md)
BACK_OFF_GAP_M = 0.4
#: ... to this gap -- unless the guest is already within this angle (deg) of the heading of
#: travel (the robot stopped in front of them: an e-stop, a guest who walked up), when the
#: robot serves from where it is (``guest_ahead`` allows 60 degrees)
BACK_OFF_TO_M = 0.5
IN_FRONT_DEG = 50.0
#: the approach counts once the robot moves towards the guest at least this fast (m/s)
APPROACH_MPS = 0.03
#: a guest seen (an unexplained echo) is remembered this long (s) ...
SIGHTING_S = 120.0
#: ... and an echo this near (m) to a remembered one is the same guest, seen again
SIGHTING_MERGE_M = 0.6
#: a remembered guest not seen again once the robot is this near its place (m) has gone
SIGHTING_GONE_M = 0.6


class SeekGuest(MotionLeaf):
    """Find a guest: cover the room and head for the IR echoes the map does not explain.

    Reads: the IR ranges, the odometry (belief) and the map. Every reading is turned into an
    echo point in the map frame; an echo farther than ``explained`` from every wall and
    object outline of the map is unexplained -- a person. Echoes within ``served_radius`` of
    a place this node found a guest at less than ``revisit`` seconds ago are ignored (that
    guest has had its offer). The others are remembered as guests seen (for 120 s, or until
    the robot comes within 0.6 m of the place and sees nobody there). Commands: while nothing
    is unexplained now, a collision-free path to the nearest guest remembered, else (as
    ``navigate``) to the part of the room it has seen least recently -- the map is cut
    into 1 m cells, a cell counts as seen while it is within the IR's reach, and the next
    target is the free cell whose time unseen, less 20 s per metre away, is largest -- so
    the whole room is looked at in turn. Once an echo is unexplained, a velocity straight
    at it at the mission's speed (re-aimed when it moves by more than 10 degrees); a guest
    already nearer than 0.4 m is served from where the robot is if they are within 50
    degrees of the heading of travel, else first stepped back from (to 0.5 m, if the way
    back is clear), so that the robot comes in towards them.

    RUNNING while roaming or closing in; SUCCESS when the unexplained echo it heads for is
    within ``dock_range`` and the robot is moving towards it, or nearer than 0.4 m in front
    (a ``dock``, ``guest_ahead`` and ``serve`` come next); FAILURE when the robot has no map.
    """

    TYPE = "seek_guest"
    SUMMARY = "roam the map and head for an IR echo the map does not explain (a guest)"
    PARAMS = (
        Param("dock_range", "float", "m", 0.8, "SUCCESS when the guest is this close", min=0.05),
        Param("explained", "float", "m", 0.3, "echoes this near the map are furniture", min=0),
        Param("served_radius", "float", "m", 0.5, "ignore echoes this near a served spot", min=0),
        Param("revisit", "float", "s", 600.0, "... for this long after serving there", min=0),
        Param("clearance", "float", "m", 0.15, "roaming paths keep this off the map", min=0),
        Param(
            "slosh_margin", "float", None, 0.5, "turn slosh limit (share of freeboard)", min=0.01
        ),
    )

    @property
    def nav_map(self) -> NavMap:
        """The run's map (:meth:`~waiterbt.nodes.run_context.MissionContext.require_map`)."""
        return self.run.require_map(self.name)

    def __init__(
        self,
        name: str,
        dock_range: float,
        explained: float,
        served_radius: float,
        revisit: float,
        clearance: float,
        slosh_margin: float,
    ):
        super().__init__(name)
        self.dock_range_m = dock_range
        self.explained_m = explained
        self.served_radius_m = served_radius
        self.revisit_s = revisit
        self.clearance_m = clearance
        self.slosh_margin = slosh_margin
        self.planner: PathPlanner | None = None
        self.outlines: Any = None
        self.served: list[tuple[float, float, float]] = []  # (x, y, t) in the map frame
        self.follower: PathFollower | None = None
        self.corridor: Any = None
        self.turns: dict = {}  # corner speeds, kept between paths
        self.target: tuple[float, float] | None = None
        self.aim: tuple[float, float] | None = None
        self._frame: tuple[float, ...] | None = None
        self._bearings = np.zeros(0)
        self.backing = False  # stepping back from a guest that is too near
        self.roam_tried_at = -math.inf  # when no roaming path was found last (mission s)
        self.hemmed_since: float | None = None  # no step aside found since (mission s)
        self.roam_cell: int | None = None  # the cell the roaming path heads for
        self.roam_estops = 0  # the run's e-stop count when that path was planned
        self.cells = np.zeros((0, 2))  # the free cells' centres (map frame)
        self.seen = np.zeros(0)  # when each cell was last within the IR's reach (s)
        #: guests seen and not yet served: [x, y, when last seen] in the map frame
        self.sightings: list[list[float]] = []
        self.roam_sighting: list[float] | None = None  # the one the roaming path heads for
        self.shared: Any = None  # the roaming path shared with the guards now
        self._mask: Any = None  # the last people mask worked out: (ranges, pose, mask)

    def setup(self, **kwargs: Any) -> None:
        super().setup(**kwargs)
        self._bearings = np.radians(np.array(self.run.robot.ir.bearings_deg, dtype=float))

    def _ready(self) -> bool:
        run = self.run
        if run.nav_map is None:
            return False
        if self.planner is None:
            require()
            from waiterbt.nav.people import map_outlines
            from waiterbt.nav.planner import PathPlanner

            inflate = run.robot.radius_m + self.clearance_m
            self.planner = PathPlanner(self.nav_map.world, inflate)
            self.outlines = map_outlines(run.nav_map)
            self.cells = self._free_cells(self.planner)
            self.seen = np.full(len(self.cells), -math.inf)
        return True

    @staticmethod
    def _free_cells(planner: PathPlanner) -> np.ndarray:
        """The centres of the map's 1 m cells that the robot can stand on."""
        x0, y0, x1, y1 = planner.free.bounds
        nx, ny = max(1, math.ceil((x1 - x0) / CELL_M)), max(1, math.ceil((y1 - y0) / CELL_M))
        centres = [
            (x0 + (i + 0.5) * (x1 - x0) / nx, y0 + (j + 0.5) * (y1 - y0) / ny)
            for j in range(ny)
            for i in range(nx)
        ]
        return np.array([c for c in centres if planner.is_free(c)], dtype=float).reshape(-1, 2)

    def initialise(self) -> None:
        self.follower = None
        self.target = None
        self.aim = None
        self.backing = False
        self.roam_tried_at = -math.inf
        self._frame = None
        run = self.run
        if run.counters.estops > self.roam_estops:
            # an e-stop cut the way short: someone stands there; try other cells first, and
            # the guest headed for is seen again if it is still there
            if self.roam_cell is not None:
                self.seen[self.roam_cell] = run.clock.now()
            if self.roam_sighting is not None and self.roam_sighting in self.sightings:
                self.sightings.remove(self.roam_sighting)
        self.roam_cell = None
        self.roam_sighting = None
        super().initialise()

    def command(self) -> None:
        """Start (or resume after a hold): roam on, or aim at the guest again."""
        self.follower = None
        self._share(None)
        self.aim = None
        self.backing = False

    def terminate(self, new_status: Status) -> None:
        if self._grant is not None:
            self._grant.withdraw()
        self.shared = None
        super().terminate(new_status)

    def _share(self, odom: list[tuple[float, float]] | None) -> None:
        """Share the roaming path followed now (odometry frame; None: none) with the guards
        (``waiterbt/bt/hold.py``): they judge the path the robot will sweep, as for
        ``navigate`` (``docs/navigation.md#the-guard-and-the-planner-share-the-path``)."""
        from waiterbt.robot.corridor import SweptPath

        grant = self._grant
        if grant is None:
            self.shared = None
            return
        self.shared = (
            SweptPath(tuple(odom), "", (), 0.0, people=self._people) if odom is not None else None
        )
        grant.offer(self.shared)

    def _people(self, ranges: Any, pose: tuple[float, float]) -> Any:
        """Which readings of ``ranges`` (taken at the odometry ``pose``) the map does not
        explain -- people, guests served or left alone included; the guards ask it through
        the shared path (as ``navigate``'s), so that they judge a person seen at a cone's
        edge across the wedge beside it, and straight ahead of the motion over the range
        (``waiterbt/robot/corridor.py``). Worked out once a frame."""
        last = self._mask
        if last is not None and last[0] is ranges and last[1] == pose:
            return last[2]
        from waiterbt.nav.people import unexplained_mask

        if self.outlines is None:
            mask = np.zeros(len(ranges), dtype=bool)
        else:
            here = to_map(self.run, pose)
            mask = unexplained_mask(
                self.outlines,
                here,
                ranges,
                self._bearings,
                self.run.robot.radius_m,
                self.explained_m,
            )
        self._mask = (ranges, pose, mask)
        return mask

    def _speed_cap(self) -> float:
        """The roaming path's speed cap (m/s) from the free distance along it to the people
        the IR sees -- every echo the map does not explain, guests served or left alone
        included (``waiterbt/nav/slowdown.py``); ``inf`` when none is on it."""
        run = self.run
        if self.shared is None or run.obs is None or self.outlines is None:
            return math.inf
        from waiterbt.nav.slowdown import path_cap, ray_cap

        ranges = run.obs.ranges
        mask = self._people(ranges, run.pose())
        if not mask.any():
            return math.inf
        people = tuple(r if m else math.inf for r, m in zip(ranges, mask))
        # along the path, and straight along the motion (as the guard judges people)
        cap = path_cap(run, self.shared, people)
        return min(cap, ray_cap(run, self.shared, people, run.motion.velocity))

    # --- what the robot sees ----------------------------------------------------------------
    def unexplained(self) -> list[tuple[float, float]]:
        """The echoes of the latest frame that the map does not explain (map frame)."""
        run = self.run
        obs = run.obs
        if obs is None or self.outlines is None:
            return []
        from waiterbt.nav.people import unexplained_echoes

        here = to_map(run, run.pose())
        bearings, radius = self._bearings, run.robot.radius_m
        pts = unexplained_echoes(
            self.outlines, here, obs.ranges, bearings, radius, self.explained_m
        )
        now = run.clock.now()
        self.served = [s for s in self.served if now - s[2] < self.revisit_s]
        out = []
        for x, y in pts:
            if all(math.hypot(x - sx, y - sy) > self.served_radius_m for sx, sy, _ in self.served):
                out.append((x, y))
        return out

    # --- the tick ---------------------------------------------------------------------------
    def progress(self) -> Status:
        if not self._ready():
            return Status.FAILURE
        run = self.run
        self._localise()
        obs = run.obs
        if obs is not None and obs.ranges is not self._frame:  # a new IR frame
            self._frame = obs.ranges
            here = to_map(run, run.pose())
            self._look(here)
            echoes = self.unexplained()
            self._remember(echoes, here)
            if echoes and not self.backing:
                self.target = min(echoes, key=lambda p: math.dist(p, here))
        if self.target is not None:
            return self._close_in()
        return self._roam()

    def _localise(self) -> None:
        """Fold this tick's IR into the run's map correction, as ``navigate`` does: the
        roam plans on the map too, and the odometry drifts (a roam of minutes that never
        corrected it planned by a belief 16 cm off and brushed a table the guard's cones
        passed over: ``docs/navigation.md#localisation-against-the-map``). A roaming path
        being followed moves with the correction's change, and the guards get it again."""
        dx, dy = localise(self.run)
        if self.follower is not None and (dx or dy):
            self.follower.shift(dx, dy)
            self._share(self.follower.path)

    def _corridor(self) -> Any:
        """The robot's IR corridor (:class:`~waiterbt.robot.corridor.Corridor`), built once."""
        if self.corridor is None:
            from waiterbt.robot.corridor import Corridor

            self.corridor = Corridor(self.run.robot)
        return self.corridor

    def _look(self, here: tuple[float, float]) -> None:
        """The cells within the IR's reach of ``here`` are seen now."""
        if not len(self.cells):
            return
        reach = self.run.robot.radius_m + self.run.robot.ir.max_range_m
        d2 = ((self.cells - np.asarray(here)) ** 2).sum(axis=1)
        self.seen[d2 <= reach * reach] = self.run.clock.now()

    def _remember(self, echoes: list[tuple[float, float]], here: tuple[float, float]) -> None:
        """Keep the guests seen in this frame (``echoes``): an echo near a remembered guest
        moves it there, the others are new; guests unseen for ``SIGHTING_S``, or not seen
        again now that the robot is within ``SIGHTING_GONE_M`` of their place, are forgotten."""
        now = self.run.clock.now()
        kept = []
        for s in self.sightings:
            near = [e for e in echoes if math.dist(e, s[:2]) <= SIGHTING_MERGE_M]
            if near:
                s[0], s[1], s[2] = *min(near, key=lambda e: math.dist(e, s[:2])), now
            elif now - s[2] > SIGHTING_S or math.dist(here, s[:2]) <= SIGHTING_GONE_M:
                continue
            kept.append(s)
        for e in echoes:
            if all(math.dist(e, s[:2]) > SIGHTING_MERGE_M for s in kept):
                kept.append([e[0], e[1], now])
        self.sightings = kept

    def _clear_towards(self, u: tuple[float, float], gap: float) -> bool:
        """Is the corridor towards the guest clear up to the guest (or ``CLEAR_START_M``)?"""
        from waiterbt.nav.people import CLEAR_START_M

        run = self.run
        if run.obs is None:
            return True
        free = self._corridor().clearance(run.obs.ranges, u[0], u[1])
        return free == free and free >= min(CLEAR_START_M, gap - 0.05)

    def _close_in(self) -> Status:
        run = self.run
        assert self.target is not None
        here = to_map(run, run.pose())
        gap = math.dist(here, self.target) - run.robot.radius_m
        dx, dy = self.target[0] - here[0], self.target[1] - here[1]
        n = math.hypot(dx, dy)
        u = (dx / n, dy / n)
        if self.backing:
            if run.engine.reached and not run.moving():
                self.backing = False  # stepped back: now come in towards the guest
                self.aim = None
            return Status.RUNNING
        if gap <= self.dock_range_m and self._approaching(u):
            self._found()
            run.emit("guest found")
            return Status.SUCCESS
        if self.aim is None and gap < BACK_OFF_GAP_M:
            if self._in_front(u):
                self._found()
                run.emit("guest found in front")
                return Status.SUCCESS
            return self._back_off(u, gap)
        if self.aim is None or u[0] * self.aim[0] + u[1] * self.aim[1] < math.cos(
            math.radians(10.0)
        ):
            if not self._clear_towards(u, gap):
                # someone else stands in the way: leave this guest for now and roam on
                self._leave_alone(BLOCKED_S)
                self.target = None
                self.follower = None  # roam on from where the robot stops
                run.engine.stop("smooth")
                return Status.RUNNING
            self.aim = u
            self.follower = None
            self._share(None)
            speed = run.engine.limits.speed
            run.engine.velocity(speed * u[0], speed * u[1])
        return Status.RUNNING

    def _found(self) -> None:
        """The guest at the echo headed for is served: the place is left alone for
        ``revisit``."""
        self._leave_alone(self.revisit_s)

    def _leave_alone(self, for_s: float) -> None:
        """Ignore echoes within ``served_radius`` of the echo headed for, for ``for_s``
        seconds (the served list keeps places for ``revisit``: the entry is dated so that it
        lapses then), and forget the guests remembered there."""
        assert self.target is not None
        p = self.target
        self.served.append((*p, self.run.clock.now() - self.revisit_s + for_s))
        r = self.served_radius_m
        self.sightings = [s for s in self.sightings if math.dist(s[:2], p) > r]

    def _in_front(self, u: tuple[float, float]) -> bool:
        """Is ``u`` within ``IN_FRONT_DEG`` of the heading of travel (False before any)?"""
        heading = self.run.heading
        if heading is None:
            return False
        n = math.hypot(*heading)
        if n < 1e-9:
            return False
        cos = (heading[0] * u[0] + heading[1] * u[1]) / n
        return cos >= math.cos(math.radians(IN_FRONT_DEG))

    def _approaching(self, u: tuple[float, float]) -> bool:
        """Is the robot moving towards the guest (along ``u``), so a stop now faces them?"""
        if self.aim is None:
            return False
        vx, vy = self.run.motion.velocity
        return vx * u[0] + vy * u[1] >= APPROACH_MPS

    def _back_off(self, u: tuple[float, float], gap: float) -> Status:
        """Step straight back from a guest that is too near to come in towards, if the way
        back is clear; else leave the guest for now (as a blocked one) and roam on."""

        run = self.run
        step = BACK_OFF_TO_M - gap
        free = self._corridor().clearance(run.obs.ranges, -u[0], -u[1]) if run.obs else math.nan
        if not (free == free and free >= step + 0.3):  # NaN: unknown, never taken
            self._leave_alone(BLOCKED_S)
            self.target = None
            return Status.RUNNING
        x, y = run.motion.position
        run.engine.move_to(x - u[0] * step, y - u[1] * step)
        self.backing = True
        self.follower = None
        run.emit("step back")
        return Status.RUNNING

    def _roam(self) -> Status:
        run = self.run
        if self.follower is None:
            now = run.clock.now()
            if now - self.roam_tried_at < REPLAN_S - 1e-9:
                return Status.RUNNING  # hemmed in: wait before looking for a way again
            path = self._roam_path()
            if path is None:
                self.roam_tried_at = now
                run.engine.stop("smooth")
                return Status.RUNNING
            glass = Glass.from_config(run.robot.glass)
            odom = [to_odometry(run, p) for p in path]
            self.follower = PathFollower(
                odom,
                run.engine.limits,
                glass,
                self.slosh_margin,
                0.05,
                run.dt_s,
                cache=self.turns,
                lag_s=run.robot.wheels.motor_lag_s,
            )
            self._share(odom)  # the guards judge this path, and its people cap the speed
        cap = self._speed_cap()
        if cap == 0.0 and not run.moving():
            # stopped short of someone on the way (a guest served, or one by the furniture):
            # that way is taken for now, as after an e-stop; roam elsewhere
            run.emit("seek_guest: stopped short of someone on the way; roaming elsewhere")
            if self.roam_cell is not None:
                self.seen[self.roam_cell] = run.clock.now()
            if self.roam_sighting is not None and self.roam_sighting in self.sightings:
                self.sightings.remove(self.roam_sighting)
            self.roam_cell = self.roam_sighting = None
            self.follower = None
            self._share(None)
            self.roam_tried_at = run.clock.now()
            return Status.RUNNING
        if self.follower.step(run.engine, run.pose(), run.motion, cap):
            self.follower = None  # there: roam on to the next point
            self._share(None)
            if self.roam_sighting is not None and self.roam_sighting in self.sightings:
                self.sightings.remove(self.roam_sighting)  # there, and nobody seen: gone
            self.roam_sighting = None
        return Status.RUNNING

    def _roam_path(self) -> list[tuple[float, float]] | None:
        """A path to the free cell seen least recently (less 20 s per metre away) whose first
        leg is clear; tries the best few, else steps aside
        (:func:`~waiterbt.nav.people.escape_path`)."""
        run = self.run
        planner = self.planner
        assert planner is not None
        from waiterbt.nav.people import CLEAR_START_M, first_leg_clear

        ranges = run.obs.ranges if run.obs is not None else ()
        here = to_map(run, run.pose())
        spread = self._people(ranges, run.pose()) if len(ranges) else None
        self.roam_sighting = None
        for s in sorted(self.sightings, key=lambda s: math.dist(s[:2], here))[:_TRIES]:
            goal = planner.nearest_free((s[0], s[1]))
            path = planner.plan(here, goal)
            if path is not None and first_leg_clear(
                self._corridor(), ranges, path, CLEAR_START_M, spread
            ):
                self.roam_cell, self.roam_sighting, self.roam_estops = None, s, run.counters.estops
                self.hemmed_since = None
                return path
        if len(self.cells):
            dist = np.sqrt(((self.cells - np.asarray(here)) ** 2).sum(axis=1))
            unseen = np.minimum(run.clock.now() - self.seen, 1e6)
            score = np.where(dist >= 1.5, unseen - SECONDS_PER_M * dist, -math.inf)
            for i in np.argsort(-score, kind="stable")[:_TRIES]:
                if score[i] == -math.inf:
                    break
                goal = (float(self.cells[i, 0]), float(self.cells[i, 1]))
                path = planner.plan(here, goal)
                if path is not None and first_leg_clear(
                    self._corridor(), ranges, path, CLEAR_START_M, spread
                ):
                    self.roam_cell, self.roam_estops = int(i), run.counters.estops
                    self.hemmed_since = None
                    return path
        from waiterbt.nav.people import escape_path

        now = run.clock.now()
        hemmed = self.hemmed_since
        late = hemmed is not None and now - hemmed >= ESCAPE_ROOM_WAIT_S
        room = 0.0 if late else ESCAPE_ROOM_M
        floor = run.robot.radius_m + ESCAPE_GAP_M if late else 0.0
        step = escape_path(self._corridor(), planner, ranges, here, spread, room, floor)
        if step is None:
            self.hemmed_since = now if hemmed is None else hemmed
        else:
            self.hemmed_since = None
        return step
